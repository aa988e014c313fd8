// `aeroblocks export-fmu`: a diagram as an FMI 2.0 co-simulation FMU (docs/fmi.md).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "editor-cli/commands.h"
#include "runtime/core/errors.h"
#ifdef AEROBLOCKS_HAVE_FMI
#include "fmi/fmu_export.h"
#endif

namespace aeroblocks::cli {

void add_fmi_commands(CLI::App& app) {
  struct Options {
    std::string diagram, output;
    std::vector<std::string> inputs, outputs, parameters;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("export-fmu", "Write a diagram as an FMI 2.0 co-simulation FMU (docs/fmi.md)");
  cmd->add_option("diagram", options->diagram, "the diagram (JSON)")->required();
  cmd->add_option("-o,--output-file", options->output, "the .fmu to write")->required();
  cmd->add_option("--input", options->inputs,
                  "BLOCK.y of an fmi.input block that becomes an FMU input (repeatable; default: every fmi.input block)");
  cmd->add_option("--output", options->outputs,
                  "BLOCK.PORT that becomes FMU outputs, one per element (repeatable; default: the recorded signals)");
  cmd->add_option("--param", options->parameters, "a diagram parameter that becomes an FMU parameter (repeatable)");
  cmd->callback([options] {
#ifdef AEROBLOCKS_HAVE_FMI
    fmi::ExportOptions o;
    o.diagram = options->diagram;
    o.output = options->output;
    o.inputs = options->inputs;
    o.outputs = options->outputs;
    o.parameters = options->parameters;
    const auto s = fmi::export_fmu(o);
    std::cout << "wrote " << options->output << ": FMI 2.0 co-simulation, modelIdentifier " << s.model_identifier
              << ", guid " << s.guid << ", " << s.inputs << " inputs, " << s.outputs << " outputs, " << s.parameters
              << " parameters\n";
#else
    throw InputError("this aeroblocks was built without FMI support (libzip and pugixml: Debian libzip-dev libpugixml-dev)");
#endif
  });
}

}  // namespace aeroblocks::cli
