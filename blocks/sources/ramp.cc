#include "blocks/sources/ramp.h"

namespace aeroblocks::blocks {

namespace {
constexpr int kHolding = 0;
constexpr int kRamping = 1;
}  // namespace

BlockSchema RampSource::schema() {
  BlockSchema s;
  s.type = "source.ramp";
  s.summary = "y = initial + slope max(0, t - start)";
  s.description =
      "A ramp that starts at t = start from the value `initial`. Continuous rate by default: "
      "the kink is the zero-crossing surface g = t - start with a mode (0: holding, "
      "1: ramping), so the solver stops exactly at it. Given a sample_time it becomes sampled "
      "and takes the value at its hit times, with no zero crossing.";
  s.params = {
      number_param("slope", "rate of change from start on", "units of y per s") | with_default(1.0),
      number_param("start", "time the ramp starts", "s") | with_default(0.0),
      number_param("initial", "output before start", "same as y") | with_default(0.0),
  };
  s.outputs = {{"y", "the ramp; width 1"}};
  s.sample_time = "continuous (kink located as a zero crossing); sampled if the diagram gives a sample_time";
  s.example_params = {{"slope", 2.0}, {"start", 1.0}, {"initial", -1.0}};
  return s;
}

RampSource::RampSource(const BlockConfig& config)
    : Block("source.ramp"),
      slope_(config.params.number("slope")),
      start_(config.params.number("start")),
      initial_(config.params.number("initial")) {
  declare_output("y", 1, Feedthrough::kNone);
  declare_modes({kHolding});
  if (config.sample_time) {
    declare_sample_time(*config.sample_time);
  } else {
    declare_sample_time(SampleTime::continuous());
    declare_zero_crossings(1);
  }
}

void RampSource::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  if (!ctx.integrating) ctx.mode[0] = ctx.t >= start_ ? kRamping : kHolding;
  // In the frozen ramping mode the formula is used even slightly before start, so the
  // right-hand side stays smooth while the solver locates the kink.
  y[0][0] = ctx.mode[0] == kRamping ? initial_ + slope_ * (ctx.t - start_) : initial_;
}

void RampSource::zero_crossings(const BlockContext& ctx, std::span<double> g) const {
  if (!g.empty()) g[0] = ctx.t - start_;
}

void RampSource::on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                                  std::span<int> modes) const {
  if (directions.empty()) return;
  if (directions[0] > 0) modes[0] = kRamping;
  if (directions[0] < 0) modes[0] = kHolding;
}

AEROBLOCKS_REGISTER_BLOCK(RampSource);

}  // namespace aeroblocks::blocks
