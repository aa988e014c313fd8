#include "runtime/core/expression.h"

#include <muParser.h>

#include <cmath>
#include <stdexcept>

namespace aeroblocks {

double ExpressionEvaluator::evaluate(const std::string& expression) const {
  try {
    mu::Parser parser;
    // muparser binds variables by address; copy them so the evaluator stays const.
    std::map<std::string, double> values = variables_;
    if (!values.count("pi")) values["pi"] = M_PI;
    if (!values.count("e")) values["e"] = M_E;
    for (auto& [name, value] : values) parser.DefineVar(name, &value);
    parser.SetExpr(expression);
    const double result = parser.Eval();
    if (!std::isfinite(result)) {
      throw std::invalid_argument("expression \"" + expression + "\" is not a finite number");
    }
    return result;
  } catch (const mu::Parser::exception_type& e) {
    throw std::invalid_argument("cannot evaluate \"" + expression + "\": " + e.GetMsg());
  }
}

}  // namespace aeroblocks
