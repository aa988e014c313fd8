// aeroservo.anti_alias_filter: the frequency response of the realized (A, B, C, D), probed
// through the block's derivatives and outputs and evaluated with a complex solve.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "tests/support/block_harness.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;
using cd = std::complex<double>;

struct Realization {
  Eigen::MatrixXd A, B, C, D;
};

// The block is LTI: column j of A is x' at x = e_j, u = 0; B is x' at x = 0, u = e_j, etc.
Realization probe(BlockHarness& h, int width) {
  const int n = h.block().num_continuous_states();
  Realization r{Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, width), Eigen::MatrixXd(width, n),
                Eigen::MatrixXd(width, width)};
  auto set_u = [&](int j) {
    std::vector<double> u(width, 0.0);
    if (j >= 0) u[j] = 1.0;
    h.set_input(0, u);
  };
  for (int j = 0; j < n; ++j) {
    set_u(-1);
    h.x().assign(n, 0.0);
    h.x()[j] = 1.0;
    const auto xdot = h.derivatives();
    const auto y = h.output(0, true);
    for (int i = 0; i < n; ++i) r.A(i, j) = xdot[i];
    for (int i = 0; i < width; ++i) r.C(i, j) = y[i];
  }
  for (int j = 0; j < width; ++j) {
    set_u(j);
    h.x().assign(n, 0.0);
    const auto xdot = h.derivatives();
    const auto y = h.output(0, true);
    for (int i = 0; i < n; ++i) r.B(i, j) = xdot[i];
    for (int i = 0; i < width; ++i) r.D(i, j) = y[i];
  }
  return r;
}

cd response(const Realization& r, double w, int out, int in) {
  const int n = static_cast<int>(r.A.rows());
  const Eigen::MatrixXcd sI_A = cd(0, w) * Eigen::MatrixXcd::Identity(n, n) - r.A.cast<cd>();
  const Eigen::VectorXcd x = sI_A.partialPivLu().solve(r.B.col(in).cast<cd>());
  return (r.C.row(out).cast<cd>() * x)(0) + r.D(out, in);
}

TEST(AntiAliasFilter, MinusThreeDecibelsAtTheCutoffForEveryOrder) {
  const double fc = 100.0, wc = 2 * M_PI * fc;
  for (int order = 1; order <= 8; ++order) {
    BlockHarness h("aeroservo.anti_alias_filter", {{"order", order}, {"fc", fc}}, {1});
    EXPECT_EQ(h.block().num_continuous_states(), order);
    const Realization r = probe(h, 1);
    EXPECT_EQ(r.D(0, 0), 0.0);
    EXPECT_NEAR(std::abs(response(r, 0.0, 0, 0)), 1.0, 1e-12) << "order " << order;
    const double db = 20 * std::log10(std::abs(response(r, wc, 0, 0)));
    EXPECT_NEAR(db, -3.0103, 1e-4) << "order " << order;
    // Maximally flat: |H(jw)|^2 = 1 / (1 + (w/wc)^(2n)) at other frequencies too.
    for (double ratio : {0.3, 2.0, 5.0}) {
      const double mag = std::abs(response(r, ratio * wc, 0, 0));
      EXPECT_NEAR(mag, 1.0 / std::sqrt(1.0 + std::pow(ratio, 2 * order)), 1e-10) << "order " << order;
    }
    // Butterworth poles lie on the circle |s| = wc in the left half plane.
    Eigen::EigenSolver<Eigen::MatrixXd> es(r.A);
    for (const auto& p : es.eigenvalues()) {
      EXPECT_NEAR(std::abs(p), wc, 1e-8 * wc);
      EXPECT_LT(p.real(), 0.0);
    }
  }
}

TEST(AntiAliasFilter, EveryChannelIsFilteredSeparately) {
  BlockHarness h("aeroservo.anti_alias_filter", {{"order", 4}, {"fc", 50.0}}, {3});
  EXPECT_EQ(h.block().outputs_decl()[0].width, 3);
  EXPECT_EQ(h.block().num_continuous_states(), 12);
  EXPECT_FALSE(h.block().output_depends_on(0, 0));
  EXPECT_TRUE(h.block().is_linear_time_invariant());
  const Realization r = probe(h, 3);
  const double wc = 2 * M_PI * 50.0;
  for (int out = 0; out < 3; ++out)
    for (int in = 0; in < 3; ++in) {
      const double mag = std::abs(response(r, wc, out, in));
      if (out == in) EXPECT_NEAR(20 * std::log10(mag), -3.0103, 1e-4);
      else EXPECT_EQ(mag, 0.0);
    }
}

TEST(AntiAliasFilter, ReferenceAndRangeChecks) {
  BlockHarness h("aeroservo.anti_alias_filter", {{"reference", "bact"}}, {1});
  EXPECT_EQ(h.block().num_continuous_states(), 2);  // bact.json: order 2, 100 Hz
  EXPECT_THROW(BlockHarness("aeroservo.anti_alias_filter", {{"order", 9}}, {1}), InputError);
  EXPECT_THROW(BlockHarness("aeroservo.anti_alias_filter", {{"fc", 0.0}}, {1}), InputError);
  EXPECT_THROW(BlockHarness("aeroservo.anti_alias_filter", {{"fc", 10.0}}, {1}, SampleTime::discrete(0.01)),
               InputError);
}

}  // namespace
}  // namespace aeroblocks
