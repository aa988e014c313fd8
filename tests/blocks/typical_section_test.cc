// The nondimensional typical section (blocks/aeroservo/typical_section.h) read by the
// structure, quasi-steady and CFD blocks: the same matrices as the dimensional description of
// tests/analysis/typical_section.json (written out by hand there: m = 5 pi, S = m x_alpha b,
// ...), a pitch axis ahead of the leading edge (Isogai's a = -2), and the bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "blocks/aero/cfd_euler2d.h"
#include "blocks/aeroservo/quasi_steady_aero.h"
#include "blocks/aeroservo/structure_2dof.h"
#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using json = nlohmann::json;
using testing::BlockHarness;
using testing::expect_bad_params;

// Issue 12's section: mu = 20, a = -0.2, x_alpha = 0.1, r^2 = 0.24, omega_h = 20, omega_alpha =
// 50 rad/s, b = 0.5 m, rho = 1; U = 24 m/s is V* = 24 / (0.5 * 50 * sqrt(20)).
json section(double speed_index = 24.0 / (25.0 * std::sqrt(20.0))) {
  return {{"mu", 20},   {"a", -0.2}, {"x_alpha", 0.1},     {"r_alpha2", 0.24}, {"omega_ratio", 0.4},
          {"b", 0.5},   {"rho", 1.0}, {"omega_alpha", 50}, {"speed_index", speed_index}};
}

TEST(TypicalSection, StructureMatricesEqualTheDimensionalOnes) {
  BlockHarness nd("aeroservo.structure_2dof", {{"section", section()}}, {2, 4, 3});
  BlockHarness dim("aeroservo.structure_2dof",
                   {{"m", 5 * M_PI}, {"S_htheta", 5 * M_PI * 0.1 * 0.5}, {"I_theta", 5 * M_PI * 0.24 * 0.25},
                    {"omega_h", 20.0}, {"omega_theta", 50.0}, {"zeta_h", 0.0}, {"zeta_theta", 0.0},
                    {"S_hdelta", 0.0}, {"S_thetadelta", 0.0}},
                   {2, 4, 3});
  const auto& a = dynamic_cast<const blocks::Structure2Dof&>(nd.block());
  const auto& b = dynamic_cast<const blocks::Structure2Dof&>(dim.block());
  EXPECT_LT((a.mass() - b.mass()).norm(), 1e-12 * b.mass().norm());
  EXPECT_LT((a.stiffness() - b.stiffness()).norm(), 1e-12 * b.stiffness().norm());
  EXPECT_EQ(a.damping().norm(), 0.0);
  EXPECT_EQ(a.flap_inertia().norm(), 0.0);
}

TEST(TypicalSection, StructuralDampingAndMassInsteadOfDensity) {
  json s = section();
  s.erase("rho");
  s["m"] = 5 * M_PI;  // rho = m / (mu pi b^2) = 1
  s["zeta_h"] = 0.01;
  s["zeta_alpha"] = 0.02;
  BlockHarness nd("aeroservo.structure_2dof", {{"section", s}}, {2, 4, 3});
  const auto& a = dynamic_cast<const blocks::Structure2Dof&>(nd.block());
  EXPECT_NEAR(a.mass()(0, 0), 5 * M_PI, 1e-12);
  EXPECT_NEAR(a.damping()(0, 0), 2 * 5 * M_PI * 0.01 * 20.0, 1e-12);
  EXPECT_NEAR(a.damping()(1, 1), 2 * 5 * M_PI * 0.24 * 0.25 * 0.02 * 50.0, 1e-12);
}

TEST(TypicalSection, QuasiSteadyMatricesEqualTheDimensionalOnes) {
  json s = section();
  s["Mach"] = 24.0 / 340.0;
  BlockHarness nd("aeroservo.quasi_steady_aero", {{"section", s}}, {2, 2, 3});
  // tests/analysis/typical_section.json's aero block at V = 24.
  BlockHarness dim("aeroservo.quasi_steady_aero",
                   {{"V", 24.0}, {"rho", 1.0}, {"speed_of_sound", 340.0}, {"c", 1.0}, {"S", 1.0}, {"l", 0.35},
                    {"La", 0.5}, {"CL_alpha", 2 * M_PI}, {"CM_alpha", 2 * M_PI * 0.3 * 0.5}, {"CL_alphadot", 0.0},
                    {"CM_alphadot", 0.0}, {"CL_q", M_PI}, {"CM_q", -M_PI * 0.5 * 0.7}, {"CL_delta", 0.0},
                    {"CM_delta", 0.0}, {"CL_deltadot", 0.0}, {"CM_deltadot", 0.0}},
                   {2, 2, 3});
  const auto& a = dynamic_cast<const blocks::QuasiSteadyAero&>(nd.block());
  const auto& b = dynamic_cast<const blocks::QuasiSteadyAero&>(dim.block());
  EXPECT_LT((a.stiffness() - b.stiffness()).norm(), 1e-12 * b.stiffness().norm());
  EXPECT_LT((a.damping() - b.damping()).norm(), 1e-12 * b.damping().norm());
  EXPECT_EQ(a.added_mass().norm(), 0.0);
  FlightCondition fa, fb;
  ASSERT_TRUE(nd.block().flight_condition(&fa));
  ASSERT_TRUE(dim.block().flight_condition(&fb));
  EXPECT_NEAR(fa.V, 24.0, 1e-12);
  EXPECT_NEAR(fa.speed_of_sound, 340.0, 1e-9);
  EXPECT_NEAR(fa.semichord, 0.5, 0.0);
  // A coefficient given beside the section wins over the thin-airfoil value.
  BlockHarness given("aeroservo.quasi_steady_aero", {{"section", s}, {"CL_alpha", 5.0}}, {2, 2, 3});
  const auto& c = dynamic_cast<const blocks::QuasiSteadyAero&>(given.block());
  EXPECT_NEAR(c.stiffness()(0, 1), -0.5 * 24.0 * 24.0 * 1.0 * 5.0, 1e-9);
}

TEST(TypicalSection, CfdBlockTakesIsogaisPitchAxisAheadOfTheLeadingEdge) {
  // Isogai case A: a = -2 (pitch axis half a chord ahead of the leading edge), mu = 60.
  const json s = {{"mu", 60},     {"a", -2.0}, {"b", 0.5},     {"omega_alpha", 100.0}, {"rho", 1.225},
                  {"speed_index", 0.6}, {"Mach", 0.8}, {"x_alpha", 1.8}, {"r_alpha2", 3.48}, {"omega_ratio", 1.0}};
  BlockHarness cfd("aero.cfd_euler2d", {{"section", s}, {"gamma", 1.4}, {"x_hinge", 1.0}, {"dt", 0.001}, {"ni", 32}, {"nj", 8}}, {2, 2, 3});
  const auto& c = dynamic_cast<const blocks::CfdEuler2d&>(cfd.block());
  const double U = 0.6 * 0.5 * 100.0 * std::sqrt(60.0);
  EXPECT_NEAR(c.dynamic_pressure(), 0.5 * 1.225 * U * U, 1e-9);
  EXPECT_NEAR(c.speed_of_sound(), U / 0.8, 1e-9);
  // The dimensional spelling of the same axis is accepted too.
  BlockHarness dim("aero.cfd_euler2d", {{"reference", "bact"}, {"V", 100.0}, {"x_pitch_axis", -0.5}, {"dt", 0.001},
                                        {"ni", 32}, {"nj", 8}},
                   {2, 2, 3});
  // The same section also builds the structure (its members beyond the structure's are ignored).
  BlockHarness wing("aeroservo.structure_2dof", {{"section", s}}, {2, 4, 3});
  const auto& w = dynamic_cast<const blocks::Structure2Dof&>(wing.block());
  const double m = 60 * M_PI * 1.225 * 0.25;
  EXPECT_NEAR(w.mass()(0, 1), m * 1.8 * 0.5, 1e-9);
  EXPECT_NEAR(w.mass()(1, 1), m * 3.48 * 0.25, 1e-9);
}

TEST(TypicalSection, BadSectionsNameTheMemberAndWhatToChange) {
  json s = section();
  s.erase("mu");
  expect_bad_params("aeroservo.structure_2dof", {{"section", s}}, "section", "missing member 'mu'", {2, 4, 3});
  s = section();
  s.erase("speed_index");
  expect_bad_params("aeroservo.quasi_steady_aero", {{"section", s}}, "section", "missing member 'speed_index'",
                    {2, 2, 3});
  s = section();
  s["x_alfa"] = 0.1;
  expect_bad_params("aeroservo.structure_2dof", {{"section", s}}, "section", "'x_alpha'?)", {2, 4, 3});
  s = section();
  s["m"] = 1.0;
  expect_bad_params("aeroservo.structure_2dof", {{"section", s}}, "section", "exactly one of the members 'rho'",
                    {2, 4, 3});
  s = section();
  s["x_alpha"] = 0.6;  // x_alpha^2 > r_alpha2: no such mass distribution
  expect_bad_params("aeroservo.structure_2dof", {{"section", s}}, "section", "x_alpha^2 < r_alpha2", {2, 4, 3});
  expect_bad_params("aeroservo.structure_2dof", {{"section", section()}, {"m", 3.0}}, "m",
                    "given together with \"section\"", {2, 4, 3});
  expect_bad_params("aeroservo.quasi_steady_aero", {{"section", section()}, {"V", 3.0}}, "V",
                    "given together with \"section\"", {2, 2, 3});
  expect_bad_params("aeroservo.quasi_steady_aero", {{"section", 3.0}}, "section", "expected an object", {2, 2, 3});
  // Neither description: the dimensional parameter is still required.
  expect_bad_params("aeroservo.structure_2dof", json::object(), "m", "missing required parameter", {2, 4, 3});
}

}  // namespace
}  // namespace aeroblocks
