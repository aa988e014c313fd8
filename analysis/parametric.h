// How a diagram's state matrix depends on a swept parameter p (and on gains g):
//   A(p, g) = T0(p) + sum_j g_j Tj(p),  each T a polynomial in p,
// detected numerically and then verified, never assumed. Linearizing (which compiles the
// diagram) costs about a millisecond; with the structure known, A at any p and g costs a few
// multiply-adds per entry.
//
// Detection: for degree d = 1, 2, ... the matrices at d + 1 Chebyshev nodes of [lo, hi] are
// interpolated (Lagrange) and compared with direct linearizations at three check points
// (both ends and an interior point); the first degree that matches to `tolerance` (relative
// to the largest entry) is taken. With gains, each node also gets the differences
// (A(p, s_j e_j) - A(p, 0)) / s_j and the whole model is checked at the check points with
// gains drawn in [-s, s]. When no degree up to max_degree passes, the model falls back to
// direct linearization at every evaluation (correct, slower) and says so.
#pragma once

#include <Eigen/Dense>

#include <functional>
#include <string>
#include <vector>

namespace aeroblocks::analysis {

using StateMatrixFunction = std::function<Eigen::MatrixXd(double p, const Eigen::VectorXd& gains)>;

struct StructureOptions {
  int max_degree = 4;
  double tolerance = 1e-8;    // relative to the largest |entry| of A at the check point
  Eigen::VectorXd gain_scale; // one per gain; empty: no gains
};

class ParametricStateMatrix {
 public:
  ParametricStateMatrix(StateMatrixFunction direct, double lo, double hi, StructureOptions options = {});

  bool structured() const { return structured_; }
  int degree() const { return degree_; }
  int num_gains() const { return static_cast<int>(options_.gain_scale.size()); }
  int size() const { return n_; }
  double verification_error() const { return error_; }  // the largest relative mismatch seen (accepted model)
  int direct_evaluations() const { return direct_evaluations_; }
  std::string describe() const;

  // terms[0] = A(p, 0), terms[j] = dA/dg_j at p (structured only).
  void terms(double p, std::vector<Eigen::MatrixXd>& out) const;
  // A(p, g): from the structure, or by direct linearization when it was not verified.
  Eigen::MatrixXd evaluate(double p, const Eigen::VectorXd& gains = {}) const;
  Eigen::MatrixXd direct(double p, const Eigen::VectorXd& gains = {}) const;

 private:
  void lagrange_weights(double p, std::vector<double>& w) const;

  StateMatrixFunction direct_;
  StructureOptions options_;
  double lo_, hi_;
  int n_ = 0;
  bool structured_ = false;
  int degree_ = -1;
  double error_ = 0.0;
  int direct_evaluations_ = 0;
  std::string failure_;
  std::vector<double> nodes_;
  std::vector<std::vector<Eigen::MatrixXd>> node_terms_;  // [node][0 .. gains]
};

}  // namespace aeroblocks::analysis
