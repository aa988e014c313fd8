#include "blocks/sources/pulse.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "runtime/core/errors.h"

namespace aeroblocks::blocks {

namespace {
constexpr int kCycle = 0;
constexpr int kHigh = 1;

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

BlockSchema PulseSource::schema() {
  BlockSchema s;
  s.type = "source.pulse";
  s.summary = "periodic pulse: amplitude on [delay + k period, delay + k period + width), else 0";
  s.description =
      "A rectangular pulse train starting at t = delay. The high time is `width` seconds, or "
      "duty * period when width is not given (give one of them). Continuous rate by default: "
      "each edge is located as a zero crossing of g = t - next_edge, where the next edge is "
      "fixed by the modes {cycle, high} between events, so the solver stops exactly at every "
      "edge. Given a sample_time it becomes sampled and takes the value at its hit times "
      "(an edge at a hit counts as passed).";
  s.params = {
      number_param("period", "time between rising edges", "s") | with_default(1.0) | above(0.0),
      number_param("duty", "high fraction of the period (used when width is not given)", "-") |
          with_default(0.5) | above(0.0) | at_most(1.0),
      number_param("width", "high time; 0: use duty (must be < period)", "s") | with_default(0.0) |
          at_least(0.0),
      number_param("amplitude", "output while high (0 while low)", "same as y") | with_default(1.0),
      number_param("delay", "time of the first rising edge", "s") | with_default(0.0) | at_least(0.0),
  };
  s.outputs = {{"y", "the pulse; width 1"}};
  s.sample_time = "continuous (edges located as zero crossings); sampled if the diagram gives a sample_time";
  s.example_params = {{"period", 0.5}, {"width", 0.1}, {"amplitude", 3.0}, {"delay", 0.2}};
  return s;
}

PulseSource::PulseSource(const BlockConfig& config)
    : Block("source.pulse"),
      id_(config.id),
      period_(config.params.number("period")),
      amplitude_(config.params.number("amplitude")),
      delay_(config.params.number("delay")) {
  const auto& p = config.params;
  if (p.given("width") && p.given("duty")) {
    p.fail("width", "give either width (seconds) or duty (fraction of the period), not both");
  }
  if (p.given("width")) {
    width_ = p.number("width");
    if (!(width_ > 0.0 && width_ < period_)) {
      p.fail("width", "expected 0 < width < period (" + number_text(period_) + " s), got " +
                          number_text(width_));
    }
  } else {
    const double duty = p.number("duty");
    if (duty >= 1.0) p.fail("duty", "expected 0 < duty < 1: a duty of 1 is a constant, use source.constant");
    width_ = duty * period_;
  }
  declare_output("y", 1, Feedthrough::kNone);
  declare_modes({0, 0});
  if (config.sample_time) {
    declare_sample_time(*config.sample_time);
  } else {
    declare_sample_time(SampleTime::continuous());
    declare_zero_crossings(1);
  }
}

double PulseSource::next_edge(int cycle, bool high) const {
  const double rising = delay_ + static_cast<double>(cycle) * period_;
  return high ? rising + width_ : rising;
}

void PulseSource::set_modes_from_time(double t, int* modes) const {
  if (t < delay_) {
    modes[kCycle] = 0;
    modes[kHigh] = 0;
    return;
  }
  const double cycles = std::floor((t - delay_) / period_);
  if (cycles > static_cast<double>(std::numeric_limits<int>::max() - 2)) {
    throw RunError("block '" + id_ + "': source.pulse cannot count more than 2^31 periods");
  }
  int k = static_cast<int>(cycles);
  // The division can be off by one at an edge: settle k so that rising(k) <= t < rising(k+1).
  while (k > 0 && t < next_edge(k, false)) --k;
  while (t >= next_edge(k + 1, false)) ++k;
  if (t < next_edge(k, true)) {
    modes[kCycle] = k;
    modes[kHigh] = 1;
  } else {
    modes[kCycle] = k + 1;
    modes[kHigh] = 0;
  }
}

void PulseSource::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  if (!ctx.integrating) set_modes_from_time(ctx.t, ctx.mode);
  y[0][0] = ctx.mode[kHigh] ? amplitude_ : 0.0;
}

void PulseSource::zero_crossings(const BlockContext& ctx, std::span<double> g) const {
  if (!g.empty()) g[0] = ctx.t - next_edge(ctx.mode[kCycle], ctx.mode[kHigh] != 0);
}

void PulseSource::on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                                   std::span<int> modes) const {
  if (directions.empty() || directions[0] <= 0) return;
  if (modes[kHigh]) {
    modes[kCycle] += 1;
    modes[kHigh] = 0;
  } else {
    modes[kHigh] = 1;
  }
}

AEROBLOCKS_REGISTER_BLOCK(PulseSource);

}  // namespace aeroblocks::blocks
