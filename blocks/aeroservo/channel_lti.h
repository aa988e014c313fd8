// A small single-input LTI system applied channel by channel (the anti-alias filter and the
// pseudo-integrator filter each channel of a vector signal with the same system), and its
// Tustin (bilinear) discretization. Evaluation is plain loops: allocation-free.
#pragma once

#include <Eigen/Dense>

namespace aeroblocks::blocks {

struct ChannelLti {
  Eigen::MatrixXd a;  // n x n
  Eigen::VectorXd b;  // n
  Eigen::MatrixXd c;  // p x n
  Eigen::VectorXd d;  // p

  int order() const { return static_cast<int>(a.rows()); }
  int outputs() const { return static_cast<int>(c.rows()); }

  // next = A x + B u (the derivative, or the next discrete state); next must not alias x.
  void state_update(const double* x, double u, double* next) const {
    const int n = order();
    for (int i = 0; i < n; ++i) {
      double s = b[i] * u;
      for (int j = 0; j < n; ++j) s += a(i, j) * x[j];
      next[i] = s;
    }
  }
  double output(int row, const double* x, double u) const {
    double s = d[row] * u;
    for (int j = 0; j < order(); ++j) s += c(row, j) * x[j];
    return s;
  }
  bool has_feedthrough() const { return (d.array() != 0.0).any(); }
};

// Tustin: the trapezoidal rule x_{k+1} = x_k + T/2 (f_k + f_{k+1}) written with the state
// w_k = (I - A T/2) x_k - B T/2 u_k, which gives, with P = (I - A T/2)^-1,
//   w_{k+1} = (I + A T/2) P w_k + P B T u_k,   y_k = C P w_k + (D + C P B T/2) u_k.
// The realization starts at w_0 = 0 (x_0 = P B T/2 u_0, the trapezoidal rule's own start).
ChannelLti tustin(const ChannelLti& continuous, double period);

}  // namespace aeroblocks::blocks
