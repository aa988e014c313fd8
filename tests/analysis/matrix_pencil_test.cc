// The matrix pencil identification (analysis/matrix_pencil.h) on signals with known poles:
// three modes (one growing) seen by two channels, exact and with white noise at a stated
// signal-to-noise ratio; a real pole; and the records it must refuse.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "analysis/matrix_pencil.h"

namespace aeroblocks {
namespace {

using Complex = std::complex<double>;
using analysis::matrix_pencil;
using analysis::PencilOptions;

const std::vector<Complex> kPoles = {{-0.5, 2 * M_PI * 2.0}, {0.1, 2 * M_PI * 5.0}, {-2.0, 2 * M_PI * 11.0}};

// Two channels mixing the three modes with different amplitudes and phases.
std::vector<std::vector<double>> signals(int n, double dt, double noise_fraction, unsigned seed, double* snr_db) {
  const double amp[2][3] = {{1.0, 0.5, 0.3}, {0.2, 1.0, 0.6}};
  const double phase[2][3] = {{0.3, 1.1, -0.7}, {2.0, -0.4, 0.9}};
  std::vector<std::vector<double>> y(2, std::vector<double>(n));
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < 3; ++i)
        y[c][k] += amp[c][i] * std::exp(kPoles[i].real() * k * dt) * std::cos(kPoles[i].imag() * k * dt + phase[c][i]);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double signal = 0.0, noise = 0.0;
  for (auto& ch : y) {
    double rms = 0.0;
    for (double v : ch) rms += v * v;
    rms = std::sqrt(rms / n);
    for (double& v : ch) {
      const double e = noise_fraction * rms * normal(rng);
      v += e;
      noise += e * e;
    }
    signal += rms * rms * n;
  }
  if (snr_db) *snr_db = noise > 0 ? 10.0 * std::log10(signal / noise) : INFINITY;
  return y;
}

// The identified pole nearest each true one (upper half plane).
Complex nearest(const analysis::PencilResult& r, Complex s) {
  Complex best = NAN;
  for (const auto& p : r.poles)
    if (std::isnan(best.real()) || std::abs(p.s - s) < std::abs(best - s)) best = p.s;
  return best;
}

TEST(MatrixPencil, ExactSignalsGiveThePolesToRoundOff) {
  const double dt = 0.01;
  const auto y = signals(400, dt, 0.0, 1, nullptr);
  const auto r = matrix_pencil(y, dt);
  EXPECT_EQ(r.order, 6);  // three conjugate pairs; the seventh singular value is round-off
  EXPECT_LT(r.singular_values[6], 1e-10 * r.singular_values[0]);
  for (Complex s : kPoles) EXPECT_LT(std::abs(nearest(r, s) - s), 1e-8 * std::abs(s)) << s;
  EXPECT_LT(r.fit_residual, 1e-10);
}

TEST(MatrixPencil, NoisySignalsAt40dBGiveThePolesWithinTheirStatedError) {
  const double dt = 0.01;
  double snr = 0.0;
  const auto y = signals(400, dt, 0.01, 7, &snr);  // noise rms 1% of each channel's rms
  EXPECT_NEAR(snr, 40.0, 0.5);
  PencilOptions o;
  o.order_tolerance = 0.02;  // above the noise floor of the singular values (2.1e-3 here)
  const auto r = matrix_pencil(y, dt, o);
  EXPECT_EQ(r.order, 6);
  for (Complex s : kPoles) {
    const Complex e = nearest(r, s);
    // Measured (seed 7): frequency within 1e-4, decay rate within 0.0033 1/s; checked with margin.
    EXPECT_NEAR(e.imag(), s.imag(), 5e-4 * s.imag()) << s;
    EXPECT_NEAR(e.real(), s.real(), 0.01) << s;
  }
  // The growing mode's damping g = 2 sigma / |s| keeps its sign, the flutter verdict.
  EXPECT_GT(nearest(r, kPoles[1]).real(), 0.0);
}

TEST(MatrixPencil, ARealPoleIsRealAndNotOscillatory) {
  std::vector<std::vector<double>> y(1, std::vector<double>(100));
  for (int k = 0; k < 100; ++k) y[0][k] = std::exp(-1.0 * k * 0.02);
  const auto r = matrix_pencil(y, 0.02);
  ASSERT_EQ(r.order, 1);
  EXPECT_NEAR(r.poles[0].s.real(), -1.0, 1e-9);
  EXPECT_NEAR(r.poles[0].s.imag(), 0.0, 1e-12);
}

TEST(MatrixPencil, RefusesRecordsItCannotIdentify) {
  EXPECT_THROW(matrix_pencil({std::vector<double>(5, 1.0)}, 0.01), analysis::PencilError);
  EXPECT_THROW(matrix_pencil({std::vector<double>(100, 0.0)}, 0.01), analysis::PencilError);
  EXPECT_THROW(matrix_pencil({std::vector<double>(100, NAN)}, 0.01), analysis::PencilError);
}

}  // namespace
}  // namespace aeroblocks
