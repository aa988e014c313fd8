#include "blocks/discrete/zoh.h"

#include "blocks/discrete/discrete_sample_time.h"

namespace aeroblocks::blocks {

BlockSchema ZeroOrderHold::schema() {
  BlockSchema s;
  s.type = "discrete.zoh";
  s.summary = "zero-order hold: y_k = u(t_k), held until the next hit";
  s.description =
      "Samples its input at its hits t_k = offset + k period and holds it: y(t) = u(t_k) on "
      "[t_k, t_k+1). Direct feedthrough (y_k reads u_k at the same hit), no state. The "
      "standard sampler between a continuous plant and a discrete controller.";
  s.inputs = {{"u", "any width"}};
  s.outputs = {{"y", "the held sample; width of u (direct feedthrough)"}};
  s.sample_time = "discrete: needs sample_time {period, offset}";
  return s;
}

ZeroOrderHold::ZeroOrderHold(const BlockConfig& config) : Block("discrete.zoh") {
  declare_sample_time(require_discrete_sample_time(config, "discrete.zoh"));
  declare_input("u");
  declare_output("y", kInheritWidth, Feedthrough::kAll);
}

void ZeroOrderHold::on_input_widths(std::span<const int> widths) { set_output_width(0, widths[0]); }

void ZeroOrderHold::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ctx.u[0][i];
}

AEROBLOCKS_REGISTER_BLOCK(ZeroOrderHold);

}  // namespace aeroblocks::blocks
