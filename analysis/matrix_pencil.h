// Damped modes of sampled signals by the matrix pencil method: Y. Hua and T. K. Sarkar,
// "Matrix pencil method for estimating parameters of exponentially damped/undamped
// sinusoids in noise", IEEE Trans. Acoust., Speech, Signal Process. 38(5), 814-824, 1990, in
// its SVD-based (total least squares) form (Sarkar and Pereira, IEEE Antennas Propag. Mag.
// 37(1), 1995). The signals y_c(k) = sum_i R_ci z_i^k are arranged as one Hankel matrix per
// channel, stacked (the channels share the poles z_i), Y = U S V^T (Eigen's BDCSVD); the model
// order M is the number of singular values above `order_tolerance` times the largest (the
// rest is noise and round-off); with V' the first M right singular vectors, V1' and V2' it
// without its last and first row, the poles are the eigenvalues of pinv(V1') V2' and
// s_i = ln z_i / dt. Residues come from least squares on the Vandermonde matrix.
#pragma once

#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

namespace aeroblocks::analysis {

struct PencilOptions {
  double order_tolerance = 1e-5;  // singular values kept: > tolerance * the largest
  int max_order = 24;             // at most this many poles (the kept singular values)
  double pencil_fraction = 0.4;   // pencil parameter L = fraction * N (Hua-Sarkar: N/3 .. N/2)
};

struct PencilPole {
  std::complex<double> s;  // continuous-time pole, 1/s (ln z / dt, principal branch)
  std::complex<double> z;  // discrete-time pole
  double amplitude = 0.0;  // the largest |residue| over the channels (each scaled to unit rms)
  int dominant_channel = 0;  // the channel with that largest residue
};

struct PencilResult {
  std::vector<PencilPole> poles;       // all M, conjugate pairs both
  std::vector<double> singular_values; // of the stacked Hankel matrix, decreasing
  int order = 0;                       // M
  int samples = 0;                     // N per channel
  double sample_period = 0.0;
  double fit_residual = 0.0;           // rms of the reconstruction error / rms of the signals
};

// Thrown for a record that cannot be identified (too short, no signal); the message says why.
class PencilError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// channels[c][k] = y_c(k dt), all of the same length N >= 8.
PencilResult matrix_pencil(const std::vector<std::vector<double>>& channels, double dt,
                           const PencilOptions& options = {});

}  // namespace aeroblocks::analysis
