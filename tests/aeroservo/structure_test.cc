// aeroservo.structure_2dof against analytic free vibration, energy conservation and the
// power balance, the added-mass solve, and bact.json.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "runtime/core/errors.h"
#include "tests/aeroservo/bact_model.h"
#include "tests/support/block_harness.h"

namespace aeroblocks {
namespace {

using testing::bact;
using testing::BlockHarness;

// A structure without damping and (optionally) without coupling, inputs all zero.
nlohmann::json undamped(bool coupled) {
  return {{"reference", "bact"},
          {"zeta_h", 0.0},
          {"zeta_theta", 0.0},
          {"S_htheta", coupled ? 0.0631 : 0.0}};
}

TEST(Structure2Dof, PortsFeedthroughAndSampleTime) {
  BlockHarness h("aeroservo.structure_2dof", {{"reference", "bact"}});
  const Block& b = h.block();
  ASSERT_EQ(b.inputs().size(), 3u);
  EXPECT_EQ(b.inputs()[0].name, "Q");
  EXPECT_EQ(b.inputs()[1].name, "Ma");
  EXPECT_EQ(b.inputs()[1].width, 4);
  EXPECT_EQ(b.inputs()[2].name, "flap");
  EXPECT_EQ(b.inputs()[2].width, 3);
  const int q = b.output_index("q"), qdot = b.output_index("qdot");
  const int qddot = b.output_index("qddot"), e = b.output_index("E");
  for (int in = 0; in < 3; ++in) {
    EXPECT_FALSE(b.output_depends_on(q, in));
    EXPECT_FALSE(b.output_depends_on(qdot, in));
    EXPECT_FALSE(b.output_depends_on(e, in));
    EXPECT_TRUE(b.output_depends_on(qddot, in));
  }
  EXPECT_EQ(b.num_continuous_states(), 4);
  EXPECT_EQ(b.sample_time().kind, SampleKind::kContinuous);
  EXPECT_FALSE(b.is_linear_time_invariant());  // (M - Ma)^-1 is not affine in the input Ma

  BlockHarness without("aeroservo.structure_2dof", {{"reference", "bact"}, {"added_mass_port", false}});
  ASSERT_EQ(without.block().inputs().size(), 2u);
  EXPECT_EQ(without.block().inputs()[1].name, "flap");
  EXPECT_TRUE(without.block().is_linear_time_invariant());
}

TEST(Structure2Dof, ReadsBactJsonAndOverridesOneByOne) {
  BlockHarness h("aeroservo.structure_2dof", {{"reference", "bact"}, {"theta0", 0.03}, {"m", 50.0}});
  // theta0 is the initial state; m overrides the file; I_theta comes from the file.
  EXPECT_DOUBLE_EQ(h.x()[1], 0.03);
  const double w_t = bact("/structure/omega_theta/value");
  const double i_t = bact("/structure/I_theta/value");
  h.x() = {0.0, 0.1, 0.0, 0.0};
  // The strain energy 1/2 I_theta omega_theta^2 theta^2 reads both from the file, and
  // 1/2 m omega_h^2 h^2 uses the overridden m.
  EXPECT_NEAR(h.output("E")[0], 0.5 * i_t * w_t * w_t * 0.01, 1e-12);
  h.x() = {0.1, 0.0, 0.0, 0.0};
  EXPECT_NEAR(h.output("E")[0], 0.5 * 50.0 * std::pow(bact("/structure/omega_h/value"), 2) * 0.01, 1e-12);
}

TEST(Structure2Dof, MissingParameterWithoutReferenceIsAnInputError) {
  try {
    BlockHarness h("aeroservo.structure_2dof", {{"m", 1.0}});
    FAIL() << "accepted a structure without I_theta";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().block, "under_test");
    EXPECT_FALSE(e.where().field.empty());
    EXPECT_NE(std::string(e.what()).find("reference"), std::string::npos) << e.what();
  }
  try {
    BlockHarness h("aeroservo.structure_2dof", {{"reference", "bact"}, {"S_htheta", 100.0}});
    FAIL() << "accepted a mass matrix that is not positive definite";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "S_htheta");
  }
  try {
    BlockHarness h("aeroservo.structure_2dof", {{"reference", "bact"}, {"omega_h", -1.0}});
    FAIL() << "accepted a negative frequency";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().field, "omega_h");
  }
}

// Free vibration with zero aero and zero coupling: h = h0 cos(omega_h t) and
// theta = theta0 cos(omega_theta t), integrated with RK4 over two pitch periods.
TEST(Structure2Dof, FreeVibrationAtTheUncoupledFrequencies) {
  auto params = undamped(false);
  params["h0"] = 0.01;
  params["theta0"] = 0.02;
  BlockHarness h("aeroservo.structure_2dof", params);
  const double wh = bact("/structure/omega_h/value"), wt = bact("/structure/omega_theta/value");
  const double dt = 1e-4;
  double max_err_h = 0, max_err_t = 0;
  for (int k = 1; k <= 4000; ++k) {
    h.integrate(dt, 1);
    const double t = k * dt;
    max_err_h = std::max(max_err_h, std::abs(h.x()[0] - 0.01 * std::cos(wh * t)));
    max_err_t = std::max(max_err_t, std::abs(h.x()[1] - 0.02 * std::cos(wt * t)));
  }
  EXPECT_LT(max_err_h, 1e-10);
  EXPECT_LT(max_err_t, 1e-10);
}

// With the static unbalance the linearized structure's eigenvalues (from the block's
// derivatives) are the roots of det(K - w^2 M) = 0, solved here in closed form.
TEST(Structure2Dof, CoupledFrequenciesSolveTheGeneralizedEigenproblem) {
  BlockHarness h("aeroservo.structure_2dof", undamped(true));
  Eigen::Matrix4d A;
  for (int j = 0; j < 4; ++j) {
    h.x() = {0, 0, 0, 0};
    h.x()[j] = 1.0;
    const auto xdot = h.derivatives();
    for (int i = 0; i < 4; ++i) A(i, j) = xdot[i];
  }
  const double m = bact("/structure/m/value"), s = 0.0631, I = bact("/structure/I_theta/value");
  const double kh = m * std::pow(bact("/structure/omega_h/value"), 2);
  const double kt = I * std::pow(bact("/structure/omega_theta/value"), 2);
  // det([[kh - w2 m, -w2 s], [-w2 s, kt - w2 I]]) = (mI - s^2) w2^2 - (kh I + kt m) w2 + kh kt
  const double qa = m * I - s * s, qb = -(kh * I + kt * m), qc = kh * kt;
  const double w2_lo = (-qb - std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  const double w2_hi = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
  Eigen::EigenSolver<Eigen::Matrix4d> es(A);
  std::vector<double> freqs;
  for (const auto& e : es.eigenvalues()) {
    EXPECT_NEAR(e.real(), 0.0, 1e-9);
    if (e.imag() > 0) freqs.push_back(e.imag());
  }
  std::sort(freqs.begin(), freqs.end());
  ASSERT_EQ(freqs.size(), 2u);
  EXPECT_NEAR(freqs[0], std::sqrt(w2_lo), 1e-9);
  EXPECT_NEAR(freqs[1], std::sqrt(w2_hi), 1e-9);
}

// Zero damping: dE/dt = q'^T M q'' + q'^T K q = 0 at any state (analytic, from the block's
// own derivatives), and E stays constant to 1e-8 relative over 1 s of RK4.
TEST(Structure2Dof, EnergyIsConservedWithoutDamping) {
  BlockHarness h("aeroservo.structure_2dof", undamped(true));
  const auto mc = testing::bact_matrices(100.0);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    h.x() = {0.01 * u(rng), 0.05 * u(rng), 0.2 * u(rng), 1.0 * u(rng)};
    const auto xdot = h.derivatives();
    const Eigen::Vector2d q(h.x()[0], h.x()[1]), qd(h.x()[2], h.x()[3]), qdd(xdot[2], xdot[3]);
    const double power = qd.dot(mc.M * qdd) + qd.dot(mc.K * q);
    const double scale = qd.dot(mc.K * q) == 0 ? 1.0 : std::abs(qd.dot(mc.K * q));
    EXPECT_NEAR(power / scale, 0.0, 1e-12);
  }
  h.x() = {0.005, 0.03, 0.1, -0.5};
  const double e0 = h.output("E")[0];
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    h.integrate(0.01, 100);  // dt = 1e-4
    worst = std::max(worst, std::abs(h.output("E")[0] - e0) / e0);
  }
  EXPECT_LT(worst, 1e-8);
}

// With damping and forces: dE/dt = Q^T q' + (Mc delta'')^T q' - q'^T C q' (the power of the
// external forces minus the dissipation), at random states and inputs.
TEST(Structure2Dof, PowerBalanceWithDampingAndForces) {
  BlockHarness h("aeroservo.structure_2dof", {{"reference", "bact"}});
  const auto mc = testing::bact_matrices(100.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    h.x() = {0.01 * u(rng), 0.05 * u(rng), 0.2 * u(rng), 1.0 * u(rng)};
    const Eigen::Vector2d force(300 * u(rng), 20 * u(rng));
    const double delta_ddot = 50 * u(rng);
    h.set_input("Q", {force[0], force[1]});
    h.set_input("flap", {0.1, 1.0, delta_ddot});
    const auto xdot = h.derivatives();
    const Eigen::Vector2d q(h.x()[0], h.x()[1]), qd(h.x()[2], h.x()[3]), qdd(xdot[2], xdot[3]);
    const double de_dt = qd.dot(mc.M * qdd) + qd.dot(mc.K * q);
    const double expected = (force + mc.Mc * delta_ddot).dot(qd) - qd.dot(mc.C * qd);
    EXPECT_NEAR(de_dt, expected, 1e-9 * (1 + std::abs(expected)));
  }
}

// The added mass: (M - Ma) q'' = Q + Mc delta'' - C q' - K q, checked by multiplying back.
TEST(Structure2Dof, AddedMassIsSolvedWithoutALoop) {
  BlockHarness h("aeroservo.structure_2dof", {{"reference", "bact"}});
  const auto mc = testing::bact_matrices(100.0);
  h.x() = {0.002, -0.01, 0.05, 0.3};
  Eigen::Matrix2d ma;
  ma << 1.5, -0.2, 0.1, 0.08;
  h.set_input("Ma", {ma(0, 0), ma(0, 1), ma(1, 0), ma(1, 1)});
  h.set_input("Q", {120.0, -4.0});
  h.set_input("flap", {0.0, 0.0, 10.0});
  const auto qddot = h.output("qddot");
  const auto xdot = h.derivatives();
  EXPECT_DOUBLE_EQ(qddot[0], xdot[2]);
  EXPECT_DOUBLE_EQ(qddot[1], xdot[3]);
  const Eigen::Vector2d q(0.002, -0.01), qd(0.05, 0.3), a(qddot[0], qddot[1]);
  const Eigen::Vector2d lhs = (mc.M - ma) * a;
  const Eigen::Vector2d rhs = Eigen::Vector2d(120.0, -4.0) + mc.Mc * 10.0 - mc.C * qd - mc.K * q;
  EXPECT_NEAR((lhs - rhs).norm(), 0.0, 1e-10 * rhs.norm());
  // q and qdot are the states themselves.
  EXPECT_EQ(h.output("q"), (std::vector<double>{0.002, -0.01}));
  EXPECT_EQ(h.output("qdot"), (std::vector<double>{0.05, 0.3}));
}

TEST(Structure2Dof, SingularEffectiveMassIsARunError) {
  BlockHarness h("aeroservo.structure_2dof", {{"reference", "bact"}});
  const auto mc = testing::bact_matrices(100.0);
  h.set_input("Ma", {mc.M(0, 0), mc.M(0, 1), mc.M(1, 0), mc.M(1, 1)});
  EXPECT_THROW(h.derivatives(), RunError);
}

}  // namespace
}  // namespace aeroblocks
