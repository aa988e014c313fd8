// The library inside an exported FMU (binaries/linux64/<modelIdentifier>.so): the FMI 2.0
// co-simulation functions over the aeroblocks runtime. Each instance loads the diagram from the
// FMU's resources/, compiles it when initialization ends (parameters set by then are diagram
// overrides) and runs it with a Simulator whose hits at step ends are deferred to the next
// step (SimulationOptions::defer_end_hit), so the inputs set before fmi2DoStep(t, h) are those
// its fmi.input blocks sample at t. Only the fmi2* symbols are exported (fmi/fmu_exports.map).
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "blocks/fmi/input.h"
#include "fmi/fmi2_api.h"
#include "fmi/fmu_interface.h"
#include "runtime/core/errors.h"
#include "runtime/graph/compiler.h"
#include "runtime/graph/diagram_spec.h"
#include "runtime/sim/simulator.h"

#define FMI2_EXPORT extern "C" __attribute__((visibility("default")))

namespace aeroblocks::fmi {
namespace {

namespace fs = std::filesystem;

enum class Phase { kInstantiated, kInitializing, kStepping, kTerminated, kError };

struct Instance {
  std::string name;
  fmi2CallbackLogger logger = nullptr;
  fmi2ComponentEnvironment environment = nullptr;
  bool logging = false;
  fs::path resources;
  FmuInterface interface;
  std::vector<double> values;  // per value reference: inputs and parameters as set, outputs as read
  std::vector<int> input_first;  // per fmi.input block bound: first value reference
  double start_time = 0.0, stop_time = 0.0, tolerance = 0.0;
  bool stop_defined = false, tolerance_defined = false;
  Phase phase = Phase::kInstantiated;
  std::unique_ptr<CompiledDiagram> diagram;
  std::unique_ptr<Simulator> simulator;
  std::vector<int> output_signal;  // per value reference: offset in the signal array (-1: not an output)
  double time = 0.0;

  void log(fmi2Status status, const std::string& category, const std::string& message) const {
    if (logger) logger(environment, name.c_str(), status, category.c_str(), "%s", message.c_str());
  }
  fmi2Status error(const std::string& function, const std::string& message) {
    log(fmi2Error, "logStatusError", function + ": " + message);
    return fmi2Error;
  }
  void reset_values() {
    values.assign(interface.variables.size(), 0.0);
    for (const auto& v : interface.variables) values[v.value_reference] = v.start;
  }
};

// "file:///a/b" or "file:/a/b" (RFC 8089), percent escapes decoded.
fs::path path_of_uri(const std::string& uri) {
  std::string rest = uri;
  if (rest.rfind("file://", 0) == 0) {
    rest = rest.substr(7);
    const auto slash = rest.find('/');
    rest = slash == std::string::npos ? "" : rest.substr(slash);  // drop an authority ("localhost")
  } else if (rest.rfind("file:", 0) == 0) {
    rest = rest.substr(5);
  }
  std::string out;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '%' && i + 2 < rest.size()) {
      out += static_cast<char>(std::stoi(rest.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += rest[i];
    }
  }
  return out;
}

std::string number_text(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void start_run(Instance& in) {
  std::vector<Override> overrides;
  for (const auto& v : in.interface.variables)
    if (v.causality == Causality::kParameter) overrides.push_back({v.name, number_text(in.values[v.value_reference])});
  DiagramSpec spec = load_diagram(in.resources / in.interface.diagram, overrides);
  spec.time.start = in.start_time;
  // Without a stop time the run may go on for a long time (the tick's int64 range allows
  // about 290 years at 1 ns).
  spec.time.stop = in.stop_defined ? in.stop_time : in.start_time + 1e6;
  if (in.tolerance_defined && in.tolerance > 0) spec.solver.rtol = in.tolerance;
  // Nobody reads an FMU's recorded rows: record nothing, at the start and the stop only (the
  // simulator reserves its rows for the whole run; the importer reads outputs with fmi2GetReal).
  spec.records.clear();
  spec.output_period = spec.time.stop - spec.time.start;
  in.diagram = compile_diagram(std::move(spec));
  in.output_signal.assign(in.interface.variables.size(), -1);
  for (const auto& v : in.interface.variables) {
    const int b = in.diagram->find_block(v.block);
    if (v.causality == Causality::kParameter) continue;
    if (b < 0) throw InputError(ErrorLocation{in.interface.diagram, v.block, v.name}, "the FMU's diagram has no such block");
    auto& cb = in.diagram->blocks[b];
    if (v.causality == Causality::kInput) {
      auto* input = dynamic_cast<blocks::FmiInput*>(cb.block.get());
      if (!input) throw InputError(ErrorLocation{in.interface.diagram, v.block, v.name}, "not an fmi.input block");
      if (v.index == 0) input->bind(&in.values[v.value_reference]);
    } else {
      const int p = cb.block->output_index(v.port);
      if (p < 0) throw InputError(ErrorLocation{in.interface.diagram, v.block, v.name}, "no output port " + v.port);
      in.output_signal[v.value_reference] = cb.output_signal[p] + v.index;
    }
  }
  SimulationOptions options;
  options.defer_end_hit = true;
  in.simulator = std::make_unique<Simulator>(*in.diagram, options);
  in.simulator->initialize();
  in.time = in.start_time;
}

Instance* instance_of(fmi2Component c) { return static_cast<Instance*>(c); }

template <class F>
fmi2Status guarded(fmi2Component c, const char* function, F&& body) {
  if (!c) return fmi2Error;
  auto& in = *instance_of(c);
  try {
    return body(in);
  } catch (const std::exception& e) {
    in.phase = Phase::kError;
    return in.error(function, e.what());
  }
}

fmi2Status unsupported(fmi2Component c, const char* function) {
  if (!c) return fmi2Error;
  return instance_of(c)->error(function, "not supported by aeroblocks FMUs (modelDescription.xml says so)");
}

}  // namespace
}  // namespace aeroblocks::fmi

using aeroblocks::fmi::Instance;
using aeroblocks::fmi::Phase;
using aeroblocks::fmi::guarded;
using aeroblocks::fmi::unsupported;
using aeroblocks::fmi::Causality;

FMI2_EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions* functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
  auto in = std::make_unique<Instance>();
  in->name = instanceName ? instanceName : "";
  if (functions) {
    in->logger = functions->logger;
    in->environment = functions->componentEnvironment;
  }
  in->logging = loggingOn;
  try {
    if (fmuType != fmi2CoSimulation) throw std::runtime_error("this FMU is for co-simulation only (fmuType must be fmi2CoSimulation)");
    if (!fmuResourceLocation) throw std::runtime_error("no fmuResourceLocation");
    in->resources = aeroblocks::fmi::path_of_uri(fmuResourceLocation);
    in->interface = aeroblocks::fmi::read_interface(in->resources / "interface.json");
    if (!fmuGUID || in->interface.guid != fmuGUID)
      throw std::runtime_error(std::string("guid ") + (fmuGUID ? fmuGUID : "(null)") + " is not this FMU's " + in->interface.guid);
    in->reset_values();
    in->start_time = in->interface.start_time;
  } catch (const std::exception& e) {
    in->error("fmi2Instantiate", e.what());
    return nullptr;
  }
  return in.release();
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
  auto* in = static_cast<Instance*>(c);
  if (!in) return;
  try {
    if (in->simulator) in->simulator->finish();
  } catch (const std::exception& e) {
    in->error("fmi2FreeInstance", e.what());
  }
  delete in;
}

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t, const fmi2String[]) {
  return guarded(c, "fmi2SetDebugLogging", [&](Instance& in) {
    in.logging = loggingOn;
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  return guarded(c, "fmi2SetupExperiment", [&](Instance& in) {
    if (in.phase != Phase::kInstantiated) return in.error("fmi2SetupExperiment", "only after fmi2Instantiate or fmi2Reset");
    in.tolerance_defined = toleranceDefined;
    in.tolerance = tolerance;
    in.start_time = startTime;
    in.stop_defined = stopTimeDefined;
    in.stop_time = stopTime;
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", [&](Instance& in) {
    if (in.phase != Phase::kInstantiated) return in.error("fmi2EnterInitializationMode", "only once, after fmi2Instantiate");
    in.phase = Phase::kInitializing;
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", [&](Instance& in) {
    if (in.phase != Phase::kInitializing) return in.error("fmi2ExitInitializationMode", "not in initialization mode");
    aeroblocks::fmi::start_run(in);
    in.phase = Phase::kStepping;
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                                  fmi2Boolean) {
  return guarded(c, "fmi2DoStep", [&](Instance& in) {
    if (in.phase != Phase::kStepping) return in.error("fmi2DoStep", "not in step mode (after fmi2ExitInitializationMode, before fmi2Terminate)");
    const double tick = in.diagram->tick_seconds();
    if (std::abs(currentCommunicationPoint - in.time) > 0.5 * tick)
      return in.error("fmi2DoStep", "currentCommunicationPoint " + aeroblocks::fmi::number_text(currentCommunicationPoint) +
                                        " s is not the FMU's time " + aeroblocks::fmi::number_text(in.time) + " s");
    if (!(communicationStepSize > 0)) return in.error("fmi2DoStep", "communicationStepSize must be > 0");
    const auto end = static_cast<aeroblocks::Tick>(std::llround((currentCommunicationPoint + communicationStepSize) / tick));
    if (end > in.diagram->stop_tick) return in.error("fmi2DoStep", "the step ends after the stop time given to fmi2SetupExperiment");
    in.simulator->advance_to(end);
    in.time = in.simulator->time();
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", [&](Instance& in) {
    if (in.simulator) in.simulator->finish();
    in.phase = Phase::kTerminated;
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  return guarded(c, "fmi2Reset", [&](Instance& in) {
    if (in.simulator) in.simulator->finish();
    in.simulator.reset();
    in.diagram.reset();
    in.reset_values();
    in.start_time = in.interface.start_time;
    in.stop_defined = in.tolerance_defined = false;
    in.phase = Phase::kInstantiated;
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  return guarded(c, "fmi2GetReal", [&](Instance& in) {
    for (size_t i = 0; i < nvr; ++i) {
      if (vr[i] >= in.values.size()) return in.error("fmi2GetReal", "no value reference " + std::to_string(vr[i]));
      const int signal = in.output_signal.empty() ? -1 : in.output_signal[vr[i]];
      if (in.interface.variables[vr[i]].causality == Causality::kOutput) {
        if (signal < 0) return in.error("fmi2GetReal", "output " + in.interface.variables[vr[i]].name + " is known after fmi2ExitInitializationMode");
        value[i] = in.simulator->context().signals[signal];
      } else {
        value[i] = in.values[vr[i]];
      }
    }
    return fmi2OK;
  });
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  return guarded(c, "fmi2SetReal", [&](Instance& in) {
    for (size_t i = 0; i < nvr; ++i) {
      if (vr[i] >= in.values.size()) return in.error("fmi2SetReal", "no value reference " + std::to_string(vr[i]));
      const auto& v = in.interface.variables[vr[i]];
      if (v.causality == Causality::kOutput) return in.error("fmi2SetReal", v.name + " is an output");
      if (v.causality == Causality::kParameter && in.phase != Phase::kInstantiated && in.phase != Phase::kInitializing)
        return in.error("fmi2SetReal", "parameter " + v.name + " is fixed: set it before fmi2ExitInitializationMode");
      in.values[vr[i]] = value[i];
    }
    return fmi2OK;
  });
}

// Variables of other types: an aeroblocks FMU has none.
FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference[], size_t n, fmi2Integer[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2GetInteger");
}
FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference[], size_t n, fmi2Boolean[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2GetBoolean");
}
FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t n, fmi2String[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2GetString");
}
FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference[], size_t n, const fmi2Integer[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2SetInteger");
}
FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference[], size_t n, const fmi2Boolean[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2SetBoolean");
}
FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t n, const fmi2String[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2SetString");
}
FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate*) { return unsupported(c, "fmi2GetFMUstate"); }
FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate) { return unsupported(c, "fmi2SetFMUstate"); }
FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate*) { return unsupported(c, "fmi2FreeFMUstate"); }
FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t*) {
  return unsupported(c, "fmi2SerializedFMUstateSize");
}
FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate, fmi2Byte[], size_t) {
  return unsupported(c, "fmi2SerializeFMUstate");
}
FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte[], size_t, fmi2FMUstate*) {
  return unsupported(c, "fmi2DeSerializeFMUstate");
}
FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t,
                                                    const fmi2ValueReference[], size_t, const fmi2Real[], fmi2Real[]) {
  return unsupported(c, "fmi2GetDirectionalDerivative");
}
FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                                   const fmi2Integer[], const fmi2Real[]) {
  return unsupported(c, "fmi2SetRealInputDerivatives");
}
FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                                    const fmi2Integer[], fmi2Real[]) {
  return unsupported(c, "fmi2GetRealOutputDerivatives");
}
FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }
FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) { return unsupported(c, "fmi2GetStatus"); }
FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real* value) {
  if (c && kind == fmi2LastSuccessfulTime && value) {
    *value = static_cast<Instance*>(c)->time;
    return fmi2OK;
  }
  return unsupported(c, "fmi2GetRealStatus");
}
FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) {
  return unsupported(c, "fmi2GetIntegerStatus");
}
FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind, fmi2Boolean*) {
  return unsupported(c, "fmi2GetBooleanStatus");
}
FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) {
  return unsupported(c, "fmi2GetStringStatus");
}
