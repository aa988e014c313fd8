#include "analysis/genetic_algorithm.h"

#include "runtime/core/errors.h"
#include "runtime/core/module.h"

namespace aeroblocks::analysis {

namespace {

GaEntryPoint entry_point(std::string* why_not) {
  return reinterpret_cast<GaEntryPoint>(find_module_symbol(kGaModule, kGaEntryPoint, why_not));
}

}  // namespace

bool genetic_algorithm_available(std::string* why_not) { return entry_point(why_not) != nullptr; }

GaOutcome run_genetic_algorithm(const GaProblem& problem, const GaOptions& options) {
  std::string why_not;
  const GaEntryPoint run = entry_point(&why_not);
  if (run == nullptr) {
    throw InputError("the design needs the genetic-algorithm module, built only with pagmo2 (Debian "
                     "libpagmo-dev; ./scripts/setup installs it): " + why_not);
  }
  GaOutcome outcome;
  run(&problem, &options, &outcome);
  if (!outcome.error.empty()) throw RunError("genetic algorithm: " + outcome.error);
  return outcome;
}

MoOutcome run_nsga2(const MoProblem& problem, const MoOptions& options) {
  std::string why_not;
  const auto run = reinterpret_cast<MoEntryPoint>(find_module_symbol(kGaModule, kMoEntryPoint, &why_not));
  if (run == nullptr) {
    throw InputError("the design needs the genetic-algorithm module, built only with pagmo2 (Debian "
                     "libpagmo-dev; ./scripts/setup installs it): " + why_not);
  }
  MoOutcome outcome;
  run(&problem, &options, &outcome);
  if (!outcome.error.empty()) throw RunError("NSGA-II: " + outcome.error);
  return outcome;
}

}  // namespace aeroblocks::analysis
