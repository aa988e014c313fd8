#include "blocks/discrete/derivative.h"

#include <vector>

#include "blocks/discrete/discrete_sample_time.h"

namespace aeroblocks::blocks {

BlockSchema DiscreteDerivative::schema() {
  BlockSchema s;
  s.type = "discrete.derivative";
  s.summary = "backward difference y_k = K (u_k - u_(k-1)) / T";
  s.description =
      "Differentiates by a backward difference over the sample period T: K (1 - z^-1)/T. "
      "The state is the previous input, u0 before the first sample (so y_0 = K (u_0 - u0)/T). "
      "Direct feedthrough. Width inherited from u.";
  s.params = {
      number_param("k", "gain K", "units of y * s per units of u") | with_default(1.0),
      number_param("u0", "input assumed before the first sample", "same as u") | with_default(0.0),
  };
  s.inputs = {{"u", "any width"}};
  s.outputs = {{"y", "the difference quotient; width of u (direct feedthrough)"}};
  s.sample_time = "discrete: needs sample_time {period, offset}";
  s.example_params = {{"k", 1.0}, {"u0", 0.0}};
  return s;
}

DiscreteDerivative::DiscreteDerivative(const BlockConfig& config)
    : Block("discrete.derivative"), u0_(config.params.number("u0")) {
  const SampleTime st = require_discrete_sample_time(config, "discrete.derivative");
  declare_sample_time(st);
  k_over_period_ = config.params.number("k") / st.period;
  declare_input("u");
  declare_output("y", kInheritWidth, Feedthrough::kAll);
}

void DiscreteDerivative::on_input_widths(std::span<const int> widths) {
  set_output_width(0, widths[0]);
  declare_discrete_state(std::vector<double>(widths[0], u0_));
}

void DiscreteDerivative::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = k_over_period_ * (ctx.u[0][i] - ctx.xd[i]);
}

void DiscreteDerivative::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  for (std::size_t i = 0; i < xd_next.size(); ++i) xd_next[i] = ctx.u[0][i];
}

AEROBLOCKS_REGISTER_BLOCK(DiscreteDerivative);

}  // namespace aeroblocks::blocks
