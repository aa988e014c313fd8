// Cost of the Euler solver per cell and pseudo-time iteration, on one core (threads = 1).
// The figure of merit is the time per cell per iteration (us_per_cell_iteration). The
// RANS (SA) benchmarks also report the solver's heap per cell (bytes_per_cell).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cmath>
#include <memory>

#include "cfd/euler_solver.h"

namespace aeroblocks::cfd {
namespace {

std::unique_ptr<EulerSolver> make_solver(int ni, int nj, int levels) {
  GridSpec spec;
  spec.ni = ni;
  spec.nj = nj;
  SolverOptions opt;
  opt.threads = 1;
  opt.multigrid_levels = levels;
  auto s = std::make_unique<EulerSolver>(make_ogrid(Airfoil::naca4("naca0012"), spec), FlowConditions{0.8, 1.25, 1.4}, opt);
  SteadyOptions so;
  so.max_iterations = 100;  // a developed transonic flow (shocks present, limiters active)
  s->solve_steady(so);
  return s;
}

void report(benchmark::State& state, int cells) {
  state.counters["us_per_cell_iteration"] = benchmark::Counter(
      static_cast<double>(cells) * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["cells"] = cells;
}

// One pseudo-time iteration: flux evaluation (Roe + MUSCL + boundaries) and one LU-SGS
// forward/backward sweep with the update, single grid.
void BM_LusgsIteration(benchmark::State& state) {
  auto s = make_solver(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 1);
  for (auto _ : state) benchmark::DoNotOptimize(s->steady_cycle(200.0));
  report(state, s->num_cells());
}
BENCHMARK(BM_LusgsIteration)->Args({160, 64})->Args({320, 128})->Unit(benchmark::kMillisecond);

// One FAS multigrid V cycle (4 levels): two fine flux evaluations, one fine LU-SGS, coarse work.
void BM_MultigridCycle(benchmark::State& state) {
  auto s = make_solver(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 4);
  for (auto _ : state) benchmark::DoNotOptimize(s->steady_cycle(200.0));
  report(state, s->num_cells());
}
BENCHMARK(BM_MultigridCycle)->Args({160, 64})->Unit(benchmark::kMillisecond);

// RANS with SA (TMR's NACA 0012 case, M 0.15, Re 6e6, wall spacing 2e-6 chords): heap
// bytes held by the solver per cell, from glibc's allocation counters around construction.
std::unique_ptr<EulerSolver> make_rans_solver(int ni, int nj, int levels, double* bytes_per_cell,
                                              bool low_mach_options = false) {
  GridSpec spec;
  spec.ni = ni;
  spec.nj = nj;
  spec.wall_spacing = 2e-6;
  OGrid grid = make_ogrid(Airfoil::naca4("naca0012"), spec);
  SolverOptions opt;
  opt.threads = 1;
  opt.multigrid_levels = levels;
  opt.low_mach_roe = low_mach_options;  // docs/rans.md: TMR's NACA 0012 needs both
  opt.limiter = !low_mach_options;
  FlowConditions flow{0.15, 0.0, 1.4};
  flow.model = FlowModel::rans_sa;
  flow.reynolds = 6e6;
  const std::size_t before = mallinfo2().uordblks;
  auto s = std::make_unique<EulerSolver>(grid, flow, opt);
  *bytes_per_cell = static_cast<double>(mallinfo2().uordblks - before) / s->num_cells();
  SteadyOptions so;
  so.max_iterations = 100;  // a developing boundary layer and wake
  s->solve_steady(so);
  return s;
}

// One loosely coupled RANS iteration, single grid: mean-flow fluxes (inviscid and viscous),
// LU-SGS, and one scalar LU-SGS sweep of the SA equation.
void BM_RansLusgsIteration(benchmark::State& state) {
  double bytes = 0.0;
  auto s = make_rans_solver(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 1, &bytes);
  for (auto _ : state) benchmark::DoNotOptimize(s->steady_cycle(200.0));
  report(state, s->num_cells());
  state.counters["bytes_per_cell"] = bytes;
}
BENCHMARK(BM_RansLusgsIteration)->Args({160, 64})->Args({320, 128})->Unit(benchmark::kMillisecond);

// The same with the low-Mach options (LM-Roe, unlimited MUSCL).
void BM_RansLusgsIterationLowMachOptions(benchmark::State& state) {
  double bytes = 0.0;
  auto s = make_rans_solver(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 1, &bytes, true);
  for (auto _ : state) benchmark::DoNotOptimize(s->steady_cycle(200.0));
  report(state, s->num_cells());
}
BENCHMARK(BM_RansLusgsIterationLowMachOptions)->Args({160, 64})->Unit(benchmark::kMillisecond);

// One RANS multigrid V cycle (4 levels; SA on the fine level, mu_t frozen on the coarse ones).
void BM_RansMultigridCycle(benchmark::State& state) {
  double bytes = 0.0;
  auto s = make_rans_solver(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 4, &bytes);
  for (auto _ : state) benchmark::DoNotOptimize(s->steady_cycle(200.0));
  report(state, s->num_cells());
  state.counters["bytes_per_cell"] = bytes;
}
BENCHMARK(BM_RansMultigridCycle)->Args({160, 64})->Unit(benchmark::kMillisecond);

// One RANS physical step of one multigrid cycle (4 levels), the flap (a moved surface) held
// (range 0) or moving (range 1): the difference is what the deforming grid costs per step
// (nodes, metrics and viscous geometry on every level, swept areas, the wall distance).
void BM_RansStepFlapMoving(benchmark::State& state) {
  double bytes = 0.0;
  auto s = make_rans_solver(160, 64, 4, &bytes);
  StepOptions st;
  st.max_subiterations = 1;
  int n = 0;
  for (auto _ : state) {
    Motion m;
    if (state.range(0)) m.delta = 0.02 * std::sin(0.3 * ++n);
    benchmark::DoNotOptimize(s->advance(0.05, m, st));
  }
  report(state, s->num_cells());
}
BENCHMARK(BM_RansStepFlapMoving)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The Euler heap per cell, for comparison.
void BM_EulerMemory(benchmark::State& state) {
  GridSpec spec;
  spec.ni = 160;
  spec.nj = 64;
  OGrid grid = make_ogrid(Airfoil::naca4("naca0012"), spec);
  SolverOptions opt;
  opt.threads = 1;
  opt.multigrid_levels = 4;
  double bytes = 0.0;
  for (auto _ : state) {
    const std::size_t before = mallinfo2().uordblks;
    EulerSolver s(grid, FlowConditions{0.8, 1.25, 1.4}, opt);
    bytes = static_cast<double>(mallinfo2().uordblks - before) / s.num_cells();
  }
  state.counters["bytes_per_cell"] = bytes;
}
BENCHMARK(BM_EulerMemory)->Iterations(1)->Unit(benchmark::kMillisecond);

// The flux evaluation alone (residual).
void BM_Residual(benchmark::State& state) {
  auto s = make_solver(160, 64, 1);
  for (auto _ : state) benchmark::DoNotOptimize(s->residual_norm());
  report(state, s->num_cells());
}
BENCHMARK(BM_Residual)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aeroblocks::cfd

BENCHMARK_MAIN();
