// The multi-objective design (NSGA-II, population 48 x 60 generations, seed 1, 2 threads) of
// the BACT analog and digital PI loops from diagrams/targets/bact_pareto_{analog,digital}.json,
// set-up included (docs/performance.md, docs/analysis.md).
#include <benchmark/benchmark.h>

#include <memory>

#include "analysis/design.h"
#include "tests/support/paths.h"

namespace {

using namespace aeroblocks;
using namespace aeroblocks::analysis;

void pareto_design(benchmark::State& state, const std::string& diagram, const std::string& objectives) {
  const std::string dir = std::string(::aeroblocks::testing::source_dir()) + "/diagrams/";
  std::size_t points = 0;
  for (auto _ : state) {
    LinearizeOptions lin;
    lin.about = OperatingPoint::kEquilibrium;
    const ParetoDesign design(std::make_shared<const DiagramSource>(DiagramSource::from_file(dir + diagram)),
                              read_objectives(dir + "targets/" + objectives), {}, lin);
    MoOptions o;
    o.population = 48;
    o.generations = 60;
    o.threads = 2;
    points = pareto_front(design, o).front.size();
    benchmark::DoNotOptimize(points);
  }
  state.counters["front_points"] = static_cast<double>(points);
}

void BM_ParetoDesignAnalog(benchmark::State& state) { pareto_design(state, "bact_analog_pi.json", "bact_pareto_analog.json"); }
void BM_ParetoDesignDigital(benchmark::State& state) { pareto_design(state, "bact_digital_pi.json", "bact_pareto_digital.json"); }
BENCHMARK(BM_ParetoDesignAnalog)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_ParetoDesignDigital)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
