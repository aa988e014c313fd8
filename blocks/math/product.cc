#include "blocks/math/product.h"

#include "runtime/core/errors.h"

namespace aeroblocks::blocks {

BlockSchema Product::schema() {
  BlockSchema s;
  s.type = "math.product";
  s.summary = "element-wise y = u1 * u2 / u3 ...; ops such as \"*/\"";
  s.description =
      "Multiplies or divides its inputs element by element, starting from 1: ops \"*/\" gives "
      "y = u1 / u2, \"/\" gives y = 1 / u1. `ops` has one character per input ('*' or '/') "
      "and sets the number of inputs u1..un; every input must have the same width. A division "
      "by zero gives an infinite output, which the simulator reports when it reaches a state.";
  s.params = {string_param("ops", "one '*' or '/' per input, e.g. \"*/\" for y = u1 / u2") |
              with_default("**")};
  s.inputs = {{"u*", "u1..un, one per op; all of the same width"}};
  s.outputs = {{"y", "the element-wise product; width of the inputs (direct feedthrough)"}};
  s.sample_time = "inherited";
  s.example_params = {{"ops", "**/"}};
  return s;
}

Product::Product(const BlockConfig& config)
    : Block("math.product"), file_(config.params.environment().file), id_(config.id) {
  const std::string ops = config.params.string("ops");
  if (ops.empty()) config.params.fail("ops", "expected at least one op, e.g. \"*/\"");
  for (std::size_t i = 0; i < ops.size(); ++i) {
    const char c = ops[i];
    if (c != '*' && c != '/') {
      config.params.fail("ops", "expected only '*' and '/' (one per input), got '" +
                                    std::string(1, c) + "' at position " + std::to_string(i + 1) +
                                    " of \"" + ops + "\"");
    }
    divide_.push_back(c == '/');
    declare_input("u" + std::to_string(i + 1));
  }
  declare_output("y", kInheritWidth, Feedthrough::kAll);
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

void Product::on_input_widths(std::span<const int> widths) {
  for (std::size_t i = 1; i < widths.size(); ++i) {
    if (widths[i] != widths[0]) {
      throw InputError(ErrorLocation{file_, id_, "u" + std::to_string(i + 1)},
                       "width " + std::to_string(widths[i]) + " differs from the width of u1 (" +
                           std::to_string(widths[0]) +
                           "): math.product works element-wise, so every input must have the same width");
    }
  }
  set_output_width(0, widths[0]);
}

void Product::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t e = 0; e < out.size(); ++e) {
    double acc = 1.0;
    for (std::size_t i = 0; i < divide_.size(); ++i) {
      acc = divide_[i] ? acc / ctx.u[i][e] : acc * ctx.u[i][e];
    }
    out[e] = acc;
  }
}

AEROBLOCKS_REGISTER_BLOCK(Product);

}  // namespace aeroblocks::blocks
