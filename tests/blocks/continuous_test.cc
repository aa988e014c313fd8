#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <complex>

#include "blocks/continuous/state_space.h"
#include "blocks/continuous/transfer_function.h"
#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;
using testing::expect_bad_params;

TEST(ContinuousIntegrator, IntegratesAConstantExactly) {
  BlockHarness h("continuous.integrator", {{"x0", 0.5}}, {3});
  EXPECT_EQ(h.block().num_continuous_states(), 3);
  EXPECT_EQ(h.block().outputs_decl()[0].width, 3);
  EXPECT_FALSE(h.block().output_depends_on(0, 0));
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kContinuous);
  EXPECT_TRUE(h.block().is_linear_time_invariant());
  EXPECT_EQ(h.x(), (std::vector<double>{0.5, 0.5, 0.5}));
  h.set_input(0, {2.0, -1.0, 0.0});
  EXPECT_EQ(h.derivatives(), (std::vector<double>{2.0, -1.0, 0.0}));
  h.integrate(3.0, 30);
  // x(3) = x0 + 3 u.
  EXPECT_NEAR(h.output(0)[0], 6.5, 1e-12);
  EXPECT_NEAR(h.output(0)[1], -2.5, 1e-12);
  EXPECT_NEAR(h.output(0)[2], 0.5, 1e-12);
}

TEST(ContinuousIntegrator, VectorInitialStateFixesTheWidth) {
  BlockHarness h("continuous.integrator", {{"x0", {1.0, 2.0}}});
  EXPECT_EQ(h.block().inputs()[0].width, 2);
  EXPECT_EQ(h.output(0), (std::vector<double>{1.0, 2.0}));
  expect_bad_params("continuous.integrator", {{"x0", 0.0}}, "sample_time", "discrete.integrator",
                    {}, SampleTime::discrete(0.1));
}

// Exact response of x' = A x + B u with u held: the exponential of the augmented matrix
// [[A, B], [0, 0]] t holds e^(At) and the integral of e^(As) B.
Eigen::VectorXd exact_state(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::VectorXd& x0,
                            const Eigen::VectorXd& u, double t) {
  const Eigen::Index n = a.rows(), m = b.cols();
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = a * t;
  aug.topRightCorner(n, m) = b * t;
  const Eigen::MatrixXd e = aug.exp();
  return e.topLeftCorner(n, n) * x0 + e.topRightCorner(n, m) * u;
}

TEST(ContinuousStateSpace, MatchesTheMatrixExponentialSolution) {
  const Eigen::MatrixXd a{{0.0, 1.0}, {-4.0, -0.4}};
  const Eigen::MatrixXd b{{0.0, 1.0}, {1.0, -0.5}};
  const Eigen::MatrixXd c{{1.0, 0.0}, {0.5, 2.0}, {0.0, 1.0}};
  const Eigen::MatrixXd d{{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
  BlockHarness h("continuous.state_space",
                 {{"A", {{0.0, 1.0}, {-4.0, -0.4}}},
                  {"B", {{0.0, 1.0}, {1.0, -0.5}}},
                  {"C", {{1.0, 0.0}, {0.5, 2.0}, {0.0, 1.0}}},
                  {"x0", {0.3, -0.1}}});
  EXPECT_EQ(h.block().inputs()[0].width, 2);
  EXPECT_EQ(h.block().outputs_decl()[0].width, 3);
  EXPECT_FALSE(h.block().output_depends_on(0, 0));  // D = 0
  EXPECT_EQ(h.block().num_continuous_states(), 2);
  EXPECT_TRUE(h.block().is_linear_time_invariant());
  h.set_input(0, {1.0, 0.25});
  h.integrate(2.5, 2500);
  const Eigen::VectorXd x = exact_state(a, b, Eigen::Vector2d(0.3, -0.1), Eigen::Vector2d(1.0, 0.25), 2.5);
  const Eigen::VectorXd y = c * x;
  const auto got = h.output(0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], y[i], 1e-11) << "y[" << i << "]";
}

TEST(ContinuousStateSpace, FeedthroughOnlyWithNonZeroD) {
  BlockHarness h("continuous.state_space",
                 {{"A", {{-1.0}}}, {"B", {{1.0}}}, {"C", {{2.0}}}, {"D", {{0.5}}}, {"x0", 3.0}});
  EXPECT_TRUE(h.block().output_depends_on(0, 0));
  h.set_input(0, {4.0});
  EXPECT_DOUBLE_EQ(h.output(0)[0], 2.0 * 3.0 + 0.5 * 4.0);   // by hand
  EXPECT_DOUBLE_EQ(h.derivatives()[0], -3.0 + 4.0);
}

TEST(ContinuousStateSpace, RejectsInconsistentShapes) {
  const nlohmann::json good_c = {{1.0, 0.0}};
  expect_bad_params("continuous.state_space", {{"A", {{1.0, 2.0}}}, {"B", {{1.0}}}, {"C", {{1.0}}}},
                    "A", "square");
  expect_bad_params("continuous.state_space",
                    {{"A", {{0.0, 1.0}, {-1.0, 0.0}}}, {"B", {1.0, 0.0}}, {"C", good_c}}, "B",
                    "expected 2 rows");
  expect_bad_params("continuous.state_space",
                    {{"A", {{0.0, 1.0}, {-1.0, 0.0}}}, {"B", {{0.0}, {1.0}}}, {"C", {{1.0}}}}, "C",
                    "expected 2 columns");
  expect_bad_params("continuous.state_space",
                    {{"A", {{0.0, 1.0}, {-1.0, 0.0}}}, {"B", {{0.0}, {1.0}}}, {"C", good_c},
                     {"D", {{1.0, 2.0}}}},
                    "D", "expected 1x1");
  expect_bad_params("continuous.state_space",
                    {{"A", {{0.0, 1.0}, {-1.0, 0.0}}}, {"B", {{0.0}, {1.0}}}, {"C", good_c},
                     {"x0", {1.0, 2.0, 3.0}}},
                    "x0", "expected 2");
  expect_bad_params("continuous.state_space", {{"B", {{1.0}}}, {"C", {{1.0}}}}, "A",
                    "missing required parameter");
}

// Step responses by partial fractions, integrated by the harness's RK4 as a second method.
struct StepCase {
  nlohmann::json num, den;
  double (*exact)(double);
  bool feedthrough;
};

TEST(ContinuousTransferFunction, StepResponsesMatchTheirPartialFractions) {
  const StepCase cases[] = {
      // (2s + 3)/((s + 1)(s + 2)): 3/2 - e^-t - e^-2t / 2.
      {{2.0, 3.0}, {1.0, 3.0, 2.0}, [](double t) { return 1.5 - std::exp(-t) - 0.5 * std::exp(-2 * t); }, false},
      // (s + 3)/(s + 1), biproper: 3 - 2 e^-t (jumps to 1 at t = 0+).
      {{1.0, 3.0}, {1.0, 1.0}, [](double t) { return 3.0 - 2.0 * std::exp(-t); }, true},
      // 2/(2 (s + 1)^3) with an unnormalized den and a padded num.
      {{0.0, 0.0, 0.0, 2.0}, {2.0, 6.0, 6.0, 2.0},
       [](double t) { return 1.0 - std::exp(-t) * (1.0 + t + t * t / 2.0); }, false},
      // Undamped oscillator 4/(s^2 + 4): 1 - cos 2t.
      {{4.0}, {1.0, 0.0, 4.0}, [](double t) { return 1.0 - std::cos(2.0 * t); }, false},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE("num " + c.num.dump() + " den " + c.den.dump());
    BlockHarness h("continuous.transfer_function", {{"num", c.num}, {"den", c.den}});
    EXPECT_EQ(h.block().output_depends_on(0, 0), c.feedthrough);
    EXPECT_EQ(h.block().num_continuous_states(), static_cast<int>(c.den.size()) - 1);
    h.set_input(0, {1.0});
    double t = 0.0;
    for (int k = 0; k < 10; ++k) {
      h.integrate(0.5, 1000);
      t += 0.5;
      EXPECT_NEAR(h.output(0)[0], c.exact(t), 1e-10) << "t = " << t;
    }
  }
}

TEST(ContinuousTransferFunction, RealizationHasTheGivenFrequencyResponse) {
  // C (sI - A)^-1 B + D of the realization equals num(s)/den(s) at arbitrary complex s.
  BlockHarness h("continuous.transfer_function", {{"num", {1.0, -2.0, 0.5, 3.0}}, {"den", {2.0, 1.0, 4.0, 0.5}}});
  const auto& tf = dynamic_cast<const blocks::ContinuousTransferFunction&>(h.block());
  const auto m = tf.realization().matrices();
  for (const std::complex<double> s : {std::complex<double>(0.3, 1.7), std::complex<double>(-2.0, 0.5),
                                       std::complex<double>(0.0, 10.0)}) {
    const Eigen::MatrixXcd si_a = s * Eigen::MatrixXcd::Identity(3, 3) - m.a.cast<std::complex<double>>();
    const std::complex<double> g =
        (m.c.cast<std::complex<double>>() * si_a.partialPivLu().solve(m.b.cast<std::complex<double>>()))(0, 0) +
        m.d(0, 0);
    const std::complex<double> num = ((1.0 * s - 2.0) * s + 0.5) * s + 3.0;
    const std::complex<double> den = ((2.0 * s + 1.0) * s + 4.0) * s + 0.5;
    EXPECT_NEAR(std::abs(g - num / den), 0.0, 1e-12) << "s = " << s;
  }
}

TEST(ContinuousTransferFunction, RejectsImproperAndLeadingZeroDenominators) {
  expect_bad_params("continuous.transfer_function", {{"num", {1.0, 0.0, 0.0}}, {"den", {1.0, 1.0}}}, "num",
                    "improper");
  expect_bad_params("continuous.transfer_function", {{"num", {1.0}}, {"den", {0.0, 1.0, 1.0}}}, "den",
                    "leading coefficient");
  expect_bad_params("continuous.transfer_function", {{"num", {1.0}}}, "den", "missing required parameter");
  expect_bad_params("continuous.transfer_function", {{"num", {1.0}}, {"den", {1.0, 1.0}}}, "sample_time",
                    "discrete.transfer_function", {}, SampleTime::discrete(0.1));
}

}  // namespace
}  // namespace aeroblocks
