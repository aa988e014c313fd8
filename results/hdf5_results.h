// A run's results as an HDF5 file: the recorded signals with their units and the run's context
// (program, diagram and the hash of its bytes, overrides, solver, outcome), so that a file
// found later says what made it. Layout (docs/editor.md, "HDF5 results"):
//   /                 attributes program, diagram, diagram_fnv1a64, overrides (strings), solver,
//                     ok (int 0/1), error, rows (int), columns (strings, "t" first)
//   /signals/<name>   one 1-D float64 dataset per column, "t" first, attribute unit ("" none);
//                     a '/' in a name (not allowed in HDF5 link names) is written as '|'
// The C API of libhdf5: it is the library's primary, complete interface (the C++ wrapper is a
// separate Debian library that covers less and throws its own exception types).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "runtime/sim/simulator.h"

namespace aeroblocks::results {

struct RunContext {
  std::string program;         // "aeroblocks 0.1"
  std::string diagram;         // as given on the command line
  std::string diagram_hash;    // FNV-1a 64 of its bytes, 16 hex digits
  std::vector<std::string> overrides;  // NAME=VALUE as given
};

// Replaces `path` (written beside it, renamed over it). RunError when it cannot be written.
void write_hdf5(const SimulationResult& result, const RunContext& context, const std::filesystem::path& path);

// Reads a file written by write_hdf5 (tests and tools). InputError naming the file and the
// object on anything else.
SimulationResult read_hdf5(const std::filesystem::path& path, RunContext* context = nullptr);

}  // namespace aeroblocks::results
