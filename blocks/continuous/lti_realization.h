// Shared by the continuous and discrete LTI blocks: reading and checking state-space
// matrices, and the controllable canonical (companion) realization of a SISO rational
// transfer function.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

#include "runtime/core/params.h"

namespace aeroblocks::blocks {

struct StateSpaceMatrices {
  Eigen::MatrixXd a, b, c, d;
  Eigen::VectorXd x0;
  bool has_feedthrough() const { return (d.array() != 0.0).any(); }
};

// The parameter declarations A, B, C, D (default 0), x0 (default 0); `state_unit` documents
// the unit of A and B ("1/s" for continuous, "-" for discrete).
std::vector<ParamDecl> state_space_param_decls(const std::string& state_unit);

// Reads A, B, C, D, x0 and checks their shapes: A n x n (n >= 1), B n x m, C p x n,
// D p x m (a single 0 means zeros), x0 of length n (a single number fills it). Each
// mismatch is an InputError naming the field and the expected shape.
StateSpaceMatrices read_state_space(const Params& params);

// x' = A x + B u, y = C x + D u with A a companion matrix: for a rational function
// (b0 q^n + b1 q^(n-1) + ... + bn) / (q^n + a1 q^(n-1) + ... + an) in q = s or z,
//   x'[i] = x[i+1] for i < n-1,  x'[n-1] = -(an x[0] + ... + a1 x[n-1]) + u,
//   y = sum_i (b_(n-i) - a_(n-i) b0) x[i] + b0 u.
struct CompanionRealization {
  Eigen::VectorXd last_row;  // last_row[i] = -a_(n-i)
  Eigen::VectorXd c;         // c[i] = b_(n-i) - a_(n-i) b0
  double d = 0.0;            // b0
  int order() const { return static_cast<int>(c.size()); }

  // x' (or the next state) for state x and input u; x_next must not alias x.
  void next(const double* x, double u, double* x_next) const {
    const int n = order();
    if (n == 0) return;
    double last = u;
    for (int i = 0; i < n; ++i) last += last_row[i] * x[i];
    for (int i = 0; i + 1 < n; ++i) x_next[i] = x[i + 1];
    x_next[n - 1] = last;
  }
  double output(const double* x, double u) const {
    double y = d * u;
    for (int i = 0; i < order(); ++i) y += c[i] * x[i];
    return y;
  }
  // Dense matrices of the same realization (for analyses and tests).
  StateSpaceMatrices matrices() const;
};

// num and den of the same length n + 1 (descending powers of q), den[0] = 1.
CompanionRealization companion_realization(const Eigen::VectorXd& num, const Eigen::VectorXd& den);

// Continuous transfer function from `num`, `den` in descending powers of s: den[0] != 0,
// leading zeros of num dropped, proper (deg num <= deg den).
CompanionRealization read_continuous_transfer_function(const Params& params);

// Discrete transfer function from `num`, `den` in ascending powers of z^-1: den[0] != 0
// (causal); always proper.
CompanionRealization read_discrete_transfer_function(const Params& params);

}  // namespace aeroblocks::blocks
