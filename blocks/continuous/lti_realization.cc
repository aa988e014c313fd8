#include "blocks/continuous/lti_realization.h"

#include <sstream>

namespace aeroblocks::blocks {

namespace {
std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}
std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

std::vector<ParamDecl> state_space_param_decls(const std::string& state_unit) {
  return {
      matrix_param("A", "state matrix, n x n, rows [[...], ...]", state_unit),
      matrix_param("B", "input matrix, n x m (a column is [[b1], [b2]])", state_unit),
      matrix_param("C", "output matrix, p x n", "units of y per units of x"),
      matrix_param("D", "feedthrough matrix, p x m; 0: zeros (no direct feedthrough)",
                   "units of y per units of u") |
          with_default(0.0),
      vector_param("x0", "initial state, length n; a single number fills every element",
                   "units of x") |
          with_default(0.0),
  };
}

StateSpaceMatrices read_state_space(const Params& params) {
  StateSpaceMatrices m;
  m.a = params.matrix("A");
  m.b = params.matrix("B");
  m.c = params.matrix("C");
  m.d = params.matrix("D");
  const Eigen::VectorXd x0 = params.vector("x0");
  if (m.a.size() == 0 || m.a.rows() != m.a.cols()) {
    params.fail("A", "expected a non-empty square matrix (n x n), got " + shape(m.a) +
                         "; for a static gain use math.gain");
  }
  const Eigen::Index n = m.a.rows();
  if (m.b.size() == 0 || m.b.rows() != n) {
    params.fail("B", "is " + shape(m.b) + ", expected " + std::to_string(n) +
                         " rows (the rows of A); write a column as [[1], [0]]");
  }
  if (m.c.size() == 0 || m.c.cols() != n) {
    params.fail("C", "is " + shape(m.c) + ", expected " + std::to_string(n) +
                         " columns (the columns of A)");
  }
  const Eigen::Index inputs = m.b.cols();
  const Eigen::Index outputs = m.c.rows();
  if (m.d.rows() == 1 && m.d.cols() == 1 && m.d(0, 0) == 0.0) {
    m.d = Eigen::MatrixXd::Zero(outputs, inputs);
  } else if (m.d.rows() != outputs || m.d.cols() != inputs) {
    params.fail("D", "is " + shape(m.d) + ", expected " + std::to_string(outputs) + "x" +
                         std::to_string(inputs) + " (rows of C x columns of B), or 0");
  }
  if (x0.size() == 1) {
    m.x0 = Eigen::VectorXd::Constant(n, x0[0]);
  } else if (x0.size() == n) {
    m.x0 = x0;
  } else {
    params.fail("x0", "has " + std::to_string(x0.size()) + " elements, expected " +
                          std::to_string(n) + " (the order of A) or a single number");
  }
  return m;
}

CompanionRealization companion_realization(const Eigen::VectorXd& num, const Eigen::VectorXd& den) {
  const int n = static_cast<int>(den.size()) - 1;
  CompanionRealization r;
  r.d = num[0];
  r.last_row.resize(n);
  r.c.resize(n);
  for (int i = 0; i < n; ++i) {
    r.last_row[i] = -den[n - i];
    r.c[i] = num[n - i] - den[n - i] * num[0];
  }
  return r;
}

StateSpaceMatrices CompanionRealization::matrices() const {
  const int n = order();
  StateSpaceMatrices m;
  m.a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) m.a(i, i + 1) = 1.0;
  if (n > 0) m.a.row(n - 1) = last_row.transpose();
  m.b = Eigen::MatrixXd::Zero(n, 1);
  if (n > 0) m.b(n - 1, 0) = 1.0;
  m.c = c.transpose();
  m.d = Eigen::MatrixXd::Constant(1, 1, d);
  m.x0 = Eigen::VectorXd::Zero(n);
  return m;
}

CompanionRealization read_continuous_transfer_function(const Params& params) {
  Eigen::VectorXd num = params.vector("num");
  const Eigen::VectorXd den = params.vector("den");
  if (den[0] == 0.0) {
    params.fail("den", "the leading coefficient (of the highest power of s) must not be 0; "
                       "drop leading zeros");
  }
  // Leading zeros of num only pad it to the length of den.
  Eigen::Index first = 0;
  while (first + 1 < num.size() && num[first] == 0.0) ++first;
  num = num.tail(num.size() - first).eval();
  const Eigen::Index n = den.size() - 1;
  if (num.size() - 1 > n) {
    params.fail("num", "improper transfer function: num has degree " +
                           std::to_string(num.size() - 1) + " in s but den only " +
                           std::to_string(n) + "; deg num <= deg den is required");
  }
  Eigen::VectorXd padded = Eigen::VectorXd::Zero(n + 1);
  padded.tail(num.size()) = num;
  return companion_realization(padded / den[0], den / den[0]);
}

CompanionRealization read_discrete_transfer_function(const Params& params) {
  const Eigen::VectorXd num = params.vector("num");
  const Eigen::VectorXd den = params.vector("den");
  if (den[0] == 0.0) {
    params.fail("den", "den[0], the coefficient of z^0, must not be 0 (got " + text(den[0]) +
                           "): y_k would depend on future inputs");
  }
  // Multiplying by z^n turns ascending powers of z^-1 into descending powers of z.
  const Eigen::Index n = std::max(num.size(), den.size()) - 1;
  Eigen::VectorXd num_z = Eigen::VectorXd::Zero(n + 1);
  Eigen::VectorXd den_z = Eigen::VectorXd::Zero(n + 1);
  num_z.head(num.size()) = num;
  den_z.head(den.size()) = den;
  return companion_realization(num_z / den[0], den_z / den[0]);
}

}  // namespace aeroblocks::blocks
