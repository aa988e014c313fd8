// run, validate, blocks: the commands that load and execute diagrams.
#include <filesystem>
#include <iostream>
#include <memory>

#include "editor-cli/commands.h"
#include "editor-cli/describe.h"
#include "editor-cli/plot_output.h"
#include "editor-cli/progress.h"
#include "editor-cli/run_metadata.h"
#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"
#include "runtime/graph/compiler.h"
#include "runtime/sim/simulator.h"
#ifdef AEROBLOCKS_HAVE_HDF5
#include "results/hdf5_results.h"
#endif


namespace aeroblocks::cli {

namespace fs = std::filesystem;

namespace {

struct RunOptions {
  std::string diagram;
  std::vector<std::string> sets;
  std::string out;
  double stop = 0.0;
  bool stop_given = false;
  std::string plot;   // explicit --plot: a failure to plot fails the run
  bool no_plot = false;
  bool quiet = false;
};

std::vector<Override> overrides_of(const std::vector<std::string>& sets, double stop, bool stop_given) {
  std::vector<Override> out;
  for (const auto& s : sets) out.push_back(parse_override(s));
  if (stop_given) out.push_back({"time.stop", std::to_string(stop)});
  return out;
}

void run_diagram(const RunOptions& o) {
  if (!o.plot.empty()) plot::check_output_format(o.plot, "--plot");  // before, not after, the run
  auto diagram = compile_diagram(load_diagram(o.diagram, overrides_of(o.sets, o.stop, o.stop_given)));
  for (const auto& w : diagram->warnings)
    if (!o.quiet) std::cerr << "warning: " << w << "\n";
  const fs::path out = o.out.empty() ? fs::path("out") / (fs::path(o.diagram).stem().string() + ".csv") : fs::path(o.out);
#ifndef AEROBLOCKS_HAVE_HDF5
  if (out.extension() == ".h5")
    throw InputError(ErrorLocation{"", "", "--out"}, "this aeroblocks was built without HDF5 (Debian libhdf5-dev): write a .csv");
#endif
  if (out.has_parent_path()) fs::create_directories(out.parent_path());

  ProgressBar bar("run " + fs::path(o.diagram).filename().string());
  const auto started = std::chrono::steady_clock::now();
  SimulationOptions options;
  options.progress = [&](double t, double stop) {
    const double span = stop - diagram->spec.time.start;
    bar.update(span > 0 ? (t - diagram->spec.time.start) / span : 1.0, simulation_progress_text(t, stop, started));
  };
  Simulator sim(*diagram, options);
  SimulationResult result = sim.run();
  bar.done();
  std::vector<std::string> given = o.sets;
  if (o.stop_given) given.push_back("time.stop=" + std::to_string(o.stop));
  if (out.extension() == ".h5") {
    // HDF5 (results/hdf5_results.h): the signals, units and the run's context in one file.
#ifdef AEROBLOCKS_HAVE_HDF5
    results::write_hdf5(result, {kVersion, o.diagram, file_hash(o.diagram), given}, out);
#endif
  } else {
    write_csv(result, out);
    write_run_metadata(out, o.diagram, given, result);
  }
  const auto& s = result.stats;
  if (!o.quiet) {
    std::cout << "wrote " << out.string() << " (" << result.rows() << " rows, " << result.columns.size() - 1
              << " signals)\n";
    std::cout << "simulated " << diagram->spec.time.start << " .. " << sim.time() << " s in " << s.wall_seconds
              << " s: " << s.method << ", " << s.solver_steps << " steps, " << s.rhs_evaluations
              << " right-hand sides, " << s.sample_hits << " sample hits ("
              << s.critical_hits << " restarts), " << s.events << " zero crossings\n";
    if (s.coupling == "strong" && s.coupling_intervals > 0)
      std::cout << "coupling strong: " << s.coupling_intervals << " exchange intervals, " << s.coupling_iterations
                << " iterations (" << significant(double(s.coupling_iterations) / s.coupling_intervals, 3)
                << " per interval, at most " << s.coupling_max_iterations << "), final relative residual at most "
                << significant(s.coupling_max_residual, 3) << "\n";
    else if (s.coupling != "staggered")
      std::cout << "coupling " << s.coupling << "\n";
  }
  // Results come out as a CSV and a plot: by default the plot goes beside the CSV. A failed
  // run still gets the plot of what it recorded, and reports its own error below.
  if (!o.plot.empty() || !o.no_plot) {
    const fs::path png = !o.plot.empty() ? fs::path(o.plot) : fs::path(out).replace_extension(".png");
    write_plot([&] { return plot::figure_from_result(result, diagram->spec.name); }, png,
               !o.plot.empty() && result.ok, o.quiet);
  }
  if (!result.ok) throw RunError(result.error + " (the " + std::to_string(result.rows()) + " rows recorded so far are in " + out.string() + ")");
}

}  // namespace

void add_run_commands(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "run a diagram and write its recorded signals to CSV");
  run->add_option("diagram", options->diagram, "diagram JSON file")->required()->check(CLI::ExistingFile);
  run->add_option("--set", options->sets, "NAME=VALUE: a diagram parameter, BLOCK.PARAM, time.stop, solver.rtol ...");
  run->add_option("--out", options->out, "CSV file (default out/<diagram>.csv), or an HDF5 file NAME.h5 with the run's context inside");
  run->add_option("--stop", options->stop, "stop time in seconds (overrides time.stop)")
      ->each([options](const std::string&) { options->stop_given = true; });
  auto* plot_option = run->add_option("--plot", options->plot,
                                      "plot the recorded signals to this PNG or SVG file (default: beside the CSV, as .png)");
  run->add_flag("--no-plot", options->no_plot, "write the CSV only")->excludes(plot_option);
  run->add_flag("--quiet", options->quiet, "print nothing but errors");
  run->callback([options] { run_diagram(*options); });

  auto validate_file = std::make_shared<std::string>();
  auto validate_sets = std::make_shared<std::vector<std::string>>();
  auto* validate = app.add_subcommand("validate", "check and compile a diagram without running it");
  validate->add_option("diagram", *validate_file, "diagram JSON file")->required()->check(CLI::ExistingFile);
  validate->add_option("--set", *validate_sets, "NAME=VALUE overrides, as for run");
  validate->callback([validate_file, validate_sets] {
    auto d = compile_diagram(load_diagram(*validate_file, overrides_of(*validate_sets, 0, false)));
    for (const auto& w : d->warnings) std::cerr << "warning: " << w << "\n";
    std::cout << *validate_file << ": ok (" << d->blocks.size() << " blocks, " << d->nx << " continuous states, "
              << d->nxd << " discrete states, " << d->rates.size() << " sample rates, " << d->nzc
              << " zero-crossing surfaces)\n";
  });

  auto* blocks = app.add_subcommand("blocks", "list the block types with their ports and parameters");
  blocks->callback([] { std::cout << block_list_text(); });
}

}  // namespace aeroblocks::cli
