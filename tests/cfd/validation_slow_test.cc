// Validation cases of ../shared/reference/cfd_validation.md on the default and finer grids
// (label `slow`). Each prints its numbers; with AEROBLOCKS_CFD_OUT=<dir> it also writes the
// C_p and loop CSVs that docs/cfd.md plots (scripts/cfd_plots.py).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cfd/cases.h"
#include "cfd/euler_solver.h"

namespace aeroblocks::cfd {
namespace {

constexpr double kPi = 3.14159265358979323846;

OGrid grid(int ni, int nj) {
  GridSpec spec;
  spec.ni = ni;
  spec.nj = nj;
  return make_ogrid(Airfoil::naca4("naca0012"), spec);
}

std::string out_path(const std::string& name) {
  const char* dir = std::getenv("AEROBLOCKS_CFD_OUT");
  if (!dir) return {};
  std::filesystem::create_directories(dir);
  return (std::filesystem::path(dir) / name).string();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void check_agard_case(int ni, int nj) {
  const auto t0 = std::chrono::steady_clock::now();
  EulerSolver s(grid(ni, nj), {0.8, 1.25, 1.4});
  SteadyOptions so;
  so.residual_drop = 1e-6;
  const SteadyResult r = s.solve_steady(so);
  const Coefficients& c = s.coefficients();
  const ShockPositions sh = find_shocks(s.surface_cp(), 0.8, 1.4);
  ASSERT_EQ(sh.upper.size(), 1u);
  ASSERT_EQ(sh.lower.size(), 1u);
  std::printf("[agard %dx%d] CL %.4f CD %.5f CM(c/4) %.4f shocks %.3f / %.3f cycles %d drop %.1e %.1f s\n", ni, nj,
              c.cl, c.cd, c.cm, sh.upper[0], sh.lower[0], r.iterations, r.residual_drop, seconds_since(t0));
  EXPECT_TRUE(r.converged);
  EXPECT_GE(c.cl, 0.33);
  EXPECT_LE(c.cl, 0.37);
  EXPECT_GE(c.cd, 0.020);
  EXPECT_LE(c.cd, 0.026);
  EXPECT_GE(sh.upper[0], 0.60);
  EXPECT_LE(sh.upper[0], 0.66);
  EXPECT_GE(sh.lower[0], 0.32);
  EXPECT_LE(sh.lower[0], 0.38);
  const std::string f = out_path("cp_M080_a125_" + std::to_string(ni) + "x" + std::to_string(nj) + ".csv");
  if (!f.empty()) s.write_cp_csv(f);
}

TEST(CfdValidation, Agard08DefaultGrid) { check_agard_case(160, 64); }
TEST(CfdValidation, Agard08FineGrid) { check_agard_case(320, 128); }

// M 0.5, alpha 0: no shock, so the drag is numerical and must fall with the grid, as must the
// entropy error at the wall and the overshoot of the stagnation C_p.
TEST(CfdValidation, SubsonicDragAndEntropyErrorFallWithTheGrid) {
  const double gamma = 1.4, mach = 0.5;
  const double cp0 = 2.0 / (gamma * mach * mach) * (std::pow(1.0 + 0.5 * (gamma - 1.0) * mach * mach, gamma / (gamma - 1.0)) - 1.0);
  std::vector<double> cd, entropy, overshoot;
  for (int level = 0; level < 3; ++level) {
    const int ni = 96 << level, nj = 32 << level;
    const auto t0 = std::chrono::steady_clock::now();
    EulerSolver s(grid(ni, nj), {mach, 0.0, gamma});
    SteadyOptions so;
    // The finest grid's multigrid convergence slows below 1e-5 (its C_D is the same to 2
    // digits after 3000 and 4000 cycles), so it stops there.
    so.residual_drop = level < 2 ? 1e-7 : 1e-5;
    so.max_iterations = 4000;
    const SteadyResult r = s.solve_steady(so);
    EXPECT_TRUE(r.converged) << r.residual_drop;
    double ds = 0.0;  // max |p/rho^gamma / (p_inf/rho_inf^gamma) - 1| in the wall cells
    for (int i = 0; i < ni; ++i) {
      const double* U = s.conserved(i, 0);
      const double p = (gamma - 1.0) * (U[3] - 0.5 * (U[1] * U[1] + U[2] * U[2]) / U[0]);
      ds = std::max(ds, std::abs(p / std::pow(U[0], gamma) * gamma - 1.0));
    }
    double cp_max = -1e9;
    for (const auto& p : s.surface_cp()) cp_max = std::max(cp_max, p.cp);
    cd.push_back(s.coefficients().cd);
    entropy.push_back(ds);
    overshoot.push_back(cp_max - cp0);
    std::printf("[M0.5 %dx%d] CL %.2e CD %.6f wall entropy error %.2e Cp_max - Cp0 %.4f cycles %d drop %.1e %.1f s\n",
                ni, nj, s.coefficients().cl, cd.back(), ds, overshoot.back(), r.iterations, r.residual_drop,
                seconds_since(t0));
    EXPECT_LT(std::abs(s.coefficients().cl), 1e-6);
  }
  for (int k = 1; k < 3; ++k) {
    EXPECT_LT(cd[k], 0.6 * cd[k - 1]);  // at least first order: the drag error falls
    EXPECT_LT(entropy[k], entropy[k - 1]);
    EXPECT_LT(std::abs(overshoot[k]), std::abs(overshoot[k - 1]));
  }
  EXPECT_LT(cd[2], 5e-4);
}

struct LoopStats {
  double cl_amp, cm_amp, cl_mean_gap;
  bool cm_figure_eight;
};

// The last cycle of a pitch run: amplitudes, the C_L loop's opening at the mean incidence
// (up minus down stroke, relative to the amplitude), and whether the C_M loop crosses itself.
LoopStats last_cycle(const PitchCaseResult& r, int per) {
  const std::size_t n0 = r.samples.size() - per - 1;
  double clmin = 1e9, clmax = -1e9, cmmin = 1e9, cmmax = -1e9;
  for (std::size_t k = n0; k < r.samples.size(); ++k) {
    clmin = std::min(clmin, r.samples[k].cl), clmax = std::max(clmax, r.samples[k].cl);
    cmmin = std::min(cmmin, r.samples[k].cm), cmmax = std::max(cmmax, r.samples[k].cm);
  }
  // Up stroke: phase in (-pi/2, pi/2); down stroke: (pi/2, 3pi/2). C_M difference between
  // the strokes at matched |phase| from the mean: sign changes mean a figure of eight.
  const auto& s = r.samples;
  int sign_changes = 0;
  double prev = 0.0;
  for (int q = 1; q < per / 4; ++q) {
    const double up1 = s[n0 + q].cm, down1 = s[n0 + per / 2 - q].cm;  // same alpha (sin symmetric)
    const double up2 = s[n0 + per / 2 + q].cm, down2 = s[n0 + per - q].cm;
    for (double d : {up1 - down1, up2 - down2}) {
      if (prev != 0.0 && d * prev < 0.0) ++sign_changes;
      prev = d;
    }
  }
  const double gap = s[n0 + per / 2].cl - s[n0].cl;  // down minus up stroke, at the mean incidence
  return {0.5 * (clmax - clmin), 0.5 * (cmmax - cmmin), gap / (clmax - clmin), sign_changes > 0};
}

void write_history(const PitchCaseResult& r, const std::string& name) {
  const std::string f = out_path(name);
  if (f.empty()) return;
  std::ofstream out(f);
  out << "t,cycle,alpha_deg,CL,CM\n";
  out.precision(10);
  for (const auto& s : r.samples) out << s.t << ',' << s.cycle << ',' << s.alpha_deg << ',' << s.cl << ',' << s.cm << '\n';
}

// AGARD CT5: M 0.755, alpha = 0.016 + 2.51 sin(omega t) deg, k = 0.0814, pivot c/4.
TEST(CfdValidation, ForcedPitchCT5) {
  PitchCaseSpec spec;
  spec.steps_per_cycle = 64;
  spec.cycles = 4;
  SolverOptions opt;
  const PitchCaseResult r = run_pitch_case(grid(160, 64), 1.4, spec, opt);
  const LoopStats st = last_cycle(r, spec.steps_per_cycle);
  long sub = 0;
  for (const auto& s : r.samples) sub += s.subiterations;
  std::printf("[CT5 160x64, 64 steps/cycle] CL amplitude %.4f, CM amplitude %.4f, CL loop opening %.3f, CM figure of "
              "eight %d, %.1f cycles/step, %.1f s\n",
              st.cl_amp, st.cm_amp, st.cl_mean_gap, st.cm_figure_eight, double(sub) / (r.samples.size() - 1),
              r.seconds);
  write_history(r, "ct5_160x64_64.csv");
  EXPECT_GE(st.cl_amp, 0.3);
  EXPECT_LE(st.cl_amp, 0.4);
  EXPECT_GE(st.cm_amp, 0.01);
  EXPECT_LE(st.cm_amp, 0.02);
  EXPECT_TRUE(st.cm_figure_eight);
  EXPECT_GT(st.cl_mean_gap, 0.0);  // lift lags incidence: lower on the up stroke than on the down
  // Periodic after the transient: the last two cycles agree.
  const int per = spec.steps_per_cycle;
  double diff = 0.0;
  for (int k = 0; k <= per; ++k)
    diff = std::max(diff, std::abs(r.samples[r.samples.size() - 1 - k].cl - r.samples[r.samples.size() - 1 - per - k].cl));
  EXPECT_LT(diff, 0.02 * st.cl_amp);
}

// Halving the physical step: the last-cycle C_L history converges (coarse grid).
TEST(CfdValidation, ForcedPitchConvergesAsTheTimeStepIsHalved) {
  std::vector<std::vector<double>> cl;  // C_L at the 16 phases common to all runs
  for (int per : {32, 64, 128}) {
    PitchCaseSpec spec;
    spec.steps_per_cycle = per;
    spec.cycles = 3;
    spec.step.subiteration_drop = 1e-3;
    spec.step.max_subiterations = 60;
    const PitchCaseResult r = run_pitch_case(grid(96, 32), 1.4, spec, SolverOptions{});
    std::vector<double> v;
    for (int q = 0; q < 16; ++q) v.push_back(r.samples[r.samples.size() - 1 - q * per / 16].cl);
    cl.push_back(v);
    write_history(r, "ct5_96x32_" + std::to_string(per) + ".csv");
  }
  double e32 = 0.0, e64 = 0.0;
  for (int q = 0; q < 16; ++q) {
    e32 = std::max(e32, std::abs(cl[0][q] - cl[2][q]));
    e64 = std::max(e64, std::abs(cl[1][q] - cl[2][q]));
  }
  std::printf("[CT5 96x32] max |CL(32) - CL(128)| %.5f, |CL(64) - CL(128)| %.5f, ratio %.2f\n", e32, e64, e32 / e64);
  // Already within 1 % of the amplitude at 32 steps per cycle; halving keeps reducing the
  // difference, down to the level the pseudo-time tolerance leaves.
  EXPECT_LT(e64, e32);
  EXPECT_LT(e32, 0.01);
}

// At a very low reduced frequency the C_L(alpha) slope is the steady slope of the same grid.
TEST(CfdValidation, QuasiSteadyLimitMatchesTheSteadySlope) {
  const double mach = 0.5, amp = 0.5;
  const OGrid g = grid(96, 32);
  SolverOptions opt;
  opt.x_pivot = opt.x_moment = 0.25;
  double cl_pm[2];
  for (int k = 0; k < 2; ++k) {
    EulerSolver s(g, {mach, k == 0 ? amp : -amp, 1.4}, opt);
    SteadyOptions so;
    so.residual_drop = 1e-8;
    s.solve_steady(so);
    cl_pm[k] = s.coefficients().cl;
  }
  const double steady_slope = (cl_pm[0] - cl_pm[1]) / (2.0 * amp);
  PitchCaseSpec spec;
  spec.mach = mach;
  spec.alpha_mean_deg = 0.0;
  spec.amplitude_deg = amp;
  spec.reduced_frequency = 0.002;
  spec.steps_per_cycle = 24;
  spec.cycles = 2;
  spec.step.subiteration_drop = 1e-4;
  spec.step.max_subiterations = 100;
  const PitchCaseResult r = run_pitch_case(g, 1.4, spec, opt);
  // Least-squares slope of C_L against alpha over the last cycle.
  double sa = 0, sc = 0, saa = 0, sac = 0;
  const int n = spec.steps_per_cycle;
  for (int k = 0; k < n; ++k) {
    const auto& s = r.samples[r.samples.size() - 1 - k];
    sa += s.alpha_deg, sc += s.cl, saa += s.alpha_deg * s.alpha_deg, sac += s.alpha_deg * s.cl;
  }
  const double slope = (n * sac - sa * sc) / (n * saa - sa * sa);
  std::printf("[quasi-steady k 0.002] CL slope %.5f /deg, steady %.5f /deg, ratio %.4f\n", slope, steady_slope,
              slope / steady_slope);
  EXPECT_NEAR(slope / steady_slope, 1.0, 0.02);
}

}  // namespace
}  // namespace aeroblocks::cfd
