// Small diagrams built in memory for the runtime tests.
#pragma once

#include <nlohmann/json.hpp>

#include "runtime/core/errors.h"
#include "runtime/graph/compiler.h"
#include "runtime/sim/simulator.h"

namespace aeroblocks::testing {

inline nlohmann::ordered_json diagram(nlohmann::ordered_json blocks, nlohmann::ordered_json links,
                                      nlohmann::ordered_json record, double stop = 1.0) {
  return {{"format", "aeroblocks/1"},
          {"name", "test"},
          {"time", {{"start", 0.0}, {"stop", stop}}},
          {"solver", {{"method", "cvode-bdf"}, {"rtol", 1e-9}, {"atol", 1e-12}}},
          {"blocks", blocks},
          {"links", links},
          {"record", record}};
}

inline std::unique_ptr<CompiledDiagram> compile_json(const nlohmann::ordered_json& doc,
                                                     const CompileOptions& options = {}) {
  return compile_diagram(parse_diagram(doc, "test.json"), options);
}

inline SimulationResult simulate_json(const nlohmann::ordered_json& doc) {
  auto d = compile_json(doc);
  Simulator sim(*d);
  return sim.run();
}

// The InputError a document raises at compile time (fails the test if none).
inline InputError compile_error(const nlohmann::ordered_json& doc) {
  try {
    compile_json(doc);
  } catch (const InputError& e) {
    return e;
  }
  throw std::runtime_error("expected an InputError, the diagram compiled");
}

}  // namespace aeroblocks::testing
