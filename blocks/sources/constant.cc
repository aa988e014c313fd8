#include "blocks/sources/constant.h"

namespace aeroblocks::blocks {

BlockSchema ConstantSource::schema() {
  BlockSchema s;
  s.type = "source.constant";
  s.summary = "y = value (a constant vector)";
  s.description =
      "Outputs a constant vector whose width is the length of `value`. Its sample time is "
      "constant (evaluated once at initialization) unless the diagram gives it a sample_time.";
  s.params = {vector_param("value", "the output: a number or a list of numbers", "same as y") |
              with_default(1.0)};
  s.outputs = {{"y", "value; width = length of value"}};
  s.sample_time = "constant; sampled if the diagram gives a sample_time";
  s.example_params = {{"value", {1.0, -2.0}}};
  return s;
}

ConstantSource::ConstantSource(const BlockConfig& config) : Block("source.constant") {
  value_ = config.params.vector("value");
  if (value_.size() == 0) config.params.fail("value", "expected at least one number");
  declare_output("y", static_cast<int>(value_.size()), Feedthrough::kNone);
  declare_sample_time(config.sample_time.value_or(SampleTime::constant()));
}

void ConstantSource::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = value_[static_cast<Eigen::Index>(i)];
}

AEROBLOCKS_REGISTER_BLOCK(ConstantSource);

}  // namespace aeroblocks::blocks
