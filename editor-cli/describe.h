// `aeroblocks describe TYPE`: what a block type is, generated from the same declarations the
// runtime uses: the registered BlockSchema (documentation, parameter declarations) and a
// block instantiated with the schema's example parameters (actual ports, widths,
// feedthrough, states, sample time). No hand-written tables.
#pragma once

#include <nlohmann/json.hpp>

#include "runtime/graph/diagram_spec.h"

#include <string>
#include <vector>

namespace aeroblocks::cli {

struct PortDescription {
  std::string name;
  int width = -1;           // as declared by the example block; -1: inherited from the driver
  int example_width = -1;   // after giving every inherited input width 1 (-1: unknown)
  std::string doc;          // from the schema
  std::vector<std::string> feedthrough;  // outputs: the inputs read directly
};

struct ParamDescription {
  std::string name, kind, unit, doc, range, reference;
  nlohmann::json default_value;  // null with `required` false: optional, no default
  bool required = false;         // no default at all (unless found by reference)
  std::vector<std::string> choices;
};

struct BlockDescription {
  std::string type, summary, description;
  std::vector<std::string> aliases;  // other names of the same block type
  std::string sample_time_doc;       // the schema's words
  std::string declared_sample_time;  // what the example block declared
  nlohmann::json example_params;
  std::string example_note;          // e.g. "instantiated with sample_time 0.01 s"
  std::vector<ParamDescription> params;
  std::vector<PortDescription> inputs, outputs;
  int continuous_states = 0, discrete_states = 0, zero_crossings = 0, modes = 0;
  std::string states_note;           // "with 1-wide inputs" when the counts follow the inputs
  bool linear_time_invariant = false;
  std::string example_error;  // set when the example could not be instantiated
};

// Throws InputError for an unknown type (with the closest names); an alias describes the
// type it names.
BlockDescription describe_block(const std::string& type);

// `aeroblocks blocks`: every type, one entry each (its aliases named in it), with its
// ports, sample time and parameters.
std::string block_list_text();

std::string describe_text(const BlockDescription& d);
std::string describe_markdown(const BlockDescription& d);
nlohmann::json describe_json(const BlockDescription& d);

// For `report`: the superblocks of a flattened diagram as an indented tree, each with the file
// of its body, its number of blocks and its ports with the inner ports behind them; empty
// when the diagram has none.
std::string describe_hierarchy(const DiagramSpec& spec);

}  // namespace aeroblocks::cli
