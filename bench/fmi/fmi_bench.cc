// An exported FMU stepped at 200 Hz against the same diagram stepped in process (the brief's
// budget: at most 2 us per step over the diagram's own cost). Both step diagrams/fmi/
// plant.json (an fmi.input held at 200 Hz into a CVODE-integrated second-order plant) for 2 s,
// 400 steps, with the same input sequence; the FMU through its C API (fmi2SetReal, fmi2DoStep,
// fmi2GetReal per step), the diagram with a Simulator whose fmi.input is bound to a local value
// (one iteration is 400 steps: the CPU time per iteration / 400 is the cost of one 5 ms step;
// items_per_second counts steps).
// The whole-run pair (reference.json in process, import.json through fmi.cosim) is what a user
// of the import block sees.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "blocks/fmi/input.h"
#include "fmi/fmu_export.h"
#include "fmi/fmu_import.h"
#include "runtime/graph/compiler.h"
#include "runtime/sim/simulator.h"

namespace {

using namespace aeroblocks;
namespace fs = std::filesystem;

constexpr int kSteps = 400;
constexpr double kStep = 0.005;

const fs::path& folder() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("aeroblocks_fmi_bench_" + std::to_string(::getpid()));
    fs::create_directories(d);
    for (const char* f : {"plant.json", "reference.json", "import.json"})
      fs::copy_file(fs::path(FMI_TEST_DATA) / f, d / f, fs::copy_options::overwrite_existing);
    fmi::ExportOptions o;
    o.diagram = d / "plant.json";
    o.output = d / "plant.fmu";
    o.parameters = {"gain"};
    fmi::export_fmu(o);
    return d;
  }();
  return dir;
}

double input_at(int k) { return std::sin(2 * M_PI * 1.5 * k * kStep); }

// Setup (loading, compiling, instantiating) happens once; each iteration steps 400 more times
// from where the last one stopped, so the figures are steady stepping alone.
constexpr double kLongStop = 1e4;

void BM_DiagramStepsInProcess(benchmark::State& state) {
  auto diagram = compile_diagram(load_diagram(folder() / "plant.json", {{"time.stop", "10000"}}));
  double u = 0;
  for (auto& cb : diagram->blocks)
    if (auto* in = dynamic_cast<blocks::FmiInput*>(cb.block.get())) in->bind(&u);
  const int y = diagram->blocks[diagram->find_block("plant")].output_signal[0];
  Simulator sim(*diagram);
  sim.initialize();
  double sink = 0;
  long k = 0;
  for (auto _ : state) {
    for (int i = 0; i < kSteps; ++i, ++k) {
      u = input_at(k);
      sim.advance_to(static_cast<Tick>(std::llround((k + 1) * kStep / diagram->tick_seconds())));
      sink += sim.context().signals[y];
    }
  }
  sim.finish();
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * kSteps);
}

void BM_ExportedFmuDoSteps(benchmark::State& state) {
  fmi::LoadedFmu fmu(folder() / "plant.fmu", {});
  const auto& f = fmu.functions();
  const fmi2CallbackFunctions callbacks{nullptr, nullptr, nullptr, nullptr, nullptr};
  const std::string uri = fmu.resource_uri();
  const fmi2ValueReference u = 0, y = 1;
  fmi2Component c = f.Instantiate("bench", fmi2CoSimulation, fmu.description().guid.c_str(), uri.c_str(), &callbacks, 0, 0);
  f.SetupExperiment(c, fmi2False, 0, 0, fmi2True, kLongStop);
  f.EnterInitializationMode(c);
  f.ExitInitializationMode(c);
  double sink = 0;
  long k = 0;
  for (auto _ : state) {
    for (int i = 0; i < kSteps; ++i, ++k) {
      const double in = input_at(k);
      f.SetReal(c, &u, 1, &in);
      if (f.DoStep(c, k * kStep, kStep, fmi2True) != fmi2OK) state.SkipWithError("fmi2DoStep failed");
      double out;
      f.GetReal(c, &y, 1, &out);
      sink += out;
    }
  }
  f.Terminate(c);
  f.FreeInstance(c);
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * kSteps);
}

void BM_WholeRun(benchmark::State& state, const char* file) {
  const fs::path path = folder() / file;
  for (auto _ : state) {
    auto r = simulate_file(path);
    if (!r.ok) state.SkipWithError(r.error.c_str());
    benchmark::DoNotOptimize(r.data.data());
  }
  state.SetItemsProcessed(state.iterations() * kSteps);
}

BENCHMARK(BM_DiagramStepsInProcess)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ExportedFmuDoSteps)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_WholeRun, reference_in_process, "reference.json")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WholeRun, import_through_fmi_cosim, "import.json")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
