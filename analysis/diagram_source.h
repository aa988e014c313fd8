// A diagram file read once and re-parsed with different overrides: what every sweep and
// design evaluation needs (parsing the JSON text and finding the file again would cost more
// than compiling).
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "runtime/graph/compiler.h"
#include "runtime/graph/diagram_spec.h"

namespace aeroblocks::analysis {

class DiagramSource {
 public:
  static DiagramSource from_file(const std::filesystem::path& path);
  DiagramSource(nlohmann::ordered_json document, std::string file);

  const nlohmann::ordered_json& document() const { return document_; }
  const std::string& file() const { return file_; }

  DiagramSpec spec(const std::vector<Override>& overrides = {}) const;
  std::unique_ptr<CompiledDiagram> compile(const std::vector<Override>& overrides = {}) const;

  // The override name for a parameter written NAME: the diagram parameter NAME if there is
  // one, else the block parameter BLOCK.NAME of the one block whose params set NAME (the
  // BACT diagrams give the airspeed as aero.V = "V_factor*V_F", so "V" means aero.V).
  // BLOCK.PARAM, time.* and solver.* pass through. InputError when NAME is ambiguous or
  // absent, with the candidates.
  std::string resolve_parameter(const std::string& name) const;
  // parse_override(text) with the name resolved as above.
  Override resolve_override(const std::string& text) const;

 private:
  nlohmann::ordered_json document_;
  std::string file_;
};

// "V=20:160:0.25" -> name and the values from:to:step (the last value is `to` when the
// step divides the span to round-off), or "V=10,20,40" -> an explicit list.
struct SweepSpec {
  std::string name;
  std::vector<double> values;
};
SweepSpec parse_sweep(const std::string& text);
// from:to:step as a list of values (InputError naming `field` for a bad range).
std::vector<double> sweep_values(double from, double to, double step, const std::string& field);

// Formats a number for an override value with full precision ("%.17g").
std::string override_number(double value);

}  // namespace aeroblocks::analysis
