#include "blocks/sources/sine.h"

#include <cmath>
#include <numbers>

namespace aeroblocks::blocks {

BlockSchema SineSource::schema() {
  BlockSchema s;
  s.type = "source.sine";
  s.summary = "y = amplitude sin(2 pi frequency t + phase) + bias";
  s.description =
      "A sine wave of the simulation time t. Continuous rate by default (evaluated at every "
      "solver evaluation); given a sample_time it becomes sampled and takes the value at its "
      "hit times.";
  s.params = {
      number_param("amplitude", "peak amplitude", "same as y") | with_default(1.0),
      number_param("frequency", "frequency", "Hz") | with_default(1.0) | at_least(0.0),
      number_param("phase", "phase at t = 0", "rad") | with_default(0.0),
      number_param("bias", "offset added to the sine", "same as y") | with_default(0.0),
  };
  s.outputs = {{"y", "the sine; width 1"}};
  s.sample_time = "continuous; sampled if the diagram gives a sample_time";
  s.example_params = {{"amplitude", 2.0}, {"frequency", 0.5}, {"phase", 0.1}, {"bias", 1.0}};
  return s;
}

SineSource::SineSource(const BlockConfig& config)
    : Block("source.sine"),
      amplitude_(config.params.number("amplitude")),
      omega_(2.0 * std::numbers::pi * config.params.number("frequency")),
      phase_(config.params.number("phase")),
      bias_(config.params.number("bias")) {
  declare_output("y", 1, Feedthrough::kNone);
  declare_sample_time(config.sample_time.value_or(SampleTime::continuous()));
}

void SineSource::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  y[0][0] = amplitude_ * std::sin(omega_ * ctx.t + phase_) + bias_;
}

AEROBLOCKS_REGISTER_BLOCK(SineSource);

}  // namespace aeroblocks::blocks
