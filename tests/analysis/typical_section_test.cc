// The nondimensional typical section both ways (blocks/aeroservo/typical_section.h): a round
// trip through the dimensional parameters, and the known case: issue 12's section written
// nondimensionally (typical_section_nondimensional.json) has the closed-form flutter speed
// 24.2112 m/s and divergence speed b omega_alpha sqrt(mu r^2 / (2 (1/2 + a))) = 70.7107 m/s of
// its dimensional spelling (typical_section.json), and the same state matrix at every speed.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/diagram_source.h"
#include "analysis/flutter.h"
#include "blocks/aeroservo/typical_section.h"
#include "tests/support/paths.h"

namespace aeroblocks {
namespace {

using blocks::DimensionalSection;
using blocks::TypicalSection;

TEST(TypicalSectionConversion, RoundTripsBothWays) {
  // Isogai's case A with arbitrary reference scales.
  TypicalSection s;
  s.mu = 60, s.a = -2, s.x_alpha = 1.8, s.r_alpha2 = 3.48, s.omega_ratio = 1.0, s.zeta_h = 0.01, s.zeta_alpha = 0.02;
  s.b = 0.3, s.omega_alpha = 100.0, s.rho = 1.1, s.speed_index = 0.62, s.mach = 0.85;
  const DimensionalSection d = blocks::to_dimensional(s);
  EXPECT_NEAR(d.m, 60 * M_PI * 1.1 * 0.09, 1e-12);
  EXPECT_NEAR(d.x_pitch_axis_over_c, -0.5, 0.0);  // half a chord ahead of the leading edge
  EXPECT_NEAR(d.V, 0.62 * 0.3 * 100.0 * std::sqrt(60.0), 1e-12);
  const TypicalSection back = blocks::to_nondimensional(d);
  for (auto [x, y] : {std::pair{back.mu, s.mu}, {back.a, s.a}, {back.x_alpha, s.x_alpha}, {back.r_alpha2, s.r_alpha2},
                      {back.omega_ratio, s.omega_ratio}, {back.zeta_h, s.zeta_h}, {back.zeta_alpha, s.zeta_alpha},
                      {back.b, s.b}, {back.omega_alpha, s.omega_alpha}, {back.rho, s.rho},
                      {back.speed_index, s.speed_index}, {back.mach, s.mach}})
    EXPECT_NEAR(x, y, 1e-12 * std::abs(y));
  // And from the dimensional side: issue 12's section at U = 24 m/s.
  DimensionalSection e;
  e.m = 5 * M_PI, e.S_htheta = 5 * M_PI * 0.05, e.I_theta = 5 * M_PI * 0.06, e.omega_h = 20, e.omega_theta = 50;
  e.b = 0.5, e.rho = 1.0, e.V = 24.0, e.speed_of_sound = 340.0, e.x_pitch_axis_over_c = 0.4;
  const TypicalSection n = blocks::to_nondimensional(e);
  EXPECT_NEAR(n.mu, 20.0, 1e-12);
  EXPECT_NEAR(n.a, -0.2, 1e-12);
  EXPECT_NEAR(n.x_alpha, 0.1, 1e-12);
  EXPECT_NEAR(n.r_alpha2, 0.24, 1e-12);
  EXPECT_NEAR(n.omega_ratio, 0.4, 1e-12);
  const DimensionalSection e2 = blocks::to_dimensional(n);
  for (auto [x, y] : {std::pair{e2.m, e.m}, {e2.S_htheta, e.S_htheta}, {e2.I_theta, e.I_theta}, {e2.omega_h, e.omega_h},
                      {e2.V, e.V}, {e2.speed_of_sound, e.speed_of_sound}, {e2.x_pitch_axis_over_c, e.x_pitch_axis_over_c}})
    EXPECT_NEAR(x, y, 1e-12 * std::abs(y));
}

std::shared_ptr<const analysis::DiagramSource> diagram(const char* name) {
  return std::make_shared<const analysis::DiagramSource>(
      analysis::DiagramSource::from_file(std::string(::aeroblocks::testing::source_dir()) + "/tests/analysis/" + name));
}

TEST(TypicalSectionConversion, NondimensionalSectionHasTheClosedFormFlutterAndDivergenceSpeeds) {
  const double scale = 0.5 * 50.0 * std::sqrt(20.0);  // U = V* b omega_alpha sqrt(mu)
  const auto nd = diagram("typical_section_nondimensional.json");
  const auto dim = diagram("typical_section.json");
  // The same state matrix as the dimensional diagram at a few speeds.
  for (double U : {10.0, 24.2112, 50.0}) {
    analysis::FlutterOptions a, b;
    a.parameter = "Vstar", b.parameter = "V";
    a.values = {0.1, 0.2, 0.3}, b.values = {1, 2, 3};
    const Eigen::MatrixXd An = analysis::FlutterAnalysis(nd, a).direct(U / scale);
    const Eigen::MatrixXd Ad = analysis::FlutterAnalysis(dim, b).direct(U);
    EXPECT_LT((An - Ad).norm(), 1e-9 * Ad.norm()) << "U = " << U;
  }
  analysis::FlutterOptions o;
  o.parameter = "Vstar";
  o.refine_tolerance = 1e-4 / scale;  // the dimensional test's 1e-4 m/s
  for (double U = 5.0; U <= 150.0 + 1e-9; U += 0.5) o.values.push_back(U / scale);
  const auto r = analysis::FlutterAnalysis(nd, o).run();
  const analysis::Crossing* f = r.first_flutter();
  ASSERT_NE(f, nullptr);
  EXPECT_NEAR(f->value * scale, 24.2112, 1e-3);
  const analysis::Crossing* d = nullptr;
  for (const auto& c : r.crossings)
    if (c.kind == analysis::Crossing::Kind::kDivergence && c.direction > 0) d = &c;
  ASSERT_NE(d, nullptr);
  EXPECT_NEAR(d->value * scale, 70.7107, 1e-3);
  // The flight condition follows: U and Mach = U / 340 from the section.
  ASSERT_TRUE(f->flight.known);
  EXPECT_NEAR(f->flight.V, f->value * scale, 1e-9);
  EXPECT_NEAR(f->flight.mach(), f->flight.V / 340.0, 1e-12);
}

}  // namespace
}  // namespace aeroblocks
