// Harness (b): parameter expressions ("V_factor*V_F", "2*pi*f"), as a diagram's parameters and
// block parameters are evaluated. The result is a finite number, the same on a second
// evaluation, or std::invalid_argument (what Params turns into an InputError); anything else,
// a crash, a hang or a sanitizer report is a defect.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fuzz/harness_support.h"
#include "runtime/core/expression.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using aeroblocks::ExpressionEvaluator;
  static const ExpressionEvaluator evaluator({{"V", 114.09}, {"V_F", 108.66}, {"V_factor", 1.05}, {"f", 4.23}});
  const std::string expression(reinterpret_cast<const char*>(data), size);
  double first = 0.0;
  try {
    first = evaluator.evaluate(expression);
  } catch (const std::invalid_argument& e) {
    if (aeroblocks::fuzz::verbose()) std::fprintf(stderr, "expression_fuzzer: %s\n", e.what());
    return 0;
  } catch (const std::exception& e) {
    aeroblocks::fuzz::reject("expression_fuzzer", "a bad expression must raise std::invalid_argument, not", e.what());
  }
  if (!std::isfinite(first)) aeroblocks::fuzz::reject("expression_fuzzer", "a result must be finite", expression.c_str());
  double second = 0.0;
  try {
    second = evaluator.evaluate(expression);
  } catch (const std::exception& e) {
    aeroblocks::fuzz::reject("expression_fuzzer", "the second evaluation failed where the first did not", e.what());
  }
  if (aeroblocks::fuzz::verbose()) std::fprintf(stderr, "expression_fuzzer: %s = %.17g\n", expression.c_str(), first);
  if (std::memcmp(&first, &second, sizeof first) != 0) {
    aeroblocks::fuzz::reject("expression_fuzzer", "two evaluations differ", expression.c_str());
  }
  return 0;
}
