#include "analysis/matrix_pencil.h"

#include <Eigen/Dense>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace aeroblocks::analysis {

PencilResult matrix_pencil(const std::vector<std::vector<double>>& channels, double dt, const PencilOptions& options) {
  if (channels.empty()) throw PencilError("no signal to identify");
  if (!(dt > 0.0)) throw PencilError("the sample period must be > 0");
  const int n = static_cast<int>(channels.front().size());
  for (const auto& c : channels)
    if (static_cast<int>(c.size()) != n) throw PencilError("the channels differ in length");
  if (n < 8) throw PencilError("only " + std::to_string(n) + " samples; the matrix pencil needs at least 8");

  // Each channel scaled to unit rms so that a channel in metres weighs as much as one in
  // radians; a channel that is zero throughout carries no information and is left out.
  std::vector<double> scale(channels.size(), 0.0);
  int live = 0;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    double sum = 0.0;
    for (double v : channels[c]) sum += v * v;
    scale[c] = std::sqrt(sum / n);
    if (!std::isfinite(scale[c])) throw PencilError("the signal is not finite (the run diverged or failed)");
    if (scale[c] > 0.0) ++live;
  }
  if (live == 0) throw PencilError("the signals are zero throughout: no response to identify");

  const int L = std::clamp(static_cast<int>(std::lround(options.pencil_fraction * n)), 2, n - 2);
  const int rows_per_channel = n - L;
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(rows_per_channel) * live, L + 1);
  std::vector<int> live_channel;
  for (std::size_t c = 0, block = 0; c < channels.size(); ++c) {
    if (!(scale[c] > 0.0)) continue;
    live_channel.push_back(static_cast<int>(c));
    for (int i = 0; i < rows_per_channel; ++i)
      for (int j = 0; j <= L; ++j) Y(block * rows_per_channel + i, j) = channels[c][i + j] / scale[c];
    ++block;
  }

  Eigen::BDCSVD<Eigen::MatrixXd> svd(Y, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  PencilResult r;
  r.samples = n;
  r.sample_period = dt;
  r.singular_values.assign(sv.data(), sv.data() + sv.size());
  int order = 0;
  while (order < sv.size() && order < options.max_order && order < L && sv[order] > options.order_tolerance * sv[0])
    ++order;
  r.order = order;
  if (order == 0) return r;

  const Eigen::MatrixXd Vm = svd.matrixV().leftCols(order);
  const Eigen::MatrixXd V1 = Vm.topRows(L), V2 = Vm.bottomRows(L);
  const Eigen::MatrixXd A = V1.completeOrthogonalDecomposition().solve(V2);
  const Eigen::VectorXcd z = A.eigenvalues();

  // Residues: y_c(k) = sum_i R_ci z_i^k, least squares over all samples.
  Eigen::MatrixXcd Z(n, order);
  for (int i = 0; i < order; ++i) {
    std::complex<double> p = 1.0;
    for (int k = 0; k < n; ++k, p *= z[i]) Z(k, i) = p;
  }
  Eigen::MatrixXcd rhs(n, live);
  for (int b = 0; b < live; ++b)
    for (int k = 0; k < n; ++k) rhs(k, b) = channels[live_channel[b]][k] / scale[live_channel[b]];
  const Eigen::MatrixXcd R = Z.completeOrthogonalDecomposition().solve(rhs);
  r.fit_residual = (Z * R - rhs).norm() / rhs.norm();

  for (int i = 0; i < order; ++i) {
    PencilPole pole;
    pole.z = z[i];
    const std::complex<double> zi = std::abs(z[i]) > 0.0 ? z[i] : std::complex<double>(1e-300, 0.0);
    pole.s = std::log(zi) / dt;
    for (int b = 0; b < live; ++b) {
      const double a = std::abs(R(i, b));
      if (a > pole.amplitude) pole.amplitude = a, pole.dominant_channel = live_channel[b];
    }
    r.poles.push_back(pole);
  }
  // A deterministic order: decreasing frequency, then decreasing real part.
  std::sort(r.poles.begin(), r.poles.end(), [](const PencilPole& a, const PencilPole& b) {
    if (a.s.imag() != b.s.imag()) return a.s.imag() > b.s.imag();
    return a.s.real() > b.s.real();
  });
  return r;
}

}  // namespace aeroblocks::analysis
