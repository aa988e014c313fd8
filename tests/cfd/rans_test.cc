// The viscous solver (laminar and rans-sa) on coarse grids: input refusals, a diverging
// turbulence solution stopped with a message, a restored step repeated bit for bit, thread
// independence, and the two reference cases in bands a wrong solver fails: the GAMM laminar
// NACA 0012 (M 0.5, Re 5000; Bristeau et al. 1987) and TMR's NACA 0012 with SA (M 0.15,
// Re 6e6, CFL3D C_D 0.00819). Their grid studies are in rans_slow_test.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "cfd/euler_solver.h"
#include "cfd/flux.h"

namespace aeroblocks::cfd {
namespace {

OGrid naca0012(int ni, int nj, double wall_spacing) {
  GridSpec spec;
  spec.ni = ni;
  spec.nj = nj;
  spec.wall_spacing = wall_spacing;
  return make_ogrid(Airfoil::naca4("naca0012"), spec);
}

FlowConditions viscous(FlowModel model, double mach, double alpha, double reynolds) {
  FlowConditions f{mach, alpha, 1.4};
  f.model = model;
  f.reynolds = reynolds;
  return f;
}

std::string refusal(const FlowConditions& f) {
  try {
    EulerSolver s(naca0012(32, 8, 0.0), f);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(RansInput, RefusesAMissingNegativeOrNonFiniteReynoldsNumberAndBadGasProperties) {
  FlowConditions f = viscous(FlowModel::rans_sa, 0.15, 0.0, 0.0);
  EXPECT_NE(refusal(f).find("Reynolds number is missing"), std::string::npos) << refusal(f);
  f.reynolds = -1e6;
  EXPECT_NE(refusal(f).find("Reynolds number is -1000000"), std::string::npos) << refusal(f);
  f.reynolds = std::numeric_limits<double>::infinity();
  EXPECT_NE(refusal(f).find("Reynolds number"), std::string::npos) << refusal(f);
  f.reynolds = std::nan("");
  EXPECT_NE(refusal(f).find("Reynolds number"), std::string::npos) << refusal(f);
  f.reynolds = 6e6;
  f.temperature = 0.0;
  EXPECT_NE(refusal(f).find("free-stream temperature"), std::string::npos) << refusal(f);
  f.temperature = 300.0;
  f.prandtl = -0.72;
  EXPECT_NE(refusal(f).find("the Prandtl number"), std::string::npos) << refusal(f);
  f.prandtl = 0.72;
  f.prandtl_turbulent = std::nan("");
  EXPECT_NE(refusal(f).find("turbulent Prandtl number"), std::string::npos) << refusal(f);
  f.prandtl_turbulent = 0.9;
  f.nu_tilde_farfield = -3.0;
  EXPECT_NE(refusal(f).find("nu_tilde"), std::string::npos) << refusal(f);
  f.model = FlowModel::laminar;  // laminar ignores nu_tilde but needs the Reynolds number
  EXPECT_EQ(refusal(f), "accepted");
  f.reynolds = 0.0;
  EXPECT_NE(refusal(f).find("flow model laminar: the Reynolds number is missing"), std::string::npos);
  f.model = FlowModel::euler;  // Euler ignores all of them
  EXPECT_EQ(refusal(f), "accepted");
  EXPECT_EQ(parse_flow_model("laminar"), FlowModel::laminar);
  EXPECT_STREQ(flow_model_name(FlowModel::laminar), "laminar");
  EXPECT_STREQ(flow_model_name(FlowModel::rans_sa), "rans-sa");
}

TEST(RansSolver, ABlownUpTurbulenceSolutionStopsWithAMessage) {
  FlowConditions f = viscous(FlowModel::rans_sa, 0.3, 0.0, 1e5);
  f.nu_tilde_farfield = 1e9;  // an absurd free stream: nu_tilde above 1e8 nu_inf at once
  EulerSolver s(naca0012(64, 16, 5e-4), f);
  SteadyOptions o;
  o.max_iterations = 20;
  try {
    s.solve_steady(o);
    FAIL() << "a blown-up nu_tilde was accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("Spalart-Allmaras solution diverged"), std::string::npos) << what;
    EXPECT_NE(what.find("lower the CFL"), std::string::npos) << what;
  }
}

struct Snapshot {
  std::vector<double> U, N;
  Coefficients coef;
};

Snapshot snapshot(const EulerSolver& s) {
  Snapshot out;
  for (int j = 0; j < s.grid().nj; ++j)
    for (int i = 0; i < s.grid().ni; ++i) {
      const double* u = s.conserved(i, j);
      out.U.insert(out.U.end(), u, u + 4);
      out.N.push_back(s.nu_tilde(i, j));
    }
  out.coef = s.coefficients();
  return out;
}

void expect_same_bits(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.U.size(), b.U.size());
  int differ = 0;
  for (std::size_t k = 0; k < a.U.size(); ++k) differ += a.U[k] != b.U[k];
  for (std::size_t k = 0; k < a.N.size(); ++k) differ += a.N[k] != b.N[k];
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(a.coef.cl, b.coef.cl);
  EXPECT_EQ(a.coef.cd_friction, b.coef.cd_friction);
  EXPECT_EQ(a.coef.cm, b.coef.cm);
}

// A pitching, plunging, flapping step of a turbulent flow (all of the state moves).
// Plunge, pitch and the flap (a moved surface: the grid deforms, so a restored step must
// restore the deflection history too).
Motion moving(double t) {
  return {0.01 * std::sin(t), 0.01 * std::cos(t), 0.02 * std::sin(t), 0.02 * std::cos(t), 0.03 * std::sin(t),
          0.03 * std::cos(t)};
}

TEST(RansSolver, ARestoredStepRepeatsBitForBitIncludingNuTilde) {
  SolverOptions opt;
  opt.threads = 2;
  EulerSolver s(naca0012(64, 16, 5e-4), viscous(FlowModel::rans_sa, 0.3, 2.0, 1e5), opt);
  SteadyOptions so;
  so.max_iterations = 40;
  s.solve_steady(so);
  StepOptions st;
  st.max_subiterations = 4;
  const double dt = 0.2;
  s.advance(dt, moving(dt), st);  // a BDF2 history that differs from the current state
  s.prepare_checkpoint();
  s.save_checkpoint();
  const Snapshot before = snapshot(s);
  s.advance(dt, moving(2 * dt), st);
  s.advance(dt, moving(3 * dt), st);
  const Snapshot first = snapshot(s);
  s.restore_checkpoint();
  expect_same_bits(snapshot(s), before);
  s.advance(dt, moving(2 * dt), st);
  s.advance(dt, moving(3 * dt), st);
  expect_same_bits(snapshot(s), first);
  // The steps changed nu_tilde, so the comparison covers it.
  double change = 0.0;
  for (std::size_t k = 0; k < before.N.size(); ++k) change = std::max(change, std::abs(first.N[k] - before.N[k]));
  EXPECT_GT(change, 0.0);
  // advance_into_next leaves the current state alone until commit_next.
  s.restore_checkpoint();
  s.advance_into_next(dt, moving(2 * dt), st);
  expect_same_bits(snapshot(s), before);
  s.commit_next();
  s.advance(dt, moving(3 * dt), st);
  expect_same_bits(snapshot(s), first);
}

TEST(RansSolver, OneAndTwoThreadsGiveTheSameBits) {
  Snapshot runs[2];
  for (int t = 1; t <= 2; ++t) {
    SolverOptions opt;
    opt.threads = t;
    EulerSolver s(naca0012(64, 16, 5e-4), viscous(FlowModel::rans_sa, 0.3, 2.0, 1e5), opt);
    SteadyOptions so;
    so.max_iterations = 30;
    s.solve_steady(so);
    StepOptions st;
    st.max_subiterations = 3;
    s.advance(0.2, moving(0.2), st);
    runs[t - 1] = snapshot(s);
  }
  expect_same_bits(runs[0], runs[1]);
}

// The moving no-slip wall: a grid translating at (0, -hdot) through air at Mach M sees the flow
// a fixed grid sees at Mach sqrt(M^2 + hdot^2) and incidence atan(hdot / M), with the same
// viscosity (so the fixed case's Reynolds number is larger by sqrt(M^2 + hdot^2) / M). The
// dimensional forces, friction included, must agree to truncation error.
TEST(LaminarSolver, PlungingAtConstantSpeedEqualsAnIncidenceChange) {
  const double kPi = 3.14159265358979323846;
  SolverOptions opt;
  opt.farfield_vortex = false;
  opt.threads = 2;
  const double mach = 0.5, hdot = 0.5 * std::tan(3.0 * kPi / 180.0), re = 2000.0, speed = std::hypot(mach, hdot);
  EulerSolver moving(naca0012(64, 32, 4e-3), viscous(FlowModel::laminar, mach, 0.0, re), opt);
  Motion m;
  m.hdot = hdot;
  SteadyOptions so;
  so.max_iterations = 2000;
  so.residual_drop = 1e-9;
  moving.solve_steady(so, m);
  EulerSolver fixed(naca0012(64, 32, 4e-3),
                    viscous(FlowModel::laminar, speed, std::atan2(hdot, mach) * 180.0 / kPi, re * speed / mach), opt);
  fixed.solve_steady(so);
  const double q_moving = 0.5 * mach * mach, q_fixed = 0.5 * speed * speed;
  const double fy_moving = moving.coefficients().fy * q_moving, fy_fixed = fixed.coefficients().fy * q_fixed;
  const double fx_moving = moving.coefficients().fx * q_moving, fx_fixed = fixed.coefficients().fx * q_fixed;
  EXPECT_GT(fy_fixed, 0.0);
  // Measured: 2.17842e-2 both in fy (1.9e-7 relative), 1.17825e-2 in fx (4.6e-8); with the
  // wall still (not moving with the grid) the test fails.
  EXPECT_NEAR(fy_moving, fy_fixed, 1e-5 * std::abs(fy_fixed));
  EXPECT_NEAR(fx_moving, fx_fixed, 1e-5 * std::abs(fx_fixed));
  EXPECT_GT(fixed.coefficients().cd_friction, 0.3 * fixed.coefficients().cd);  // friction matters here
}

// GAMM workshop laminar case (Bristeau et al. 1987): NACA 0012, M 0.5, Re 5000, alpha 0,
// total C_D about 0.055-0.056 with a separation near x/c 0.81. On 128 x 64 cells the
// solver gives 0.0593 (docs/rans.md); the band admits that coarse-grid excess and no more.
TEST(LaminarSolver, GammNaca0012DragAndSeparationOnACoarseGrid) {
  SolverOptions opt;
  opt.threads = 2;
  EulerSolver s(naca0012(128, 64, 2e-3), viscous(FlowModel::laminar, 0.5, 0.0, 5000.0), opt);
  SteadyOptions so;
  so.max_iterations = 800;
  so.residual_drop = 1e-6;
  s.solve_steady(so);
  const Coefficients& c = s.coefficients();
  EXPECT_NEAR(c.cd, 0.0556, 0.005);
  EXPECT_NEAR(c.cd, c.cd_pressure + c.cd_friction, 1e-14);
  EXPECT_GT(c.cd_friction, 0.5 * c.cd);  // friction dominates at Re 5000
  EXPECT_LT(std::abs(c.cl), 1e-6);
  // Separation: C_f (along i, which runs upstream on the upper side) changes sign from
  // negative (attached) to positive (reversed) going aft on the upper surface.
  const auto pts = s.surface_cp();
  double x_sep = 0.0;
  for (int i = static_cast<int>(pts.size()) / 2 - 1; i > 0; --i)
    if (pts[i].x > 0.3 && pts[i].cf < 0.0 && pts[i - 1].cf >= 0.0) {
      x_sep = 0.5 * (pts[i].x + pts[i - 1].x);
      break;
    }
  EXPECT_GT(x_sep, 0.75);
  EXPECT_LT(x_sep, 0.95);
}

// TMR NACA 0012 with SA at alpha 0 (M 0.15, Re 6e6, 300 K): CFL3D C_D 0.00819 on the
// 897 x 257 grid; on 192 x 96 cells with a 4e-6 chord wall spacing the solver gives 0.00935
// after 600 cycles (pressure 0.00314, friction 0.00620; docs/rans.md). The band is +-20 %: a
// laminar (C_D ~ 0.003) or inviscid-like boundary layer, or a wrong friction, falls out of it.
TEST(RansSolver, TmrNaca0012ZeroIncidenceDragOnACoarseGrid) {
  SolverOptions opt;
  opt.threads = 2;
  FlowConditions f = viscous(FlowModel::rans_sa, 0.15, 0.0, 6e6);
  EulerSolver s(naca0012(192, 96, 4e-6), f, opt);
  SteadyOptions so;
  so.max_iterations = 600;
  s.solve_steady(so);
  const Coefficients& c = s.coefficients();
  EXPECT_NEAR(c.cd, 0.00819, 0.2 * 0.00819);
  EXPECT_GT(c.cd_friction, 0.5 * c.cd);
  EXPECT_LT(std::abs(c.cl), 1e-3);
  double yplus = 0.0;
  for (const auto& p : s.surface_cp()) yplus = std::max(yplus, p.yplus);
  EXPECT_GT(yplus, 0.1);
  EXPECT_LT(yplus, 2.0);
}

// The flap is a transpiration condition (the flow's tangency to the deflected surface). With
// Euler a 2 deg flap at M 0.3 and alpha 0 adds the lift of thin-airfoil theory with
// Prandtl-Glauert's factor, 2 (pi - theta_h + sin theta_h) delta / beta, cos theta_h = 1 - 2 x_h
// (0.1400 at x_h 0.75), and its hinge moment pushes it back. On the no-slip wall the same
// condition had no steady effect (C_L 0.00001: the flow at the wall has no speed to turn) and
// blowing the free stream's normal velocity gave 2.5 times the theory, so the viscous models
// refuse a deflected or moving flap, naming it, instead of answering wrongly.
// The flap on the no-slip wall is a moved surface (by default for the viscous models): a 2 deg
// flap at M 0.3 turns the flow as the inviscid flap does, less the boundary layer's
// decambering (measured on 64 x 32: C_L 0.1414 with rans-sa at Re 6e6, 0.1495 with Euler's
// moved surface, thin-airfoil theory 0.1400; C_H -0.00205 and -0.00185). Transpiration, which
// had no steady effect there (C_L 0.00001), is refused.
TEST(RansSolver, TheFlapIsAMovedSurfaceThatTurnsTheFlowOnTheViscousWall) {
  const double mach = 0.3, delta = 2.0 * M_PI / 180.0;
  SolverOptions opt;
  opt.threads = 2;
  SteadyOptions so;
  so.max_iterations = 600;
  Motion m;
  m.delta = delta;
  SolverOptions euler_opt = opt;
  euler_opt.flap = FlapModel::moved_surface;
  EulerSolver euler(naca0012(64, 32, 0.0), {mach, 0.0, 1.4}, euler_opt);
  euler.solve_steady(so, m);
  EulerSolver rans(naca0012(64, 32, 4e-6), viscous(FlowModel::rans_sa, mach, 0.0, 6e6), opt);
  EXPECT_EQ(rans.flap_model(), FlapModel::moved_surface);
  rans.solve_steady(so, m);
  const Coefficients& e = euler.coefficients();
  const Coefficients& r = rans.coefficients();
  EXPECT_GT(r.cl, 0.85 * e.cl) << r.cl << " against " << e.cl;
  EXPECT_LT(r.cl, 1.0 * e.cl);
  EXPECT_LT(r.ch, 0.0);
  EXPECT_NEAR(r.ch, e.ch, 0.3 * std::abs(e.ch));
  // The deflected wall is where the friction acts: the drag grows by little.
  EulerSolver level(naca0012(64, 32, 4e-6), viscous(FlowModel::rans_sa, mach, 0.0, 6e6), opt);
  level.solve_steady(so);
  EXPECT_NEAR(r.cd, level.coefficients().cd, 0.1 * level.coefficients().cd);
  opt.flap = FlapModel::transpiration;
  try {
    EulerSolver refused(naca0012(64, 32, 4e-6), viscous(FlowModel::rans_sa, mach, 0.0, 6e6), opt);
    ADD_FAILURE() << "a transpiration flap on the viscous wall was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be a transpiration condition on a viscous wall"), std::string::npos)
        << e.what();
  }
}

// LM-Roe (Rieper 2011): a jump in normal velocity alone (same density and pressure) enters
// only the acoustic waves, so the whole dissipation, F_roe - (F(L) + F(R)) / 2 with the
// physical fluxes typed here, is scaled by z = min(1, max(M_L, M_R)); equal states give the
// physical flux; above Mach 1 nothing changes.
TEST(LowMachRoe, ScalesTheNormalVelocityDissipationByTheLocalMachNumber) {
  const double gamma = 1.4, nx = 0.6, ny = 0.8;
  auto physical = [&](const Prim& w, double* f) {
    const double q = w.u * nx + w.v * ny, E = w.p / (gamma - 1.0) + 0.5 * w.rho * (w.u * w.u + w.v * w.v);
    f[0] = w.rho * q;
    f[1] = w.rho * w.u * q + w.p * nx;
    f[2] = w.rho * w.v * q + w.p * ny;
    f[3] = (E + w.p) * q;
  };
  auto dissipation = [&](const Prim& L, const Prim& R, bool low_mach, double* d) {
    double f[4], fl[4], fr[4];
    roe_flux(L, R, nx, ny, 0.0, gamma, 0.1, f, low_mach);
    physical(L, fl);
    physical(R, fr);
    for (int k = 0; k < 4; ++k) d[k] = f[k] - 0.5 * (fl[k] + fr[k]);
  };
  const double p = 1.0 / gamma;  // a = 1 at rho = 1
  // Tangential velocity 0.05 (M 0.05) plus normal velocities 0.01 and 0.014 (local Mach
  // numbers sqrt(0.05^2 + q^2)); the right state is the faster, so z = M_R.
  const double tx = -ny, ty = nx;
  const Prim L{1.0, 0.05 * tx + 0.010 * nx, 0.05 * ty + 0.010 * ny, p};
  const Prim R{1.0, 0.05 * tx + 0.014 * nx, 0.05 * ty + 0.014 * ny, p};
  const double z = std::hypot(0.05, 0.014);
  double roe[4], lm[4];
  dissipation(L, R, false, roe);
  dissipation(L, R, true, lm);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(lm[k], z * roe[k], 1e-14) << k;
  EXPECT_GT(std::abs(roe[1]), 1e-4);  // the Roe dissipation is there to scale
  // Consistency: equal states give the physical flux.
  double f[4], fp[4];
  roe_flux(R, R, nx, ny, 0.0, gamma, 0.1, f, true);
  physical(R, fp);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(f[k], fp[k], 1e-15) << k;
  // Supersonic states (M 1.2 and 1.3): z = 1, Roe's flux bit for bit.
  const Prim Ls{1.0, 1.2 * nx, 1.2 * ny, p}, Rs{1.0, 1.3 * nx, 1.3 * ny, p};
  double a[4], b[4];
  roe_flux(Ls, Rs, nx, ny, 0.0, gamma, 0.1, a, false);
  roe_flux(Ls, Rs, nx, ny, 0.0, gamma, 0.1, b, true);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(a[k], b[k]) << k;
}

// TMR NACA 0012 with SA at alpha 10 (M 0.15, Re 6e6): CFL3D C_L 1.0909, C_D 0.01231. On
// 128 x 64 cells (4e-6 wall spacing) with the low-Mach options (LM-Roe, unlimited MUSCL) the
// solver gives C_L 1.06948, C_D 0.01452 after 1200 cycles (1.0731, 0.01431 after 1500;
// docs/rans.md, "What was wrong"); with the default Roe flux and van Albada limiter 1.0276 and
// 0.03328 (+170 %) after 1500, with the unlimited MUSCL alone C_D 0.01886 after 1200, with
// LM-Roe alone 0.0206 after 1500. The bands (C_L 3 %, C_D 25 %) hold only with both.
TEST(RansSolver, TmrNaca0012Alpha10WithTheLowMachOptionsOnACoarseGrid) {
  SolverOptions opt;
  opt.threads = 2;
  opt.low_mach_roe = true;
  opt.limiter = false;
  FlowConditions f = viscous(FlowModel::rans_sa, 0.15, 10.0, 6e6);
  EulerSolver s(naca0012(128, 64, 4e-6), f, opt);
  SteadyOptions so;
  so.max_iterations = 1200;
  so.residual_drop = 1e-10;
  s.solve_steady(so);
  const Coefficients& c = s.coefficients();
  EXPECT_NEAR(c.cl, 1.0909, 0.03 * 1.0909);
  EXPECT_NEAR(c.cd, 0.01231, 0.25 * 0.01231);
  EXPECT_GT(c.cd_friction, 0.3 * c.cd);
  std::printf("TMR alpha 10, 128 x 64, low-Mach options: C_L %.5f C_D %.5f (friction %.5f)\n", c.cl, c.cd,
              c.cd_friction);
}

}  // namespace
}  // namespace aeroblocks::cfd
