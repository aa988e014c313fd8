#include "blocks/math/abs.h"

#include <vector>

namespace aeroblocks::blocks {

BlockSchema Abs::schema() {
  BlockSchema s;
  s.type = "math.abs";
  s.summary = "y = |u| element-wise";
  s.description =
      "The absolute value of each element. At continuous rate each element's sign is a mode "
      "(+1, -1) and u = 0 its zero-crossing surface: while integrating, y = mode * u even "
      "slightly past 0, so the sign change is located exactly by root finding.";
  s.inputs = {{"u", "any width"}};
  s.outputs = {{"y", "|u|; width of u (direct feedthrough)"}};
  s.sample_time = "inherited";
  return s;
}

Abs::Abs(const BlockConfig& config) : Block("math.abs") {
  declare_input("u");
  declare_output("y", kInheritWidth, Feedthrough::kAll);
  locate_crossings_ = !config.sample_time.has_value();
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

void Abs::on_input_widths(std::span<const int> widths) {
  set_output_width(0, widths[0]);
  declare_modes(std::vector<int>(widths[0], 1));
  if (locate_crossings_) declare_zero_crossings(widths[0]);
}

void Abs::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  const double* u = ctx.u[0];
  for (std::size_t e = 0; e < out.size(); ++e) {
    if (!ctx.integrating) ctx.mode[e] = u[e] >= 0.0 ? 1 : -1;
    out[e] = ctx.mode[e] * u[e];
  }
}

void Abs::zero_crossings(const BlockContext& ctx, std::span<double> g) const {
  for (std::size_t e = 0; e < g.size(); ++e) g[e] = ctx.u[0][e];
}

void Abs::on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                           std::span<int> modes) const {
  for (std::size_t e = 0; e < directions.size(); ++e) {
    if (directions[e] > 0) modes[e] = 1;
    if (directions[e] < 0) modes[e] = -1;
  }
}

AEROBLOCKS_REGISTER_BLOCK(Abs);

}  // namespace aeroblocks::blocks
