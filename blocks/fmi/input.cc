#include "blocks/fmi/input.h"

#include "blocks/discrete/discrete_sample_time.h"

namespace aeroblocks::blocks {

BlockSchema FmiInput::schema() {
  BlockSchema s;
  s.type = "fmi.input";
  s.summary = "an input of an exported FMU: a zero-order hold of the value the importer sets";
  s.description =
      "Where `aeroblocks export-fmu --input BLOCK.y` makes an FMU input. At each hit t_k the "
      "block outputs its external value (in an FMU: the input variables set with fmi2SetReal "
      "before fmi2DoStep(t_k, h); in process: `start`) and holds it until the next hit, as "
      "discrete.zoh holds its input. Its width is the length of `start`.";
  s.params = {vector_param("start", "the value before the first hit and in process; width = its length") |
              with_default(0.0)};
  s.outputs = {{"y", "the held input; width = length of start"}};
  s.sample_time = "discrete: needs sample_time (the FMU's communication step, or a divisor of it)";
  s.example_params = {{"start", {0.0}}};
  return s;
}

FmiInput::FmiInput(const BlockConfig& config) : Block("fmi.input") {
  start_ = config.params.vector("start");
  if (start_.size() == 0) config.params.fail("start", "expected at least one number");
  declare_sample_time(require_discrete_sample_time(config, "fmi.input"));
  declare_output("y", width(), Feedthrough::kNone);
}

void FmiInput::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = bound_ ? bound_[i] : start_[static_cast<Eigen::Index>(i)];
}

AEROBLOCKS_REGISTER_BLOCK(FmiInput);

}  // namespace aeroblocks::blocks
