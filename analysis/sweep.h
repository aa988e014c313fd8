// A parameter sweep: the diagram run at every combination of the axes' values, each point a
// CSV of its own, and a summary per point and recorded signal (final value, largest
// magnitude). The points run on the cores and, under mpirun, across machines (map_points);
// the summary is identical for any number of threads or processes.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "runtime/graph/diagram_spec.h"  // Override

namespace aeroblocks::analysis {

// One swept name and its values as text (as --set writes them).
struct SweepAxis {
  std::string name;
  std::vector<std::string> values;
};

// NAME=START:STOP:STEP (STOP included, k * STEP from START, never accumulated), NAME=A,B,C or
// NAME=VALUE; InputError naming `--set NAME` otherwise.
SweepAxis parse_sweep_axis(const std::string& text);

struct SweepPlan {
  std::filesystem::path file;
  std::vector<SweepAxis> axes;     // the Cartesian product, the last axis varying fastest
  std::vector<Override> common;    // applied at every point, before the axes
  std::filesystem::path directory; // where the point CSVs go (created); shared by all processes
};

struct SweepPointSummary {
  std::vector<std::string> values;  // one per axis
  std::string label;                // "V=105_rtol=1e-08"
  std::filesystem::path csv;
  bool ok = false;
  bool input_error = false;
  std::string error;
  double rows = 0;
  double seconds = 0;               // wall time of the run
  std::vector<bool> recorded;       // per signal: present in the result
  std::vector<double> final_value, max_abs;
};

struct SweepOutcome {
  std::vector<std::string> signals;  // the recorded columns, "t" excluded
  std::vector<SweepPointSummary> points;
  int threads = 1;
  int processes = 1;
};

struct SweepOptions {
  int threads = 0;  // 0: one per core
  std::function<void(std::size_t done, std::size_t total)> progress;
};

// Runs the sweep. Bad input shows before any point runs (the first point is compiled first:
// InputError); a point that fails is in its summary. Each point's CSV is written by the
// process that ran it.
SweepOutcome run_sweep(const SweepPlan& plan, const SweepOptions& options = {});

}  // namespace aeroblocks::analysis
