// Loading an FMI 2.0 co-simulation FMU: unzip to a private temporary folder, read
// modelDescription.xml (pugixml), dlopen binaries/linux64/<modelIdentifier>.so and find every
// function the standard requires of a co-simulation FMU. Used by the fmi.cosim block, its
// tests and the benchmark. Every refusal is an InputError at `where` (the diagram file, the
// block, the field "fmu") whose message names the part of the FMU at fault.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fmi/fmi2_api.h"
#include "runtime/core/errors.h"

namespace aeroblocks::fmi {

struct ModelVariable {
  std::string name;
  unsigned value_reference = 0;
  std::string causality = "local";  // the standard's default
  std::string variability = "continuous";
  bool is_real = false;
  std::optional<double> start;
};

struct ModelDescription {
  std::string fmi_version, model_name, guid, model_identifier;
  std::optional<double> default_step;
  std::vector<ModelVariable> variables;
  const ModelVariable* find(const std::string& name) const;
};

// Refuses (InputError at `where`) bad XML, another fmiVersion, no CoSimulation element (a
// Model Exchange FMU), a missing guid or modelIdentifier, variables without name or value
// reference.
ModelDescription parse_model_description(const std::string& xml, const ErrorLocation& where);

// The functions a co-simulation FMU must export (FMI 2.0, sections 2.1 and 4.2).
struct Fmi2Functions {
  fmi2GetTypesPlatformTYPE* GetTypesPlatform = nullptr;
  fmi2GetVersionTYPE* GetVersion = nullptr;
  fmi2SetDebugLoggingTYPE* SetDebugLogging = nullptr;
  fmi2InstantiateTYPE* Instantiate = nullptr;
  fmi2FreeInstanceTYPE* FreeInstance = nullptr;
  fmi2SetupExperimentTYPE* SetupExperiment = nullptr;
  fmi2EnterInitializationModeTYPE* EnterInitializationMode = nullptr;
  fmi2ExitInitializationModeTYPE* ExitInitializationMode = nullptr;
  fmi2TerminateTYPE* Terminate = nullptr;
  fmi2ResetTYPE* Reset = nullptr;
  fmi2GetRealTYPE* GetReal = nullptr;
  fmi2SetRealTYPE* SetReal = nullptr;
  fmi2DoStepTYPE* DoStep = nullptr;
  fmi2CancelStepTYPE* CancelStep = nullptr;
};

class LoadedFmu {
 public:
  // Unzips `fmu`, parses and checks its model description, loads its library.
  LoadedFmu(const std::filesystem::path& fmu, const ErrorLocation& where);
  ~LoadedFmu();  // unloads the library and deletes the folder
  LoadedFmu(const LoadedFmu&) = delete;
  LoadedFmu& operator=(const LoadedFmu&) = delete;

  const ModelDescription& description() const { return description_; }
  const Fmi2Functions& functions() const { return functions_; }
  const std::filesystem::path& folder() const { return folder_; }
  std::string resource_uri() const;  // file:///.../resources

 private:
  std::filesystem::path folder_;
  ModelDescription description_;
  void* library_ = nullptr;
  Fmi2Functions functions_;
};

}  // namespace aeroblocks::fmi
