#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <deque>

#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;
using testing::expect_bad_params;

const SampleTime kT = SampleTime::discrete(0.1, 0.02);

TEST(DiscreteBlocks, EachNeedsASampleTime) {
  for (const char* type : {"discrete.zoh", "discrete.unit_delay", "discrete.integrator",
                           "discrete.derivative", "discrete.delay"}) {
    SCOPED_TRACE(type);
    expect_bad_params(type, nlohmann::json::object(), "sample_time",
                      std::string(type) + " needs a sample_time {period, offset}");
  }
  expect_bad_params("discrete.transfer_function", {{"num", {1.0}}, {"den", {1.0, -0.5}}}, "sample_time",
                    "discrete.transfer_function needs a sample_time");
  expect_bad_params("discrete.state_space", {{"A", {{0.5}}}, {"B", {{1.0}}}, {"C", {{1.0}}}}, "sample_time",
                    "discrete.state_space needs a sample_time");
}

TEST(ZeroOrderHold, PassesItsSampleWithFeedthroughAndNoState) {
  BlockHarness h("discrete.zoh", nlohmann::json::object(), {2}, kT);
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kDiscrete);
  EXPECT_DOUBLE_EQ(h.block().sample_time().period, 0.1);
  EXPECT_DOUBLE_EQ(h.block().sample_time().offset, 0.02);
  EXPECT_EQ(h.block().num_discrete_states(), 0);
  EXPECT_TRUE(h.block().output_depends_on(0, 0));
  h.set_input(0, {3.0, -4.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{3.0, -4.0}));
}

TEST(UnitDelay, OutputsThePreviousSample) {
  BlockHarness h("discrete.unit_delay", {{"x0", 1.5}}, {1}, kT);
  EXPECT_FALSE(h.block().output_depends_on(0, 0));
  EXPECT_EQ(h.block().num_discrete_states(), 1);
  const double u[] = {2.0, -1.0, 4.0, 0.5};
  double previous = 1.5;  // y_0 = x0
  for (double uk : u) {
    h.set_input(0, {uk});
    EXPECT_EQ(h.output(0)[0], previous);
    h.step_discrete();
    previous = uk;
  }
  BlockHarness vec("discrete.unit_delay", {{"x0", {1.0, 2.0, 3.0}}}, {}, kT);
  EXPECT_EQ(vec.block().inputs()[0].width, 3);
  EXPECT_EQ(vec.output(0), (std::vector<double>{1.0, 2.0, 3.0}));
}

TEST(DiscreteDelay, DelaysByNSamples) {
  BlockHarness h("discrete.delay", {{"steps", 3}, {"x0", -7.0}}, {2}, kT);
  EXPECT_EQ(h.block().num_discrete_states(), 6);
  EXPECT_FALSE(h.block().output_depends_on(0, 0));
  std::deque<std::vector<double>> history(3, std::vector<double>{-7.0, -7.0});
  for (int k = 0; k < 8; ++k) {
    const std::vector<double> uk{static_cast<double>(k), 10.0 * k};
    h.set_input(0, uk);
    EXPECT_EQ(h.output(0), history.front()) << "k = " << k;
    h.step_discrete();
    history.pop_front();
    history.push_back(uk);
  }
}

TEST(DiscreteStateSpace, ZohDiscretizationReproducesTheContinuousSolution) {
  // A continuous system discretized exactly for a held input (Ad = e^(AT),
  // Bd = integral of e^(As) B over [0, T]) must match the continuous solution at every hit.
  const double period = 0.05;
  const Eigen::MatrixXd a{{0.0, 1.0}, {-9.0, -0.6}};
  const Eigen::MatrixXd b{{0.0}, {2.0}};
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(3, 3);
  aug.topLeftCorner(2, 2) = a * period;
  aug.topRightCorner(2, 1) = b * period;
  const Eigen::MatrixXd e = aug.exp();
  const Eigen::MatrixXd ad = e.topLeftCorner(2, 2), bd = e.topRightCorner(2, 1);
  auto rows = [](const Eigen::MatrixXd& m) {
    nlohmann::json out = nlohmann::json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
      out.push_back(row);
    }
    return out;
  };
  BlockHarness h("discrete.state_space",
                 {{"A", rows(ad)}, {"B", rows(bd)}, {"C", {{1.0, 0.0}}}, {"x0", {0.2, 0.0}}}, {},
                 SampleTime::discrete(period));
  EXPECT_FALSE(h.block().output_depends_on(0, 0));
  EXPECT_EQ(h.block().num_discrete_states(), 2);
  h.set_input(0, {1.0});
  // Continuous solution of x' = A x + B with x(0) = (0.2, 0): the static part plus a
  // damped oscillation, computed from the eigen decomposition of A.
  const Eigen::Vector2d x_static = -a.partialPivLu().solve(b.col(0));
  Eigen::EigenSolver<Eigen::MatrixXd> eig(a);
  const Eigen::VectorXcd coeff = eig.eigenvectors().partialPivLu().solve(
      (Eigen::Vector2d(0.2, 0.0) - x_static).cast<std::complex<double>>());
  for (int k = 0; k <= 100; ++k) {
    const double t = k * period;
    Eigen::VectorXcd modal(2);
    for (int i = 0; i < 2; ++i) modal[i] = coeff[i] * std::exp(eig.eigenvalues()[i] * t);
    const double y_exact = x_static[0] + (eig.eigenvectors() * modal)[0].real();
    EXPECT_NEAR(h.output(0)[0], y_exact, 1e-12) << "k = " << k;
    h.step_discrete();
  }
}

TEST(DiscreteStateSpace, TwoStepsByHandWithFeedthrough) {
  BlockHarness h("discrete.state_space",
                 {{"A", {{0.5, 1.0}, {0.0, 0.25}}}, {"B", {{1.0}, {2.0}}}, {"C", {{1.0, -1.0}}},
                  {"D", 3.0}, {"x0", {1.0, 2.0}}},
                 {}, kT);
  EXPECT_TRUE(h.block().output_depends_on(0, 0));
  h.set_input(0, {1.0});
  // y0 = (1 - 2) + 3 = 2; z1 = (0.5 + 2 + 1, 0.5 + 2) = (3.5, 2.5).
  EXPECT_DOUBLE_EQ(h.output(0)[0], 2.0);
  h.step_discrete();
  EXPECT_EQ(h.xd(), (std::vector<double>{3.5, 2.5}));
  h.set_input(0, {-1.0});
  // y1 = (3.5 - 2.5) - 3 = -2; z2 = (1.75 + 2.5 - 1, 0.625 - 2) = (3.25, -1.375).
  EXPECT_DOUBLE_EQ(h.output(0)[0], -2.0);
  h.step_discrete();
  EXPECT_EQ(h.xd(), (std::vector<double>{3.25, -1.375}));
}

TEST(DiscreteStateSpace, RejectsInconsistentShapes) {
  expect_bad_params("discrete.state_space", {{"A", {{0.5, 0.0}}}, {"B", {{1.0}}}, {"C", {{1.0}}}}, "A",
                    "square", {}, kT);
  expect_bad_params("discrete.state_space",
                    {{"A", {{0.5, 0.0}, {0.0, 0.5}}}, {"B", {{1.0}}}, {"C", {{1.0, 0.0}}}}, "B",
                    "expected 2 rows", {}, kT);
}

TEST(DiscreteTransferFunction, MatchesItsDifferenceEquation) {
  // H = (0.5 + 0.25 z^-1)/(2 - z^-1 + 0.12 z^-2):
  // 2 y_k = y_(k-1) - 0.12 y_(k-2) + 0.5 u_k + 0.25 u_(k-1).
  BlockHarness h("discrete.transfer_function", {{"num", {0.5, 0.25}}, {"den", {2.0, -1.0, 0.12}}}, {}, kT);
  EXPECT_TRUE(h.block().output_depends_on(0, 0));
  EXPECT_EQ(h.block().num_discrete_states(), 2);
  EXPECT_TRUE(h.block().is_linear_time_invariant());
  double y1 = 0, y2 = 0, u1 = 0;
  for (int k = 0; k < 40; ++k) {
    const double uk = std::sin(0.7 * k) + (k % 5 == 0 ? 1.0 : 0.0);
    const double yk = (y1 - 0.12 * y2 + 0.5 * uk + 0.25 * u1) / 2.0;
    h.set_input(0, {uk});
    EXPECT_NEAR(h.output(0)[0], yk, 1e-13) << "k = " << k;
    h.step_discrete();
    y2 = y1;
    y1 = yk;
    u1 = uk;
  }
}

TEST(DiscreteTransferFunction, FirAndPureDelay) {
  BlockHarness fir("discrete.transfer_function", {{"num", {1.0, 2.0, 3.0}}, {"den", {1.0}}}, {}, kT);
  const double u[] = {1.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0};
  const double y[] = {1.0, 2.0, 3.0, 5.0, 10.0, 15.0, 0.0};  // impulse response by hand
  for (int k = 0; k < 7; ++k) {
    fir.set_input(0, {u[k]});
    EXPECT_DOUBLE_EQ(fir.output(0)[0], y[k]) << "k = " << k;
    fir.step_discrete();
  }
  BlockHarness delay("discrete.transfer_function", {{"num", {0.0, 1.0}}, {"den", {1.0}}}, {}, kT);
  EXPECT_FALSE(delay.block().output_depends_on(0, 0));
  delay.set_input(0, {4.0});
  EXPECT_EQ(delay.output(0)[0], 0.0);
  delay.step_discrete();
  EXPECT_EQ(delay.output(0)[0], 4.0);
  expect_bad_params("discrete.transfer_function", {{"num", {1.0}}, {"den", {0.0, 1.0}}}, "den",
                    "must not be 0", {}, kT);
}

TEST(DiscreteIntegrator, ThreeMethodsFollowTheirDifferenceEquations) {
  const double period = 0.1, gain = 2.0, x0 = 0.5;
  const double u[] = {1.0, 3.0, -2.0, 0.5, 4.0};
  struct Method {
    const char* name;
    bool feedthrough;
  };
  for (const Method m : {Method{"forward_euler", false}, Method{"backward_euler", true},
                         Method{"trapezoidal", true}}) {
    SCOPED_TRACE(m.name);
    BlockHarness h("discrete.integrator", {{"method", m.name}, {"k", gain}, {"x0", x0}}, {1},
                   SampleTime::discrete(period));
    EXPECT_EQ(h.block().output_depends_on(0, 0), m.feedthrough);
    // y by hand: forward y_k = y_(k-1) + K T u_(k-1), y_0 = x0; backward y_k = y_(k-1) + K T u_k
    // from x0; trapezoidal y_k = y_(k-1) + K T (u_k + u_(k-1))/2 from x0 with u_(-1) = 0.
    double y_prev = x0, u_prev = 0.0;
    for (int k = 0; k < 5; ++k) {
      double yk = 0;
      const std::string name = m.name;
      if (name == "forward_euler") yk = k == 0 ? x0 : y_prev + gain * period * u_prev;
      if (name == "backward_euler") yk = y_prev + gain * period * u[k];
      if (name == "trapezoidal") yk = y_prev + gain * period * (u[k] + u_prev) / 2.0;
      h.set_input(0, {u[k]});
      EXPECT_NEAR(h.output(0)[0], yk, 1e-14) << "k = " << k;
      h.step_discrete();
      y_prev = yk;
      u_prev = u[k];
    }
  }
}

TEST(DiscreteIntegrator, TrapezoidalIsExactForARamp) {
  // u = t, sampled from t = 0: trapezoidal y_k = integral of t = t_k^2 / 2 exactly.
  const double period = 0.25;
  BlockHarness h("discrete.integrator", {{"method", "trapezoidal"}}, {1}, SampleTime::discrete(period));
  for (int k = 0; k < 20; ++k) {
    const double t = k * period;
    h.set_input(0, {t});
    EXPECT_NEAR(h.output(0)[0], t * t / 2.0, 1e-13) << "k = " << k;
    h.step_discrete();
  }
  expect_bad_params("discrete.integrator", {{"method", "euler"}}, "method", "expected one of", {1}, kT);
}

TEST(DiscreteDerivative, BackwardDifferenceOfARamp) {
  BlockHarness h("discrete.derivative", {{"k", 2.0}, {"u0", 0.0}}, {1}, SampleTime::discrete(0.5));
  EXPECT_TRUE(h.block().output_depends_on(0, 0));
  for (int k = 0; k < 6; ++k) {
    h.set_input(0, {3.0 * 0.5 * k + 1.0});  // u = 3 t + 1
    // y_0 = 2 (1 - 0)/0.5 = 4; afterwards 2 * slope 3 = 6.
    EXPECT_NEAR(h.output(0)[0], k == 0 ? 4.0 : 6.0, 1e-13) << "k = " << k;
    h.step_discrete();
  }
}

}  // namespace
}  // namespace aeroblocks
