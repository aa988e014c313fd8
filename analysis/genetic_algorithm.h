// The genetic algorithm behind `aeroblocks design`, with nothing of pagmo2 in its interface:
// it lives in the optional module aeroblocks_pagmo_ga (analysis/pagmo_ga/, runtime/core/module.h),
// opened on first use, so that commands other than `design` never load pagmo.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace aeroblocks::analysis {

struct GaOptions {
  unsigned seed = 1;
  int generations = 100;
  int population = 64;         // in total, shared among the islands
  int islands = 2;
  int threads = 0;             // 0: the available cores (never changes the result)
  int migration_interval = 10; // generations between migrations
  std::function<void(int generation, double best_j)> progress;
};

// Minimize fitness(x) over the box |x_i| <= bound, i < dimension. fitness must be thread safe
// (the islands evolve in parallel).
struct GaProblem {
  int dimension = 0;
  double bound = 1.0;
  std::function<double(const std::vector<double>& x)> fitness;
};

struct GaOutcome {
  std::vector<double> best_x;
  double best_f = 0.0;
  long evaluations = 0;
  std::vector<double> best_by_generation;
  std::string error;  // set by the module instead of throwing across dlopen
};

// Multi-objective: minimize every component of objectives(x) over the box lower <= x <= upper
// with NSGA-II (pagmo::nsga2). pagmo's nsga2 refuses constrained problems, so constraints are
// the caller's: it adds their violation to every objective (design.cc). objectives must be
// thread safe (a batch of a generation is evaluated on `threads` threads).
struct MoProblem {
  std::vector<double> lower, upper;
  int num_objectives = 2;
  std::function<std::vector<double>(const std::vector<double>& x)> objectives;
  // Optional: the objectives of `count` points at once (xs and the result row-major). When set,
  // a generation's batch goes here instead of the module's threads: design.cc hands it to
  // map_points, so that under mpirun the processes share each generation (every process runs
  // the same seeded NSGA-II and so asks for the same batches in the same order).
  std::function<std::vector<double>(const std::vector<double>& xs, int count)> batch;
};

struct MoOptions {
  unsigned seed = 1;
  int generations = 60;
  int population = 48;  // a multiple of 4 (NSGA-II's tournament), at least 8
  int threads = 0;      // 0: the available cores (never changes the result)
  std::function<void(int generation)> progress;
};

struct MoOutcome {
  std::vector<std::vector<double>> x, f;  // the final population, in pagmo's order
  long evaluations = 0;
  std::string error;  // set by the module instead of throwing across dlopen
};

// True when the module can be opened; otherwise the reason in why_not.
bool genetic_algorithm_available(std::string* why_not = nullptr);
// Runs the islands' GA (the options must be valid: the caller checks them). Throws InputError
// when the module is missing, RunError when the run fails.
GaOutcome run_genetic_algorithm(const GaProblem& problem, const GaOptions& options);

// Runs NSGA-II (options valid: the caller checks them); errors as run_genetic_algorithm.
MoOutcome run_nsga2(const MoProblem& problem, const MoOptions& options);

// The module's entry point, extern "C" so that dlsym finds it by name.
using GaEntryPoint = void (*)(const GaProblem* problem, const GaOptions* options, GaOutcome* outcome);
inline constexpr const char* kGaModule = "aeroblocks_pagmo_ga";
inline constexpr const char* kGaEntryPoint = "aeroblocks_run_genetic_algorithm";
using MoEntryPoint = void (*)(const MoProblem* problem, const MoOptions* options, MoOutcome* outcome);
inline constexpr const char* kMoEntryPoint = "aeroblocks_run_nsga2";

}  // namespace aeroblocks::analysis
