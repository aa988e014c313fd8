// Numeric parameter expressions ("2*pi*f", "1/21000") over the diagram's named parameters,
// evaluated once at compile time with muparser.
#pragma once

#include <map>
#include <string>

namespace aeroblocks {

class ExpressionEvaluator {
 public:
  ExpressionEvaluator() = default;
  explicit ExpressionEvaluator(std::map<std::string, double> variables)
      : variables_(std::move(variables)) {}

  // Throws std::invalid_argument with muparser's explanation on a bad expression.
  double evaluate(const std::string& expression) const;

  const std::map<std::string, double>& variables() const { return variables_; }
  void set(const std::string& name, double value) { variables_[name] = value; }

 private:
  std::map<std::string, double> variables_;
};

}  // namespace aeroblocks
