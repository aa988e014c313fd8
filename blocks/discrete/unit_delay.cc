#include "blocks/discrete/unit_delay.h"

#include <vector>

#include "blocks/discrete/discrete_sample_time.h"

namespace aeroblocks::blocks {

BlockSchema UnitDelay::schema() {
  BlockSchema s;
  s.type = "discrete.unit_delay";
  s.summary = "y_k = u_(k-1) (z^-1), y_0 = x0";
  s.description =
      "Delays its input by one sample: y_k = z_k and z_(k+1) = u_k, with z_0 = x0. No direct "
      "feedthrough, so it breaks algebraic loops. A scalar x0 gives an input of inherited "
      "width; a vector x0 fixes the width.";
  s.params = {vector_param("x0", "initial output: a number (any width) or one per element",
                           "same as u") |
              with_default(0.0)};
  s.inputs = {{"u", "width of x0 if x0 is a vector, else inherited"}};
  s.outputs = {{"y", "the previous sample; width of u (no direct feedthrough)"}};
  s.sample_time = "discrete: needs sample_time {period, offset}";
  s.example_params = {{"x0", 1.5}};
  return s;
}

UnitDelay::UnitDelay(const BlockConfig& config)
    : Block("discrete.unit_delay"), x0_(config.params.vector("x0")) {
  declare_sample_time(require_discrete_sample_time(config, "discrete.unit_delay"));
  const bool fixed_width = x0_.size() > 1;
  const int width = fixed_width ? static_cast<int>(x0_.size()) : kInheritWidth;
  declare_input("u", width);
  declare_output("y", width, Feedthrough::kNone);
  if (fixed_width) declare_discrete_state(std::vector<double>(x0_.begin(), x0_.end()));
}

void UnitDelay::on_input_widths(std::span<const int> widths) {
  if (x0_.size() > 1) return;
  set_output_width(0, widths[0]);
  declare_discrete_state(std::vector<double>(widths[0], x0_[0]));
}

void UnitDelay::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ctx.xd[i];
}

void UnitDelay::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  for (std::size_t i = 0; i < xd_next.size(); ++i) xd_next[i] = ctx.u[0][i];
}

AEROBLOCKS_REGISTER_BLOCK(UnitDelay);

}  // namespace aeroblocks::blocks
