// Ready-made runs of the solver: a steady case and a forced pitching case (used by the
// `aeroblocks cfd` commands, the validation tests and docs/cfd.md).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cfd/euler_solver.h"

namespace aeroblocks::cfd {

struct SteadyCaseResult {
  Coefficients coef;
  SteadyResult run;
  int cells = 0;
  double seconds = 0.0;
};

// Forced pitch: alpha(t) = alpha_mean + amplitude sin(omega t), reduced frequency
// k = omega c / (2 V), about (pivot, 0); C_M about the pivot.
struct PitchCaseSpec {
  double mach = 0.755;
  double alpha_mean_deg = 0.016;
  double amplitude_deg = 2.51;
  double reduced_frequency = 0.0814;
  double pivot = 0.25;
  int steps_per_cycle = 64;
  int cycles = 4;
  StepOptions step;
  SteadyOptions steady;
};

struct PitchSample {
  double t = 0.0;          // non-dimensional time (chords per free-stream speed of sound)
  double cycle = 0.0;      // t / period
  double alpha_deg = 0.0;
  double cl = 0.0, cm = 0.0;
  int subiterations = 0;
  double residual_drop = 0.0;
};

struct PitchCaseResult {
  SteadyCaseResult initial;
  std::vector<PitchSample> samples;  // the initial steady state first, then every step
  std::vector<SurfacePoint> surface;  // of the last state (C_p, C_f, y+)
  double seconds = 0.0;
};

// The flow conditions' alpha is replaced by alpha_mean_deg; the solver's pivot and moment
// reference are set to spec.pivot. progress(step, steps, sample) after each step if given.
PitchCaseResult run_pitch_case(const OGrid& grid, double gamma, const PitchCaseSpec& spec, SolverOptions options,
                               const std::function<void(int, int, const PitchSample&)>& progress = {});
// The same with every flow condition (model, Reynolds number ...); its mach and alpha_deg are
// replaced by spec.mach and spec.alpha_mean_deg.
PitchCaseResult run_pitch_case(const OGrid& grid, FlowConditions flow, const PitchCaseSpec& spec, SolverOptions options,
                               const std::function<void(int, int, const PitchSample&)>& progress = {});

// Continuation in incidence (`cfd steady --alpha-from`): converge at the solver's free-stream
// incidence, then pitch the grid towards alpha_deg in equal steps of at most max_step_deg, each
// converged from the one before (a start at high incidence can stall where the continued
// solution stays attached, docs/rans.md). The coefficients are in wind axes, the surface in the
// body frame, as for a free stream at alpha_deg. after_step(k, alpha, result) follows each
// solve, k = 0 being the first, at the start incidence. The flap is held at delta_rad
// (trailing edge down) throughout.
inline constexpr double kContinuationStepDeg = 2.5;
struct ContinuationResult {
  SteadyResult last;  // at alpha_deg
  int cycles = 0;     // over every solve
  int steps = 0;      // pitch steps after the first solve (0: alpha_deg is the start)
};
ContinuationResult solve_steady_continued(
    EulerSolver& solver, const SteadyOptions& opts, double alpha_deg, double max_step_deg = kContinuationStepDeg,
    const std::function<void(int, double, const SteadyResult&)>& after_step = {}, double delta_rad = 0.0);

// Upper- and lower-surface shock positions: where C_p rises through the sonic value C_p*
// going aft (x/c > 0.1). Empty when there is none.
struct ShockPositions {
  std::vector<double> upper, lower;
};
double critical_cp(double mach, double gamma);
// The solver's surface (EulerSolver::surface_cp) in its order, from the trailing edge over the
// upper side to the leading edge, the point of least x, and back along the lower side: split
// there, not by the sign of y, which an aft-cambered lower surface (RAE 2822) crosses. The
// leading-edge point is on both sides; each side keeps the surface's order.
struct SurfaceSides {
  std::vector<SurfacePoint> upper, lower;
};
SurfaceSides split_at_leading_edge(const std::vector<SurfacePoint>& surface);
// Shocks on the solver's surface, its sides split at the leading edge.
ShockPositions find_shocks(const std::vector<SurfacePoint>& surface, double mach, double gamma);
// The same for sides given apart (measured data), each in any order.
ShockPositions find_shocks(std::vector<SurfacePoint> upper, std::vector<SurfacePoint> lower, double mach, double gamma);

}  // namespace aeroblocks::cfd
