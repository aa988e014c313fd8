#include "blocks/discrete/integrator.h"

#include <vector>

#include "blocks/discrete/discrete_sample_time.h"

namespace aeroblocks::blocks {

BlockSchema DiscreteIntegrator::schema() {
  BlockSchema s;
  s.type = "discrete.integrator";
  s.summary = "discrete-time integral of K u: forward Euler, backward Euler or trapezoidal";
  s.description =
      "With T the sample period and z_k the accumulated integral before sample k (z_0 = x0): "
      "forward_euler: y_k = z_k, z_(k+1) = z_k + K T u_k (no direct feedthrough; "
      "K T z^-1/(1 - z^-1)); backward_euler: y_k = z_k + K T u_k, z_(k+1) = y_k "
      "(K T/(1 - z^-1)); trapezoidal: y_k = z_k + K T/2 u_k, z_(k+1) = z_k + K T u_k "
      "(K T/2 (1 + z^-1)/(1 - z^-1), the Tustin integrator). So y_0 = x0 for forward Euler "
      "and y_0 = x0 plus the first increment otherwise.";
  s.params = {
      string_param("method", "\"forward_euler\", \"backward_euler\" or \"trapezoidal\"") |
          with_default("forward_euler") | one_of({"forward_euler", "backward_euler", "trapezoidal"}),
      number_param("k", "gain K", "units of y per (units of u * s)") | with_default(1.0),
      vector_param("x0", "initial state z_0: a number (any width) or one per element",
                   "same as y") |
          with_default(0.0),
  };
  s.inputs = {{"u", "width of x0 if x0 is a vector, else inherited"}};
  s.outputs = {{"y", "the integral; width of u (direct feedthrough except forward_euler)"}};
  s.sample_time = "discrete: needs sample_time {period, offset}";
  s.example_params = {{"method", "trapezoidal"}, {"k", 2.0}, {"x0", 0.5}};
  return s;
}

DiscreteIntegrator::DiscreteIntegrator(const BlockConfig& config)
    : Block("discrete.integrator"), x0_(config.params.vector("x0")) {
  const SampleTime st = require_discrete_sample_time(config, "discrete.integrator");
  declare_sample_time(st);
  const std::string method = config.params.string("method");
  method_ = method == "backward_euler" ? Method::kBackwardEuler
            : method == "trapezoidal"  ? Method::kTrapezoidal
                                       : Method::kForwardEuler;
  k_times_period_ = config.params.number("k") * st.period;
  output_weight_ = method_ == Method::kForwardEuler   ? 0.0
                   : method_ == Method::kBackwardEuler ? k_times_period_
                                                       : 0.5 * k_times_period_;
  const bool fixed_width = x0_.size() > 1;
  const int width = fixed_width ? static_cast<int>(x0_.size()) : kInheritWidth;
  declare_input("u", width);
  declare_output("y", width,
                 method_ == Method::kForwardEuler ? Feedthrough::kNone : Feedthrough::kAll);
  if (fixed_width) declare_discrete_state(std::vector<double>(x0_.begin(), x0_.end()));
}

void DiscreteIntegrator::on_input_widths(std::span<const int> widths) {
  if (x0_.size() > 1) return;
  set_output_width(0, widths[0]);
  declare_discrete_state(std::vector<double>(widths[0], x0_[0]));
}

void DiscreteIntegrator::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  if (method_ == Method::kForwardEuler) {  // u may not be computed yet: do not read it
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = ctx.xd[i];
    return;
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ctx.xd[i] + output_weight_ * ctx.u[0][i];
}

void DiscreteIntegrator::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  // All three methods accumulate z_(k+1) = z_k + K T u_k; they differ in the output.
  for (std::size_t i = 0; i < xd_next.size(); ++i) {
    xd_next[i] = ctx.xd[i] + k_times_period_ * ctx.u[0][i];
  }
}

AEROBLOCKS_REGISTER_BLOCK(DiscreteIntegrator);

}  // namespace aeroblocks::blocks
