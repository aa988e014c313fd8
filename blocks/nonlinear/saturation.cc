#include "blocks/nonlinear/saturation.h"

#include <sstream>
#include <vector>

namespace aeroblocks::blocks {

BlockSchema Saturation::schema() {
  BlockSchema s;
  s.type = "nonlinear.saturation";
  s.summary = "y = min(max(u, lower), upper) element-wise";
  s.description =
      "Limits each element of u to [lower, upper]. At continuous rate each element has a "
      "mode (-1: at lower, 0: linear, +1: at upper) and two zero-crossing surfaces "
      "u - lower and u - upper. Modes are set from u at initialization, sample hits and "
      "events, and switched at located crossings; while integrating the frozen mode decides "
      "the output (even slightly past a limit), so the switching instant is found exactly by "
      "root finding instead of being smeared over a solver step.";
  s.params = {
      number_param("lower", "lower limit", "same as u") | with_default(-1.0),
      number_param("upper", "upper limit (>= lower)", "same as u") | with_default(1.0),
  };
  s.inputs = {{"u", "any width"}};
  s.outputs = {{"y", "the limited signal; width of u (direct feedthrough)"}};
  s.sample_time = "inherited (zero crossings are used at continuous rate)";
  s.example_params = {{"lower", -0.2}, {"upper", 0.5}};
  return s;
}

Saturation::Saturation(const BlockConfig& config)
    : Block("nonlinear.saturation"),
      lower_(config.params.number("lower")),
      upper_(config.params.number("upper")) {
  if (lower_ > upper_) {
    std::ostringstream m;
    m << "lower (" << lower_ << ") must not exceed upper (" << upper_ << ")";
    config.params.fail("lower", m.str());
  }
  declare_input("u");
  declare_output("y", kInheritWidth, Feedthrough::kAll);
  locate_crossings_ = !config.sample_time.has_value();
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

void Saturation::on_input_widths(std::span<const int> widths) {
  set_output_width(0, widths[0]);
  declare_modes(std::vector<int>(widths[0], kLinear));
  if (locate_crossings_) declare_zero_crossings(2 * widths[0]);
}

void Saturation::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  const double* u = ctx.u[0];
  for (std::size_t e = 0; e < out.size(); ++e) {
    if (!ctx.integrating) {
      ctx.mode[e] = u[e] >= upper_ ? kUpper : (u[e] <= lower_ ? kLower : kLinear);
    }
    switch (ctx.mode[e]) {
      case kUpper: out[e] = upper_; break;
      case kLower: out[e] = lower_; break;
      default: out[e] = u[e]; break;
    }
  }
}

void Saturation::zero_crossings(const BlockContext& ctx, std::span<double> g) const {
  const double* u = ctx.u[0];
  for (std::size_t e = 0; 2 * e + 1 < g.size(); ++e) {
    g[2 * e] = u[e] - lower_;
    g[2 * e + 1] = u[e] - upper_;
  }
}

void Saturation::on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                                  std::span<int> modes) const {
  for (std::size_t e = 0; 2 * e + 1 < directions.size(); ++e) {
    const int through_lower = directions[2 * e];
    const int through_upper = directions[2 * e + 1];
    // A jump across both limits in one step ends beyond the one crossed last in its
    // direction of travel.
    if (through_upper > 0) {
      modes[e] = kUpper;
    } else if (through_lower < 0) {
      modes[e] = kLower;
    } else if (through_upper < 0 || through_lower > 0) {
      modes[e] = kLinear;
    }
  }
}

AEROBLOCKS_REGISTER_BLOCK(Saturation);

}  // namespace aeroblocks::blocks
