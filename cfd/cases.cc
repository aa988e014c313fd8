#include "cfd/cases.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace aeroblocks::cfd {
namespace {
constexpr double kPi = 3.14159265358979323846;
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

PitchCaseResult run_pitch_case(const OGrid& grid, double gamma, const PitchCaseSpec& spec, SolverOptions options,
                               const std::function<void(int, int, const PitchSample&)>& progress) {
  FlowConditions flow;
  flow.gamma = gamma;
  return run_pitch_case(grid, flow, spec, options, progress);
}

PitchCaseResult run_pitch_case(const OGrid& grid, FlowConditions flow, const PitchCaseSpec& spec, SolverOptions options,
                               const std::function<void(int, int, const PitchSample&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  options.x_pivot = spec.pivot;
  options.x_moment = spec.pivot;
  flow.mach = spec.mach;
  flow.alpha_deg = spec.alpha_mean_deg;
  EulerSolver solver(grid, flow, options);
  PitchCaseResult result;
  result.initial.run = solver.solve_steady(spec.steady);
  result.initial.coef = solver.coefficients();
  result.initial.cells = solver.num_cells();
  result.initial.seconds = seconds_since(t0);

  const double omega = 2.0 * spec.reduced_frequency * spec.mach;  // V = M, c = 1
  const double amp = spec.amplitude_deg * kPi / 180.0;
  const double period = 2.0 * kPi / omega;
  const double dt = period / spec.steps_per_cycle;
  const int steps = spec.steps_per_cycle * spec.cycles;
  result.samples.reserve(steps + 1);
  result.samples.push_back({0.0, 0.0, spec.alpha_mean_deg, solver.coefficients().cl, solver.coefficients().cm, 0, 0.0});
  for (int n = 1; n <= steps; ++n) {
    const double t = n * dt;
    Motion m;
    m.theta = amp * std::sin(omega * t);
    m.thetadot = amp * omega * std::cos(omega * t);
    const StepResult r = solver.advance(dt, m, spec.step);
    const auto& c = solver.coefficients();
    PitchSample s{t, t / period, spec.alpha_mean_deg + m.theta * 180.0 / kPi, c.cl, c.cm, r.subiterations, r.residual_drop};
    result.samples.push_back(s);
    if (progress) progress(n, steps, s);
  }
  result.surface = solver.surface_cp();
  result.seconds = seconds_since(t0);
  return result;
}

double critical_cp(double mach, double gamma) {
  const double m2 = mach * mach;
  return 2.0 / (gamma * m2) * (std::pow((2.0 + (gamma - 1.0) * m2) / (gamma + 1.0), gamma / (gamma - 1.0)) - 1.0);
}

ContinuationResult solve_steady_continued(EulerSolver& solver, const SteadyOptions& opts, double alpha_deg,
                                          double max_step_deg,
                                          const std::function<void(int, double, const SteadyResult&)>& after_step,
                                          double delta_rad) {
  const double alpha0 = solver.flow().alpha_deg;
  ContinuationResult out;
  out.steps = static_cast<int>(std::ceil(std::abs(alpha_deg - alpha0) / max_step_deg - 1e-9));
  for (int k = 0; k <= out.steps; ++k) {
    const double a = out.steps ? alpha0 + (alpha_deg - alpha0) * k / out.steps : alpha0;
    Motion m;
    m.theta = (a - alpha0) * kPi / 180.0;
    m.delta = delta_rad;
    out.last = solver.solve_steady(opts, m);
    out.cycles += out.last.iterations;
    if (after_step) after_step(k, a, out.last);
  }
  return out;
}

namespace {

// Where C_p rises through C_p* going aft along one side.
std::vector<double> sonic_recompressions(std::vector<SurfacePoint> side, double cps) {
  std::sort(side.begin(), side.end(), [](const SurfacePoint& a, const SurfacePoint& b) { return a.x < b.x; });
  std::vector<double> xs;
  for (std::size_t k = 1; k < side.size(); ++k) {
    const auto& a = side[k - 1];
    const auto& b = side[k];
    if (a.x > 0.1 && a.cp < cps && b.cp >= cps) xs.push_back(a.x + (cps - a.cp) / (b.cp - a.cp) * (b.x - a.x));
  }
  return xs;
}

}  // namespace

ShockPositions find_shocks(std::vector<SurfacePoint> upper, std::vector<SurfacePoint> lower, double mach,
                           double gamma) {
  const double cps = critical_cp(mach, gamma);
  return {sonic_recompressions(std::move(upper), cps), sonic_recompressions(std::move(lower), cps)};
}

SurfaceSides split_at_leading_edge(const std::vector<SurfacePoint>& surface) {
  if (surface.empty()) return {};
  const auto le = std::min_element(surface.begin(), surface.end(),
                                   [](const SurfacePoint& a, const SurfacePoint& b) { return a.x < b.x; });
  return {std::vector<SurfacePoint>(surface.begin(), le + 1), std::vector<SurfacePoint>(le, surface.end())};
}

ShockPositions find_shocks(const std::vector<SurfacePoint>& surface, double mach, double gamma) {
  SurfaceSides sides = split_at_leading_edge(surface);
  return find_shocks(std::move(sides.upper), std::move(sides.lower), mach, gamma);
}

}  // namespace aeroblocks::cfd
