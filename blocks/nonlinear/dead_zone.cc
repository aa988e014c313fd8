#include "blocks/nonlinear/dead_zone.h"

#include <sstream>
#include <vector>

namespace aeroblocks::blocks {

BlockSchema DeadZone::schema() {
  BlockSchema s;
  s.type = "nonlinear.dead_zone";
  s.summary = "y = 0 on [start, end], u - end above it, u - start below it (element-wise)";
  s.description =
      "A dead band around zero (or any interval): the output is continuous, with slope 0 "
      "inside and 1 outside. At continuous rate each element has a mode (-1: below, 0: dead, "
      "+1: above) and the surfaces u - start and u - end, handled as in nonlinear.saturation "
      "so the corners are located exactly.";
  s.params = {
      number_param("start", "lower edge of the dead band", "same as u") | with_default(-0.5),
      number_param("end", "upper edge of the dead band (>= start)", "same as u") | with_default(0.5),
  };
  s.inputs = {{"u", "any width"}};
  s.outputs = {{"y", "width of u (direct feedthrough)"}};
  s.sample_time = "inherited (zero crossings are used at continuous rate)";
  s.example_params = {{"start", -0.1}, {"end", 0.2}};
  return s;
}

DeadZone::DeadZone(const BlockConfig& config)
    : Block("nonlinear.dead_zone"),
      start_(config.params.number("start")),
      end_(config.params.number("end")) {
  if (start_ > end_) {
    std::ostringstream m;
    m << "start (" << start_ << ") must not exceed end (" << end_ << ")";
    config.params.fail("start", m.str());
  }
  declare_input("u");
  declare_output("y", kInheritWidth, Feedthrough::kAll);
  locate_crossings_ = !config.sample_time.has_value();
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

void DeadZone::on_input_widths(std::span<const int> widths) {
  set_output_width(0, widths[0]);
  declare_modes(std::vector<int>(widths[0], kDead));
  if (locate_crossings_) declare_zero_crossings(2 * widths[0]);
}

void DeadZone::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  const double* u = ctx.u[0];
  for (std::size_t e = 0; e < out.size(); ++e) {
    if (!ctx.integrating) ctx.mode[e] = u[e] > end_ ? kAbove : (u[e] < start_ ? kBelow : kDead);
    switch (ctx.mode[e]) {
      case kAbove: out[e] = u[e] - end_; break;
      case kBelow: out[e] = u[e] - start_; break;
      default: out[e] = 0.0; break;
    }
  }
}

void DeadZone::zero_crossings(const BlockContext& ctx, std::span<double> g) const {
  const double* u = ctx.u[0];
  for (std::size_t e = 0; 2 * e + 1 < g.size(); ++e) {
    g[2 * e] = u[e] - start_;
    g[2 * e + 1] = u[e] - end_;
  }
}

void DeadZone::on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                                std::span<int> modes) const {
  for (std::size_t e = 0; 2 * e + 1 < directions.size(); ++e) {
    const int through_start = directions[2 * e];
    const int through_end = directions[2 * e + 1];
    if (through_end > 0) {
      modes[e] = kAbove;
    } else if (through_start < 0) {
      modes[e] = kBelow;
    } else if (through_end < 0 || through_start > 0) {
      modes[e] = kDead;
    }
  }
}

AEROBLOCKS_REGISTER_BLOCK(DeadZone);

}  // namespace aeroblocks::blocks
