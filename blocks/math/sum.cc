#include "blocks/math/sum.h"

#include "runtime/core/errors.h"

namespace aeroblocks::blocks {

BlockSchema Sum::schema() {
  BlockSchema s;
  s.type = "math.sum";
  s.summary = "y = s1 u1 + s2 u2 + ... element-wise; signs such as \"+-+\"";
  s.description =
      "Adds or subtracts its inputs element by element. `signs` has one character per input, "
      "'+' or '-', and sets the number of inputs u1..un. Every input must have the same width; "
      "y has that width. Direct feedthrough from every input.";
  s.params = {string_param("signs", "one '+' or '-' per input, e.g. \"+-\" for y = u1 - u2") |
              with_default("++")};
  s.inputs = {{"u*", "u1..un, one per sign; all of the same width"}};
  s.outputs = {{"y", "the signed sum; width of the inputs (direct feedthrough)"}};
  s.sample_time = "inherited";
  s.example_params = {{"signs", "+-+"}};
  return s;
}

Sum::Sum(const BlockConfig& config)
    : Block("math.sum"), file_(config.params.environment().file), id_(config.id) {
  const std::string signs = config.params.string("signs");
  if (signs.empty()) config.params.fail("signs", "expected at least one sign, e.g. \"+-\"");
  for (std::size_t i = 0; i < signs.size(); ++i) {
    const char c = signs[i];
    if (c != '+' && c != '-') {
      config.params.fail("signs", "expected only '+' and '-' (one per input), got '" +
                                      std::string(1, c) + "' at position " +
                                      std::to_string(i + 1) + " of \"" + signs + "\"");
    }
    signs_.push_back(c == '+' ? 1.0 : -1.0);
    declare_input("u" + std::to_string(i + 1));
  }
  declare_output("y", kInheritWidth, Feedthrough::kAll);
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

void Sum::on_input_widths(std::span<const int> widths) {
  for (std::size_t i = 1; i < widths.size(); ++i) {
    if (widths[i] != widths[0]) {
      throw InputError(ErrorLocation{file_, id_, "u" + std::to_string(i + 1)},
                       "width " + std::to_string(widths[i]) + " differs from the width of u1 (" +
                           std::to_string(widths[0]) +
                           "): math.sum adds element-wise, so every input must have the same width");
    }
  }
  set_output_width(0, widths[0]);
}

void Sum::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t e = 0; e < out.size(); ++e) {
    double acc = 0.0;
    for (std::size_t i = 0; i < signs_.size(); ++i) acc += signs_[i] * ctx.u[i][e];
    out[e] = acc;
  }
}

AEROBLOCKS_REGISTER_BLOCK(Sum);

}  // namespace aeroblocks::blocks
