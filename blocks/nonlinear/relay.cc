#include "blocks/nonlinear/relay.h"

#include <sstream>
#include <vector>

namespace aeroblocks::blocks {

namespace {
constexpr int kOff = 0;
constexpr int kOn = 1;
}  // namespace

BlockSchema Relay::schema() {
  BlockSchema s;
  s.type = "nonlinear.relay";
  s.summary = "on/off with hysteresis: on at u >= on_threshold, off at u <= off_threshold";
  s.description =
      "Each element is on (output on_value) or off (off_value). An off element switches on "
      "when u reaches on_threshold; an on element switches off when u falls to off_threshold. "
      "Between the thresholds it keeps its state (hysteresis). The state is a mode; at "
      "continuous rate the threshold the element waits for is its zero-crossing surface, so "
      "switching instants are located exactly.";
  s.params = {
      number_param("on_threshold", "u at which an off element switches on", "same as u") |
          with_default(0.5),
      number_param("off_threshold", "u at which an on element switches off (<= on_threshold)",
                   "same as u") |
          with_default(-0.5),
      number_param("on_value", "output while on", "same as y") | with_default(1.0),
      number_param("off_value", "output while off", "same as y") | with_default(0.0),
      boolean_param("initially_on", "state at the start when u is between the thresholds") |
          with_default(false),
  };
  s.inputs = {{"u", "any width"}};
  s.outputs = {{"y", "on_value or off_value per element; width of u (direct feedthrough)"}};
  s.sample_time = "inherited (zero crossings are used at continuous rate)";
  s.example_params = {{"on_threshold", 0.2}, {"off_threshold", -0.2}, {"on_value", 2.0}};
  return s;
}

Relay::Relay(const BlockConfig& config)
    : Block("nonlinear.relay"),
      on_threshold_(config.params.number("on_threshold")),
      off_threshold_(config.params.number("off_threshold")),
      on_value_(config.params.number("on_value")),
      off_value_(config.params.number("off_value")),
      initially_on_(config.params.boolean("initially_on")) {
  if (off_threshold_ > on_threshold_) {
    std::ostringstream m;
    m << "off_threshold (" << off_threshold_ << ") must not exceed on_threshold ("
      << on_threshold_ << ")";
    config.params.fail("off_threshold", m.str());
  }
  declare_input("u");
  declare_output("y", kInheritWidth, Feedthrough::kAll);
  locate_crossings_ = !config.sample_time.has_value();
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

void Relay::on_input_widths(std::span<const int> widths) {
  set_output_width(0, widths[0]);
  declare_modes(std::vector<int>(widths[0], initially_on_ ? kOn : kOff));
  if (locate_crossings_) declare_zero_crossings(widths[0]);
}

void Relay::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  const double* u = ctx.u[0];
  for (std::size_t e = 0; e < out.size(); ++e) {
    if (!ctx.integrating) {
      if (ctx.mode[e] == kOff && u[e] >= on_threshold_) ctx.mode[e] = kOn;
      else if (ctx.mode[e] == kOn && u[e] <= off_threshold_) ctx.mode[e] = kOff;
    }
    out[e] = ctx.mode[e] == kOn ? on_value_ : off_value_;
  }
}

void Relay::zero_crossings(const BlockContext& ctx, std::span<double> g) const {
  const double* u = ctx.u[0];
  for (std::size_t e = 0; e < g.size(); ++e) {
    g[e] = u[e] - (ctx.mode[e] == kOn ? off_threshold_ : on_threshold_);
  }
}

void Relay::on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                             std::span<int> modes) const {
  for (std::size_t e = 0; e < directions.size(); ++e) {
    if (modes[e] == kOff && directions[e] > 0) modes[e] = kOn;
    else if (modes[e] == kOn && directions[e] < 0) modes[e] = kOff;
  }
}

AEROBLOCKS_REGISTER_BLOCK(Relay);

}  // namespace aeroblocks::blocks
