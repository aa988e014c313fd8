#include "analysis/process_group.h"

#include <cstdlib>
#include <mutex>

#include "runtime/core/errors.h"
#include "runtime/core/module.h"

namespace aeroblocks::analysis {

namespace {

constexpr const char* kMpiModule = "aeroblocks_mpi";

// The module's entry points (analysis/mpi/mpi_module.cc); each returns false with the reason.
using StartFunction = bool (*)(int* rank, int* size, std::string* error);
using GatherFunction = bool (*)(const std::string* mine, std::vector<std::string>* all, std::string* error);

GatherFunction g_gather = nullptr;

int env_count(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return 0;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return (*end == '\0' && n > 0 && n < 1'000'000) ? static_cast<int>(n) : 0;
}

}  // namespace

int launched_processes() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const int n = env_count(name)) return n;
  return 1;
}

const ProcessGroup& process_group() {
  static ProcessGroup group;
  static std::once_flag started;
  std::call_once(started, [] {
    if (launched_processes() <= 1) return;
    std::string why;
    auto start = reinterpret_cast<StartFunction>(find_module_symbol(kMpiModule, "aeroblocks_mpi_start", &why));
    g_gather = reinterpret_cast<GatherFunction>(find_module_symbol(kMpiModule, "aeroblocks_mpi_gather_to_all", &why));
    if (!start || !g_gather)
      throw InputError(ErrorLocation{"", "", "mpirun"},
                       "started by mpirun with " + std::to_string(launched_processes()) +
                           " processes, but this aeroblocks has no MPI module (" + why +
                           "): install libopenmpi-dev (scripts/deps.txt) and rebuild, or run without mpirun");
    std::string error;
    if (!start(&group.rank, &group.size, &error)) throw RunError("MPI did not start: " + error);
  });
  return group;
}

std::vector<std::string> gather_to_all(const std::string& mine) {
  if (process_group().size <= 1) return {mine};
  std::vector<std::string> all;
  std::string error;
  if (!g_gather(&mine, &all, &error)) throw RunError("MPI gather failed: " + error);
  return all;
}

}  // namespace aeroblocks::analysis
