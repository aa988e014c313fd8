#include "blocks/sinks/recorder.h"

namespace aeroblocks::blocks {

BlockSchema Recorder::schema() {
  BlockSchema s;
  s.type = "sink.recorder";
  s.summary = "records its input under a name (a CSV column per element)";
  s.description =
      "A sink: the simulator records its input at every recorded instant, like an entry of "
      "the diagram's `record` list. The name defaults to the block id. No outputs.";
  s.params = {string_param("name", "column name; empty: the block id") | with_default("")};
  s.inputs = {{"u", "the signal to record; any width"}};
  s.sample_time = "inherited";
  s.example_params = {{"name", "theta"}};
  return s;
}

Recorder::Recorder(const BlockConfig& config) : Block("sink.recorder") {
  name_ = config.params.string("name");
  if (name_.empty()) name_ = config.id;
  declare_input("u");
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

AEROBLOCKS_REGISTER_BLOCK(Recorder);

}  // namespace aeroblocks::blocks
