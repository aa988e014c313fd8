// TMR's zero-pressure-gradient flat plate (https://turbmodels.larc.nasa.gov/flatplate.html:
// M 0.2, Re 5e6 per unit length, plate x = 0..2, T 540 R = 300 K) as the O-grid's chord slit:
// a zero-thickness section of chord L = 2, so Re_c = 1e7 and TMR's station x = 0.97 is
// x/c = 0.485 (Re_x 4.85e6). Both sides are walls and the flow at alpha 0 is symmetric.
// docs/rans_flat_plate.md says how this differs from TMR's domain and what it costs.
#pragma once

#include <algorithm>
#include <cmath>
#include <ctime>
#include <memory>
#include <vector>

#include "cfd/euler_solver.h"
#include "cfd/wall_profile.h"
#include "tests/cfd/wall_resolved_grid_spec.h"

namespace aeroblocks::cfd::flat_plate {

inline constexpr double kMach = 0.2, kReynoldsChord = 1e7, kTemperature = 300.0;
inline constexpr double kStation = 0.485;  // x = 0.97 of TMR's plate of length 2
// TMR's SA values, CFL3D on its finest grid (545 x 385), as redistributed with the NASA data in
// SU2's V&V repository (github.com/su2code/VandV, rans/flatplate/plot_data/cfl3d_gridconv_sa.csv);
// FUN3D on the same grid: C_f 0.0027054, C_D 0.0028525.
inline constexpr double kTmrCf097 = 0.00270562;
inline constexpr double kTmrCd = 0.00285985;  // one side, over the plate length

// The same points as diagrams/data/flat_plate.dat: cosine-spaced, y = 0 on both sides.
inline Airfoil airfoil() {
  std::vector<Point2> pts;
  const int n = 40;
  for (int k = n; k >= 0; --k) pts.push_back({0.5 * (1.0 - std::cos(M_PI * k / n)), 0.0});
  for (int k = 1; k <= n; ++k) pts.push_back({0.5 * (1.0 - std::cos(M_PI * k / n)), 0.0});
  return Airfoil::from_points(pts, "flat plate");
}

inline GridSpec grid_spec(int ni, int nj, double yplus) { return wall_resolved_grid_spec(ni, nj, yplus, kReynoldsChord); }

inline FlowConditions flow(FlowModel model = FlowModel::rans_sa) {
  FlowConditions f{kMach, 0.0, 1.4};
  f.model = model;
  f.reynolds = kReynoldsChord;
  f.temperature = kTemperature;
  return f;
}

// Points of TMR's SA C_f(x) curve (CFL3D, 545 x 385; su2code/VandV
// rans/flatplate/plot_data/cfl3d_cf_545x385_sa.csv), x in TMR's units (plate 0..2).
struct CurvePoint {
  double x, cf;
};
inline constexpr CurvePoint kTmrCfCurve[] = {
    {0.0100909220, 0.00493006269}, {0.0505828299, 0.00417610724}, {0.100572534, 0.00379175856},
    {0.199971035, 0.00341812591},  {0.497621000, 0.00298031839},  {0.970084071, 0.00270562153},
    {1.50597763, 0.00254429574},   {1.79594731, 0.00248459517},   {1.90334344, 0.00246638129},
    {1.95704150, 0.00245915283},   {1.98926044, 0.00245601730}};

// One steady run: `cycles` multigrid cycles from the free stream, then `more` cycles on (0: none)
// to measure how far the station's C_f still moves.
struct PlateRun {
  std::unique_ptr<EulerSolver> solver;
  WallProfile upper, lower;
  double cf_before_more = 0.0;  // C_f at the station after `cycles` (the final one is upper.cf)
  double residual_peak = 0.0, residual_final = 0.0;  // density residual relative to the first cycle's
  double cpu_seconds = 0.0;
  int cycles = 0;
};

inline PlateRun run(int ni, int nj, double yplus, int cycles, int more = 0, int threads = 1) {
  const std::clock_t c0 = std::clock();
  PlateRun r;
  SolverOptions opt;
  opt.threads = threads;
  r.solver = std::make_unique<EulerSolver>(make_ogrid(airfoil(), grid_spec(ni, nj, yplus)), flow(), opt);
  SteadyOptions so;
  so.max_iterations = cycles;
  so.residual_drop = 1e-14;
  so.progress_every = 50;
  // The free stream's residual is tiny (only the no-slip wall is out of balance), so the
  // residual first grows as the boundary layer forms: its drop is measured from the peak.
  so.progress = [&r](int, double drop, double) {
    r.residual_peak = std::max(r.residual_peak, drop);
    r.residual_final = drop;
  };
  const SteadyResult sr = r.solver->solve_steady(so);
  r.residual_final = sr.residual_drop;
  r.cycles = sr.iterations;
  if (more > 0) {
    r.cf_before_more = extract_wall_profile(*r.solver, kStation, true).cf;
    SteadyOptions again = so;
    again.max_iterations = more;
    // The continuation measures its residual from its own start: rescale by the last value.
    const double scale = r.residual_final;
    again.progress = [&r, scale](int, double drop, double) { r.residual_final = scale * drop; };
    const SteadyResult s2 = r.solver->solve_steady(again);
    r.residual_final = scale * s2.residual_drop;
    r.cycles += s2.iterations;
  }
  r.upper = extract_wall_profile(*r.solver, kStation, true);
  r.lower = extract_wall_profile(*r.solver, kStation, false);
  r.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
  return r;
}

// Least-squares line u+ = slope ln(y+) + intercept over the points with lo < y+ < hi.
struct LogFit {
  double slope = 0.0, intercept = 0.0;
  int points = 0;
};
inline LogFit fit_log_law(const WallProfile& prof, double lo, double hi) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& p : prof.points)
    if (p.yplus > lo && p.yplus < hi) {
      const double x = std::log(p.yplus);
      sx += x, sy += p.uplus, sxx += x * x, sxy += x * p.uplus, ++n;
    }
  LogFit f;
  f.points = n;
  if (n < 2) return f;
  f.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  f.intercept = (sy - f.slope * sx) / n;
  return f;
}

// Spalding's single formula for the inner layer (sublayer, buffer and log law in one),
//   y+ = u+ + exp(-kappa B) [exp(kappa u+) - 1 - kappa u+ - (kappa u+)^2 / 2 - (kappa u+)^3 / 6],
// solved for u+ by Newton's method; kappa 0.41, B 5.0.
inline double spalding_uplus(double yplus, double kappa = 0.41, double b = 5.0) {
  double u = std::min(yplus, std::log(1.0 + kappa * yplus) / kappa + b);
  const double e = std::exp(-kappa * b);
  for (int it = 0; it < 50; ++it) {
    const double k = kappa * u;
    const double f = u + e * (std::exp(k) - 1.0 - k - 0.5 * k * k - k * k * k / 6.0) - yplus;
    const double df = 1.0 + e * kappa * (std::exp(k) - 1.0 - k - 0.5 * k * k);
    u -= f / df;
  }
  return u;
}

}  // namespace aeroblocks::cfd::flat_plate
