#include "blocks/sources/step.h"

namespace aeroblocks::blocks {

namespace {
constexpr int kBefore = 0;
constexpr int kAfter = 1;
}  // namespace

BlockSchema StepSource::schema() {
  BlockSchema s;
  s.type = "source.step";
  s.summary = "y = before for t < time, after for t >= time";
  s.description =
      "A step of height after - before at t = time. Continuous rate by default: the edge is "
      "the zero-crossing surface g = t - time, and the output is switched by a mode "
      "(0: before, 1: after), so the solver stops exactly at the edge and never integrates "
      "across it. Given a sample_time it becomes sampled and takes the value for its hit "
      "time (t >= time: after), with no zero crossing.";
  s.params = {
      number_param("time", "time of the edge", "s") | with_default(1.0),
      number_param("before", "output before the edge", "same as y") | with_default(0.0),
      number_param("after", "output from the edge on", "same as y") | with_default(1.0),
  };
  s.outputs = {{"y", "the step; width 1"}};
  s.sample_time = "continuous (edge located as a zero crossing); sampled if the diagram gives a sample_time";
  s.example_params = {{"time", 0.5}, {"before", 0.0}, {"after", 2.0}};
  return s;
}

StepSource::StepSource(const BlockConfig& config)
    : Block("source.step"),
      time_(config.params.number("time")),
      before_(config.params.number("before")),
      after_(config.params.number("after")) {
  declare_output("y", 1, Feedthrough::kNone);
  declare_modes({kBefore});
  if (config.sample_time) {
    declare_sample_time(*config.sample_time);
  } else {
    declare_sample_time(SampleTime::continuous());
    declare_zero_crossings(1);
  }
}

void StepSource::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  if (!ctx.integrating) ctx.mode[0] = ctx.t >= time_ ? kAfter : kBefore;
  y[0][0] = ctx.mode[0] == kAfter ? after_ : before_;
}

void StepSource::zero_crossings(const BlockContext& ctx, std::span<double> g) const {
  if (!g.empty()) g[0] = ctx.t - time_;
}

void StepSource::on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                                  std::span<int> modes) const {
  if (directions.empty()) return;
  if (directions[0] > 0) modes[0] = kAfter;
  if (directions[0] < 0) modes[0] = kBefore;  // only if time ran backwards (a restart)
}

AEROBLOCKS_REGISTER_BLOCK(StepSource);

}  // namespace aeroblocks::blocks
