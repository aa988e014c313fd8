#include "blocks/sources/clock.h"

namespace aeroblocks::blocks {

BlockSchema ClockSource::schema() {
  BlockSchema s;
  s.type = "source.clock";
  s.summary = "y = t (the simulation time)";
  s.description =
      "Outputs the simulation time. Continuous rate by default; given a sample_time it "
      "becomes sampled and outputs its hit times, held between hits.";
  s.outputs = {{"y", "the time in s; width 1"}};
  s.sample_time = "continuous; sampled if the diagram gives a sample_time";
  return s;
}

ClockSource::ClockSource(const BlockConfig& config) : Block("source.clock") {
  declare_output("y", 1, Feedthrough::kNone);
  declare_sample_time(config.sample_time.value_or(SampleTime::continuous()));
}

void ClockSource::outputs(const BlockContext& ctx, const BlockOutputs& y) const { y[0][0] = ctx.t; }

AEROBLOCKS_REGISTER_BLOCK(ClockSource);

}  // namespace aeroblocks::blocks
