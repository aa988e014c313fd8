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

// True when the module can be opened; otherwise the reason in why_not.
bool genetic_algorithm_available(std::string* why_not = nullptr);
// Runs the islands' GA (the options must be valid: the caller checks them). Throws InputError
// when the module is missing, RunError when the run fails.
GaOutcome run_genetic_algorithm(const GaProblem& problem, const GaOptions& options);

// The module's entry point, extern "C" so that dlsym finds it by name.
using GaEntryPoint = void (*)(const GaProblem* problem, const GaOptions* options, GaOutcome* outcome);
inline constexpr const char* kGaModule = "aeroblocks_pagmo_ga";
inline constexpr const char* kGaEntryPoint = "aeroblocks_run_genetic_algorithm";

}  // namespace aeroblocks::analysis
