// Cost of the Euler solver per cell and pseudo-time iteration, on one core (threads = 1).
// The figure of merit is the time per cell per iteration (us_per_cell_iteration).
#include <benchmark/benchmark.h>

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
