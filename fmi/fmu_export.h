// `aeroblocks export-fmu`: writes a diagram as an FMI 2.0 co-simulation FMU (docs/fmi.md):
// modelDescription.xml, binaries/linux64/<modelIdentifier>.so (the runtime and every block,
// fmi/fmu_slave.cc, exporting only the fmi2* functions) and resources/ (the diagram, the data
// files beside it that it names, interface.json mapping value references onto the diagram).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace aeroblocks::fmi {

struct ExportOptions {
  std::filesystem::path diagram;
  std::filesystem::path output;          // the .fmu
  std::vector<std::string> inputs;       // BLOCK.PORT of fmi.input blocks; empty: every one
  std::vector<std::string> outputs;      // BLOCK.PORT; empty: the diagram's recorded signals
  std::vector<std::string> parameters;   // diagram parameters
  std::filesystem::path slave_library;   // empty: the one built with aeroblocks
};

struct ExportSummary {
  std::string model_identifier, guid;
  int inputs = 0, outputs = 0, parameters = 0;
};

// InputError (exit 2) naming the diagram, block and option on a bad choice; the output is
// written atomically (nothing is left behind on failure).
ExportSummary export_fmu(const ExportOptions& options);

// The FMU library built with aeroblocks (build/fmi/libaeroblocks_fmu.so).
std::filesystem::path builtin_slave_library();

}  // namespace aeroblocks::fmi
