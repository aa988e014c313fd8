// `aeroblocks dot FILE`: the diagram as Graphviz DOT. Blocks are records with their input
// ports on the left and output ports on the right, links are edges between ports, and
// blocks are coloured by sample rate: continuous, each discrete rate, constant, and
// inherited (not resolved).
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "editor-cli/diagram_edit.h"

namespace aeroblocks::cli {

enum class RateClass { kContinuous, kDiscrete, kConstant, kInherited };

struct BlockRate {
  RateClass kind = RateClass::kInherited;
  double period = 0.0;  // seconds, kDiscrete only
  double offset = 0.0;
  std::string text() const;  // "continuous", "discrete 0.005 s", ...
};

// Block id -> rate. Blocks missing from the map are drawn as inherited.
using RateMap = std::map<std::string, BlockRate>;

// The rates as the blocks declare them (and as the file's sample_time gives them).
RateMap declared_rates(const edit::Document& doc, const std::string& file);
// The compiler's resolved rates (inherited blocks take their drivers' rate) when the
// diagram compiles with unconnected inputs allowed; otherwise the declared ones.
RateMap resolved_rates(const edit::Document& doc, const std::string& file);

// Fill colours per rate: continuous, constant and inherited have fixed colours; discrete
// rates get colours in order of increasing period (the fastest first).
std::map<std::string, std::string> rate_colors(const RateMap& rates);

std::string diagram_to_dot(const edit::Document& doc, const std::string& file, const RateMap& rates);

// Renders DOT text to a PNG with Graphviz's `dot`. RunError when `dot` is not installed
// (with the package to install) or fails.
void render_dot_png(const std::string& dot_text, const std::filesystem::path& png);
// Where `dot` is on PATH, or empty.
std::filesystem::path find_dot_program();

}  // namespace aeroblocks::cli
