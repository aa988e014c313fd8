// What an exported FMU exposes, as the exporter decided it: resources/interface.json inside the
// FMU, read back by the FMU's own library (fmi/fmu_slave.cc) to map value references onto the
// diagram. modelDescription.xml says the same to importers, in the standard's words.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace aeroblocks::fmi {

enum class Causality { kInput, kOutput, kParameter };
const char* causality_name(Causality c);

struct FmuVariable {
  std::string name;          // "u.y", "wing.q[2]", "V"
  unsigned value_reference = 0;
  Causality causality = Causality::kOutput;
  std::string block, port;   // inputs: the fmi.input block; outputs: the port; parameters: empty
  int index = 0;             // element of the port (0-based)
  double start = 0.0;        // inputs and parameters
  std::string unit;          // outputs, where the block declares one
};

struct FmuInterface {
  std::string model_name;
  std::string model_identifier;  // a C identifier: the binary's name
  std::string guid;
  std::string diagram;           // the diagram's file name inside resources/
  double start_time = 0.0, stop_time = 10.0, step_size = 0.0;  // the diagram's, a default experiment
  std::vector<FmuVariable> variables;  // value reference = position
};

void write_interface(const FmuInterface& fmu, const std::filesystem::path& path);
// InputError naming the file and member on anything malformed.
FmuInterface read_interface(const std::filesystem::path& path);

// 64-bit FNV-1a of a file's bytes as a GUID-shaped string "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}"
// (the diagram and its interface: a different diagram or choice of variables, a different guid).
std::string guid_of(const std::string& bytes);

}  // namespace aeroblocks::fmi
