// The flap as a moved surface (cfd/flap_deformation.h): the deformed grid against its own
// definition (the flap turns rigidly about the hinge, the section ahead and the far field stay,
// multigrid levels deform to the same nodes), the exact 2-D geometric conservation law of the
// swept areas, and the solver on it: a uniform flow stays uniform while the flap oscillates,
// the steady lift and hinge moment of a deflected flap against thin-airfoil theory (computed
// here by a vortex lattice, an independent method), transpiration against the moved surface on
// a thin section where the two must agree, and the viscous wall's flap, which transpiration
// could not move (docs/rans.md, "The flap as a moved surface").
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "cfd/euler_solver.h"
#include "cfd/flap_deformation.h"

namespace aeroblocks::cfd {
namespace {

constexpr double kDeg = M_PI / 180.0;

OGrid section(const char* airfoil, int ni, int nj, double wall_spacing = 0.0) {
  GridSpec spec;
  spec.ni = ni;
  spec.nj = nj;
  spec.wall_spacing = wall_spacing;
  return make_ogrid(Airfoil::naca4(airfoil), spec);
}

struct Nodes {
  std::vector<double> x, y;
};
Nodes deformed(const FlapDeformation& d, const OGrid& g, double delta) {
  Nodes n{std::vector<double>(g.node_x.size()), std::vector<double>(g.node_y.size())};
  d.nodes(delta, n.x.data(), n.y.data());
  return n;
}

TEST(FlapDeformation, TheFlapTurnsRigidlyAboutTheHingeAndTheRestStays) {
  const OGrid g = section("naca0012", 128, 64);
  FlapDeformationSpec spec;  // hinge 0.75, fairing 0.02, rigid 0.05, decay 1
  const FlapDeformation d(g, spec);
  const double delta = 5.0 * kDeg;
  const Nodes n = deformed(d, g, delta);
  int flap = 0, fore = 0;
  for (int i = 0; i < g.ni; ++i) {
    const int k = i;  // wall node (i, 0)
    const double x0 = g.node_x[k], y0 = g.node_y[k];
    if (x0 > spec.x_hinge + spec.fairing) {  // the exact rotation, clockwise by delta
      ++flap;
      const double rx = x0 - spec.x_hinge, ry = y0;
      EXPECT_NEAR(n.x[k], spec.x_hinge + std::cos(delta) * rx + std::sin(delta) * ry, 1e-14) << i;
      EXPECT_NEAR(n.y[k], -std::sin(delta) * rx + std::cos(delta) * ry, 1e-14) << i;
    } else if (x0 < spec.x_hinge - spec.fairing) {
      ++fore;
      EXPECT_EQ(n.x[k], x0) << i;
      EXPECT_EQ(n.y[k], y0) << i;
    }
  }
  EXPECT_GT(flap, 10);
  EXPECT_GT(fore, 60);
  // The trailing edge goes down by (1 - x_hinge) sin(delta).
  EXPECT_NEAR(n.y[0], -(1.0 - spec.x_hinge) * std::sin(delta), 1e-12);
  // Within the rigid radius of a flap wall node the grid turns with it (the boundary layer
  // keeps its shape); beyond the decay radius nothing moves.
  for (int j = 0; j <= g.nj; ++j)
    for (int i = 0; i <= g.ni; ++i) {
      const int k = j * (g.ni + 1) + i;
      const double d0 = std::hypot(g.node_x[k] - g.node_x[i], g.node_y[k] - g.node_y[i]);
      if (d0 >= spec.decay_radius) {
        EXPECT_EQ(n.x[k], g.node_x[k]);
        EXPECT_EQ(n.y[k], g.node_y[k]);
      }
      if (d0 < spec.rigid_radius && g.node_x[i] > spec.x_hinge + spec.fairing + 0.5 * d0) {
        EXPECT_NEAR(d.weight(i, j), 1.0, 1e-15);
      }
    }
}

TEST(FlapDeformation, EveryMultigridLevelDeformsToTheNodesOfTheLevelBelow) {
  const OGrid fine = section("naca0012", 128, 64);
  const OGrid coarse = coarsen(fine);
  const FlapDeformation df(fine, {}), dc(coarse, {});
  const Nodes nf = deformed(df, fine, -7.0 * kDeg), nc = deformed(dc, coarse, -7.0 * kDeg);
  for (int j = 0; j <= coarse.nj; ++j)
    for (int i = 0; i <= coarse.ni; ++i) {
      EXPECT_EQ(nc.x[j * (coarse.ni + 1) + i], nf.x[2 * j * (fine.ni + 1) + 2 * i]);
      EXPECT_EQ(nc.y[j * (coarse.ni + 1) + i], nf.y[2 * j * (fine.ni + 1) + 2 * i]);
    }
}

// The four swept areas of a cell (east minus west, north minus south, in the solver's face
// orientations) sum to the change of its shoelace area, for any motion of the nodes.
TEST(FlapDeformation, SweptAreasSumToEachCellsAreaChange) {
  const OGrid g = section("naca0012", 64, 32);
  const FlapDeformation d(g, {});
  const Nodes a = deformed(d, g, 1.0 * kDeg), b = deformed(d, g, 9.0 * kDeg);
  OGrid ga = g, gb = g;
  ga.node_x = a.x, ga.node_y = a.y, gb.node_x = b.x, gb.node_y = b.y;
  compute_metrics(ga);
  compute_metrics(gb);
  const int ni = g.ni;
  auto swept_i = [&](int i, int j) {  // along (i, j) -> (i, j + 1), left normal (+i)
    const int p = j * (ni + 1) + i, q = p + ni + 1;
    return swept_area_left(a.x[p], a.y[p], a.x[q], a.y[q], b.x[p], b.y[p], b.x[q], b.y[q]);
  };
  auto swept_j = [&](int i, int j) {  // along (i, j) -> (i + 1, j), right normal (+j)
    const int p = j * (ni + 1) + i, q = p + 1;
    return -swept_area_left(a.x[p], a.y[p], a.x[q], a.y[q], b.x[p], b.y[p], b.x[q], b.y[q]);
  };
  double worst = 0.0, largest_change = 0.0;
  for (int j = 0; j < g.nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const int c = j * ni + i;
      const double change = gb.area[c] - ga.area[c];
      const double swept = swept_i(i + 1, j) - swept_i(i, j) + swept_j(i, j + 1) - swept_j(i, j);
      worst = std::max(worst, std::abs(swept - change) / ga.area[c]);
      largest_change = std::max(largest_change, std::abs(change) / ga.area[c]);
    }
  EXPECT_LT(worst, 1e-11);
  EXPECT_GT(largest_change, 1e-3);  // the motion does change the areas
}

TEST(FlapDeformation, TenDegreesFoldNoCellOfTheEulerOrTheWallResolvedGrids) {
  GridSpec wall;
  wall.ni = 160;
  wall.nj = 96;
  wall.yplus = 1.0;
  wall.reynolds = 5.04e6;
  wall.wall_normal_start = true;  // BACT's RANS grid (diagrams/bact_rans_open_loop.json)
  for (const OGrid& g : {section("naca0012", 160, 64), make_ogrid(Airfoil::naca4("naca0012"), wall)}) {
    const FlapDeformation d(g, {});
    for (double deg : {-10.0, 10.0}) {
      const Nodes n = deformed(d, g, deg * kDeg);
      OGrid moved = g;
      moved.node_x = n.x;
      moved.node_y = n.y;
      ASSERT_NO_THROW(compute_metrics(moved)) << deg;
      double smallest = 1e300;
      for (std::size_t c = 0; c < g.area.size(); ++c) smallest = std::min(smallest, moved.area[c] / g.area[c]);
      EXPECT_GT(smallest, 0.5) << deg << " deg on " << g.ni << " x " << g.nj;
    }
  }
}

TEST(FlapDeformation, RefusesASpecWithoutAFairingOrWithTheRadiiCrossed) {
  const OGrid g = section("naca0012", 32, 8);
  FlapDeformationSpec s;
  s.fairing = 0.0;
  EXPECT_THROW(FlapDeformation(g, s), std::invalid_argument);
  s = {};
  s.decay_radius = 0.01;
  try {
    FlapDeformation d(g, s);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("decay_radius"), std::string::npos) << e.what();
  }
  SolverOptions opt;
  opt.flap = FlapModel::moved_surface;
  opt.flap_rigid_radius = -1.0;
  EXPECT_THROW(EulerSolver(g, {0.5, 0.0, 1.4}, opt), std::invalid_argument);
  EXPECT_EQ(parse_flap_model("moved-surface"), FlapModel::moved_surface);
  EXPECT_THROW(parse_flap_model("hinged"), std::invalid_argument);
}

// No body and the flap oscillating by 8 deg: the grid deforms, the cells' areas change, and a
// uniform flow must stay uniform (the swept-area face speeds in BDF2 form: the same swept
// areas in BDF1 form leave a deviation of 2e-3, and no deformation speeds more).
TEST(MovedSurfaceFlap, FreeStreamIsPreservedOnTheDeformingGrid) {
  SolverOptions opt;
  opt.wall_is_farfield = true;
  opt.flap = FlapModel::moved_surface;
  EulerSolver s(section("naca0012", 64, 16), {0.7, 3.0, 1.4}, opt);
  StepOptions step;
  step.max_subiterations = 5;
  const double omega = 0.5, dt = 0.4;
  for (int n = 1; n <= 12; ++n) {
    Motion m;
    m.delta = 8.0 * kDeg * std::sin(omega * n * dt);
    m.deltadot = 8.0 * kDeg * omega * std::cos(omega * n * dt);
    m.theta = 0.1 * std::sin(0.6 * omega * n * dt);
    m.thetadot = 0.06 * omega * std::cos(0.6 * omega * n * dt);
    s.advance(n == 5 ? 0.5 * dt : dt, m, step);  // one BDF1 step (dt changes) on the way
  }
  EXPECT_LT(s.max_deviation_from_freestream(), 1e-12);
}

// Thin-airfoil theory for a flap (a vortex lattice on the camber line, Prandtl-Glauert
// scaled): lift and hinge moment per radian of deflection, / (q c) and / (q c^2).
struct ThinAirfoilFlap {
  double cl = 0.0, ch = 0.0;
};
ThinAirfoilFlap thin_airfoil_flap(double x_hinge, double mach) {
  const int n = 800;
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd rhs(n), xv(n), dx(n);
  for (int k = 0; k < n; ++k) {  // cosine panels, vortex at 1/4, collocation at 3/4
    const double x0 = 0.5 * (1.0 - std::cos(M_PI * k / n)), x1 = 0.5 * (1.0 - std::cos(M_PI * (k + 1) / n));
    dx(k) = x1 - x0;
    xv(k) = x0 + 0.25 * dx(k);
  }
  for (int r = 0; r < n; ++r) {
    const double xc = xv(r) + 0.5 * dx(r);
    rhs(r) = xc > x_hinge ? 1.0 : 0.0;  // downwash the flap's slope -1 (per radian) asks for
    for (int k = 0; k < n; ++k) A(r, k) = 1.0 / (2.0 * M_PI * (xc - xv(k)));
  }
  const Eigen::VectorXd gamma = A.partialPivLu().solve(rhs);
  const double beta = std::sqrt(1.0 - mach * mach);
  ThinAirfoilFlap t;
  for (int k = 0; k < n; ++k) {
    t.cl += 2.0 * gamma(k) / beta;
    if (xv(k) > x_hinge) t.ch -= 2.0 * gamma(k) * (xv(k) - x_hinge) / beta;
  }
  return t;
}

TEST(MovedSurfaceFlap, TheVortexLatticeIsThinAirfoilTheory) {
  // Glauert's closed form for the lift: 2 (pi - theta_h + sin theta_h) per radian.
  const double th = std::acos(1.0 - 2.0 * 0.75);
  EXPECT_NEAR(thin_airfoil_flap(0.75, 0.0).cl, 2.0 * (M_PI - th + std::sin(th)), 2e-3);
}

Coefficients steady_flap(const char* airfoil, FlapModel flap, double delta, int iterations = 800) {
  SolverOptions opt;
  opt.threads = 2;
  opt.flap = flap;
  EulerSolver s(section(airfoil, 128, 64), {0.3, 0.0, 1.4}, opt);
  SteadyOptions so;
  so.max_iterations = iterations;
  Motion m;
  m.delta = delta;
  s.solve_steady(so, m);
  return s.coefficients();
}

// On a 4 % thick section, where thickness is a small correction, both flaps give the thin
// airfoil's lift (measured 0.13997 transpiration, 0.14389 moved, theory 0.14002) and hinge
// moment (-0.00185, -0.00210, theory -0.00216). On NACA 0012 the moved surface's lift is 10 %
// above the theory (thickness raises the lift slope) and the transpiration's hinge moment
// falls to 45 % of it (docs/rans.md).
TEST(MovedSurfaceFlap, SteadyLiftAndHingeMomentAreThinAirfoilTheoryOnAThinSection) {
  const double delta = 2.0 * kDeg;
  const ThinAirfoilFlap theory = thin_airfoil_flap(0.75, 0.3);
  const Coefficients moved = steady_flap("naca0004", FlapModel::moved_surface, delta);
  const Coefficients blown = steady_flap("naca0004", FlapModel::transpiration, delta);
  EXPECT_NEAR(moved.cl, theory.cl * delta, 0.04 * theory.cl * delta);
  EXPECT_NEAR(moved.ch, theory.ch * delta, 0.06 * std::abs(theory.ch * delta));
  EXPECT_NEAR(blown.cl, theory.cl * delta, 0.02 * theory.cl * delta);
  EXPECT_NEAR(blown.ch, theory.ch * delta, 0.2 * std::abs(theory.ch * delta));
  EXPECT_NEAR(moved.cl, blown.cl, 0.04 * blown.cl);
}

// The flap oscillating by 1 deg at k = omega c / (2 V) = 0.1 on the thin section: the two flap
// models give the same first harmonic of the lift (measured on 96 x 32, 32 steps a cycle:
// C_L / delta 3.3475 at -10.62 deg moved, 3.3031 at -10.55 deg transpiration; the moved
// surface's own time-step error: 3.3532 and 3.3539 at 64 and 128 steps, docs/rans.md).
struct Harmonic {
  double amplitude = 0.0, phase_deg = 0.0;
};
Harmonic oscillating_flap_lift(FlapModel flap, int steps_per_cycle) {
  SolverOptions opt;
  opt.threads = 2;
  opt.flap = flap;
  const double mach = 0.3;
  EulerSolver s(section("naca0004", 96, 32), {mach, 0.0, 1.4}, opt);
  SteadyOptions so;
  so.max_iterations = 400;
  s.solve_steady(so);
  const double amp = 1.0 * kDeg, omega = 2.0 * 0.1 * mach, dt = 2.0 * M_PI / omega / steps_per_cycle;
  StepOptions st;
  st.max_subiterations = 40;
  st.subiteration_drop = 1e-3;
  double a = 0.0, b = 0.0;
  for (int n = 1; n <= 3 * steps_per_cycle; ++n) {
    const double t = n * dt;
    Motion m;
    m.delta = amp * std::sin(omega * t);
    m.deltadot = amp * omega * std::cos(omega * t);
    s.advance(dt, m, st);
    if (n > 2 * steps_per_cycle) {  // the third cycle's first harmonic
      a += 2.0 / steps_per_cycle * s.coefficients().cl * std::sin(omega * t);
      b += 2.0 / steps_per_cycle * s.coefficients().cl * std::cos(omega * t);
    }
  }
  return {std::hypot(a, b) / amp, std::atan2(b, a) / kDeg};
}

TEST(MovedSurfaceFlap, AnOscillatingFlapLiftsAsTranspirationDoesOnAThinSection) {
  const Harmonic moved = oscillating_flap_lift(FlapModel::moved_surface, 32);
  const Harmonic blown = oscillating_flap_lift(FlapModel::transpiration, 32);
  EXPECT_NEAR(moved.amplitude, blown.amplitude, 0.03 * blown.amplitude);
  EXPECT_NEAR(moved.phase_deg, blown.phase_deg, 0.5);
  EXPECT_LT(moved.phase_deg, -5.0);  // the wake's lag (Theodorsen's C(0.1) lags by 11.7 deg)
  EXPECT_GT(moved.phase_deg, -20.0);
}

}  // namespace
}  // namespace aeroblocks::cfd
