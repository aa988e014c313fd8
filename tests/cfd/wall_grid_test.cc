// Wall-resolved grids (issue 11): the first-cell height for a y+ target against the
// correlation evaluated by hand, the wall-normal stretching against the closed form of a
// geometric series, the nj refusal, and the grid quality report on grids whose numbers are
// known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "cfd/airfoil.h"
#include "cfd/euler_solver.h"
#include "cfd/grid.h"
#include "cfd/grid_quality.h"
#include "tests/cfd/wall_resolved_grid_spec.h"

namespace aeroblocks::cfd {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(WallSpacing, SchlichtingAtMidChordByHand) {
  // TMR's NACA 0012 case, Re_c = 6e6, y+ = 1. At mid-chord Re_x = 3e6:
  //   log10(3e6) = 6.477121, 2 * 6.477121 - 0.65 = 12.304243, c_f = 12.304243^-2.3 = 0.0031108,
  //   sqrt(c_f / 2) = 0.0394386, y / c = 1 / (6e6 * 0.0394386) = 4.2260e-6.
  EXPECT_NEAR(flat_plate_skin_friction(3e6), 0.0031108, 1e-7);
  EXPECT_NEAR(wall_spacing_for_yplus(1.0, 6e6), 4.2260e-6, 1e-9);
  // Linear in y+, and the inverse gives the y+ back.
  EXPECT_NEAR(wall_spacing_for_yplus(30.0, 6e6), 30.0 * 4.2260e-6, 3e-8);
  EXPECT_NEAR(yplus_of_wall_spacing(4.2260e-6, 6e6), 1.0, 1e-4);
  // A second correlation, White's c_f = 0.026 Re_x^-1/7 = 0.0030880 at 3e6, gives a spacing
  // within 0.4 % (4.2416e-6).
  const double cf_white = 0.026 * std::pow(3e6, -1.0 / 7.0);
  EXPECT_NEAR(wall_spacing_for_yplus(1.0, 6e6) / (1.0 / (6e6 * std::sqrt(0.5 * cf_white))), 1.0, 0.005);
  EXPECT_THROW(flat_plate_skin_friction(10.0), std::invalid_argument);
}

TEST(WallResolvedGrid, CellHeightsAlongMidChordAreOneGeometricSeries) {
  const Airfoil foil = Airfoil::naca4("0012");
  const GridSpec spec = wall_resolved_grid_spec(64, 96, 1.0, 6e6);
  const OGrid g = make_ogrid(foil, spec);
  ASSERT_TRUE(g.wall_resolved);
  const int im = g.ni / 4;
  auto dist = [&](int j) { return std::hypot(g.node_xi(im, j) - g.node_xi(im, 0), g.node_yi(im, j) - g.node_yi(im, 0)); };
  EXPECT_NEAR(g.wall_spacing, 4.2260e-6, 1e-9);  // the hand value above
  const double d1 = g.wall_spacing, r = g.stretching, D = dist(g.nj);
  EXPECT_NEAR(dist(1), d1, 1e-15);
  // Node j at d1 (r^j - 1) / (r - 1); the series over all nj cells is the far-field distance.
  for (int j : {2, 10, 40, 95})
    EXPECT_NEAR(dist(j), d1 * (std::pow(r, j) - 1.0) / (r - 1.0), 1e-9 * (1.0 + dist(j))) << j;
  EXPECT_NEAR(d1 * (std::pow(r, g.nj) - 1.0) / (r - 1.0), D, 1e-8 * D);
  EXPECT_NEAR(D, 20.0, 0.1);  // the 20-chord far field, less the half thickness at mid-chord
  // A sane ratio for y+ 1 at Re 6e6 with 96 cells: 1.15.
  EXPECT_GT(r, 1.14);
  EXPECT_LT(r, 1.16);
  // The layout without the grid says the same.
  const WallNormalLayout L = wall_normal_layout(foil, spec);
  EXPECT_NEAR(L.ratio, r, 1e-12);
  EXPECT_NEAR(L.first_height, d1, 1e-18);
  // Coarse levels: two fine cells per coarse cell.
  const OGrid c = coarsen(g);
  EXPECT_NEAR(c.stretching, r * r, 1e-12);
  EXPECT_NEAR(std::hypot(c.node_xi(im / 2, 1) - c.node_xi(im / 2, 0), c.node_yi(im / 2, 1) - c.node_yi(im / 2, 0)),
              c.wall_spacing, 1e-9);
}

TEST(WallResolvedGrid, TooFewCellsAreRefusedNamingTheCellsNeeded) {
  const Airfoil foil = Airfoil::naca4("0012");
  GridSpec spec = wall_resolved_grid_spec(64, 48, 1.0, 6e6);
  int needed = 0;
  try {
    make_ogrid(foil, spec);
    ADD_FAILURE() << "48 cells accepted for y+ 1 at Re 6e6";
  } catch (const WallResolutionError& e) {
    needed = e.layout.nj_needed;
    EXPECT_GT(e.layout.ratio, 1.3);
    const std::string what = e.what();
    EXPECT_NE(what.find("nj >= " + std::to_string(needed)), std::string::npos) << what;
    EXPECT_NE(what.find("larger y+"), std::string::npos) << what;
  }
  // The closed form: the fewest n with d1 (1.3^n - 1) / 0.3 >= D.
  const WallNormalLayout L = wall_normal_layout(foil, spec);
  const double d1 = L.first_height, D = L.farfield_distance;
  EXPECT_GE(d1 * (std::pow(1.3, needed) - 1.0) / 0.3, D);
  EXPECT_LT(d1 * (std::pow(1.3, needed - 1) - 1.0) / 0.3, D);
  spec.nj = needed;
  EXPECT_LE(make_ogrid(foil, spec).stretching, 1.3);
  spec.nj = needed - 1;
  EXPECT_THROW(make_ogrid(foil, spec), WallResolutionError);
  // A larger y+ needs fewer cells.
  spec.yplus = 30.0;
  EXPECT_NO_THROW(make_ogrid(foil, spec));
}

TEST(WallResolvedGrid, BadSpecificationsAreRefused) {
  const Airfoil foil = Airfoil::naca4("0012");
  GridSpec s = wall_resolved_grid_spec(64, 96, 1.0, 0.0);
  EXPECT_THROW(make_ogrid(foil, s), std::invalid_argument);  // no Reynolds number
  s.reynolds = 6e6;
  s.wall_spacing = 1e-5;
  EXPECT_THROW(make_ogrid(foil, s), std::invalid_argument);  // two first heights
  s.wall_spacing = 0.0;
  s.yplus = NAN;
  EXPECT_THROW(make_ogrid(foil, s), std::invalid_argument);
  s.yplus = 1e5;  // 96 first cells of 0.42 chords pass the far field
  EXPECT_THROW(make_ogrid(foil, s), std::invalid_argument);
}

// A polar grid around the unit circle: nodes at radius q^j, angle 2 pi i / ni (ring j turned
// by j beta). Its quality numbers in closed form, for beta = 0:
//   first-cell height (q - 1) cos(pi / ni) (face midpoints sit at r cos(pi / ni)),
//   stretching q, aspect ratio (1 + q) sin(pi / ni) / (q - 1), wall angle 90 deg,
//   tangential ratio 1.
OGrid polar_grid(int ni, int nj, double q, double beta) {
  OGrid g;
  g.ni = ni;
  g.nj = nj;
  g.node_x.resize((ni + 1) * (nj + 1));
  g.node_y.resize((ni + 1) * (nj + 1));
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i <= ni; ++i) {
      const double r = std::pow(q, j), t = 2.0 * kPi * (i % ni) / ni + j * beta;
      g.node_x[j * (ni + 1) + i] = r * std::cos(t);
      g.node_y[j * (ni + 1) + i] = r * std::sin(t);
    }
  return g;
}

TEST(GridQuality, PolarGridMatchesItsClosedForm) {
  const GridQuality q = grid_quality(polar_grid(16, 8, 1.1, 0.0));
  // ni 16, q 1.1: height 0.1 cos(pi/16) = 0.0980785, aspect 2.1 sin(pi/16) / 0.1 = 4.096897.
  EXPECT_NEAR(q.first_height_min, 0.0980785, 1e-7);
  EXPECT_NEAR(q.first_height_max, 0.0980785, 1e-7);
  EXPECT_NEAR(q.max_stretching, 1.1, 1e-12);
  EXPECT_NEAR(q.max_aspect_ratio, 4.096897, 1e-6);
  EXPECT_NEAR(q.min_wall_angle_deg, 90.0, 1e-9);
  EXPECT_NEAR(q.max_tangential_ratio, 1.0, 1e-12);
}

TEST(GridQuality, ShearedPolarGridWallAngle) {
  // Ring 1 turned by beta = 0.05 rad, radius 1.1: the line leaving the wall has radial part
  // 1.1 cos(0.05) - 1 = 0.098625 and tangential part 1.1 sin(0.05) = 0.054977 against the wall
  // tangent, so it meets the wall at atan(0.098625 / 0.054977) = 60.863 deg.
  const GridQuality q = grid_quality(polar_grid(16, 8, 1.1, 0.05));
  EXPECT_NEAR(q.min_wall_angle_deg, 60.863, 1e-3);
}

TEST(GridQuality, WallResolvedAirfoilGrid) {
  // The report on a y+ 1 grid. Near the wall the nodes go out along the wall normal (grid.cc,
  // extrude_near_wall), so the wall cells meet the wall at right angles and all have about
  // the design height (the elliptic nodes alone met it at 12.6 deg near the leading edge, with
  // first cells 65 times smaller there and aspect ratios of 4.5e4). What stays: the cosine
  // rule's tangential ratio of 3 next to the sharp trailing edge (x ~ phi^2 there: faces
  // 1 : 3 : 5 ...), and flat cells where the tangential spacing is coarsest.
  GridSpec spec = wall_resolved_grid_spec(160, 96, 1.0, 6e6);
  spec.wall_normal_start = true;
  const OGrid g = make_ogrid(Airfoil::naca4("0012"), spec);
  const GridQuality q = grid_quality(g);
  EXPECT_NEAR(q.first_height_max, g.wall_spacing, 0.02 * g.wall_spacing);
  EXPECT_GT(q.first_height_min, 0.7 * g.wall_spacing);
  EXPECT_GT(q.min_wall_angle_deg, 89.9);
  EXPECT_GE(q.max_stretching, g.stretching);
  EXPECT_LT(q.max_stretching, 1.3);
  EXPECT_GT(q.max_aspect_ratio, 1e3);
  EXPECT_LT(q.max_aspect_ratio, 1e4);
  EXPECT_NEAR(q.max_tangential_ratio, 3.0, 0.01);
}

TEST(WallResolvedGrid, CamberedSectionDoesNotFold) {
  // NACA 2412 at y+ 1: the elliptic nodes alone fold the first cell by the leading edge; the
  // wall-normal start does not, on coarse and fine grids and near and far far fields.
  for (int ni : {64, 160, 320})
    for (double radius : {3.0, 20.0, 50.0}) {
      GridSpec s = wall_resolved_grid_spec(ni, 128, 1.0, 6e6);
      s.farfield_radius = radius;
      s.wall_normal_start = true;
      const OGrid g = make_ogrid(Airfoil::naca4("2412"), s);
      for (double a : g.area) ASSERT_GT(a, 0.0) << ni << ' ' << radius;
      EXPECT_GT(grid_quality(g).min_wall_angle_deg, 89.9);
    }
}

TEST(WallResolvedGrid, DefaultGridGivesTheEulerSolutionOfTheEllipticGrid) {
  // Second method: the Euler grid of docs/cfd.md with the same mid-chord wall spacing. The
  // y+ grid differs only in how its cell heights grow (geometric in distance, not in mu), so
  // subsonic Euler flow must come out the same. The wall-normal start did not (C_L 0.2706,
  // spurious C_D 0.0024 on 192 x 96 against 0.2849 and 0.0004), which is why it is off by
  // default (grid.h).
  auto solve = [](const GridSpec& spec) {
    FlowConditions flow;
    flow.mach = 0.5;
    flow.alpha_deg = 2.0;
    SolverOptions opt;
    opt.threads = 1;
    EulerSolver s(make_ogrid(Airfoil::naca4("0012"), spec), flow, opt);
    SteadyOptions so;
    so.max_iterations = 600;
    so.residual_drop = 1e-6;
    s.solve_steady(so);
    return s.coefficients();
  };
  const GridSpec yplus = wall_resolved_grid_spec(96, 48, 1.0, 1e4);
  GridSpec elliptic;
  elliptic.ni = 96;
  elliptic.nj = 48;
  elliptic.wall_spacing = make_ogrid(Airfoil::naca4("0012"), yplus).wall_spacing;
  const Coefficients a = solve(yplus), b = solve(elliptic);
  EXPECT_NEAR(a.cl, b.cl, 0.005 * std::abs(b.cl)) << "y+ grid C_L " << a.cl << ", elliptic " << b.cl;
  EXPECT_NEAR(a.cd, b.cd, 3e-4) << "y+ grid C_D " << a.cd << ", elliptic " << b.cd;
}

}  // namespace
}  // namespace aeroblocks::cfd
