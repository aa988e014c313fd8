// A diagram file parsed into plain structures: what the user wrote, with expressions
// evaluated and overrides applied, but no block built yet (that is the compiler's job).
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runtime/core/expression.h"
#include "runtime/core/json_reader.h"  // read_json_file, used with parse_diagram
#include "runtime/core/sample_time.h"
#include "runtime/solver/solver_method.h"

namespace aeroblocks {

inline constexpr const char* kDiagramFormat = "aeroblocks/1";

struct PortRef {
  std::string block;
  std::string port;
  std::string text() const { return block + "." + port; }
};

// How a discrete block whose outputs reach the continuous part exchanges with it over each
// of its sample intervals (docs/semantics.md, "Coupling schemes").
enum class CouplingScheme {
  kStaggered,    // outputs held over the interval (zero-order hold): today's behaviour
  kSecondOrder,  // outputs extrapolated linearly from the last two hits across the interval
  kStrong,       // the interval iterated to a fixed point of the exchanged outputs
};
enum class CouplingRelaxation { kAitken, kConstant };
const char* coupling_scheme_name(CouplingScheme scheme);

struct CouplingSpec {
  bool given = false;  // the diagram has a "coupling" member
  CouplingScheme scheme = CouplingScheme::kStaggered;
  double tolerance = 1e-6;  // strong: relative residual of the exchanged outputs
  int max_iterations = 20;
  CouplingRelaxation relaxation = CouplingRelaxation::kAitken;
  double initial_relaxation = 0.5;
};

// Where a block that came out of a superblock's body was defined (runtime/graph/superblock.h):
// its parameter expressions see that body's parameters (the superblock's mask), and its
// relative data paths resolve beside that body's file.
struct BlockScope {
  ExpressionEvaluator parameters;
  std::filesystem::path directory;
  std::string file;
};

struct BlockSpec {
  std::string id;
  std::string type;
  nlohmann::json params = nlohmann::json::object();
  std::optional<SampleTime> sample_time;
  nlohmann::json remote;        // null unless the block runs in a co-simulation server
  std::optional<CouplingScheme> coupling;  // the block's override of the diagram's scheme
  nlohmann::ordered_json body;  // a superblock's "diagram" (a file name or an inline diagram), else null
  std::shared_ptr<const BlockScope> scope;  // null: the diagram's own parameters and folder
};

struct LinkSpec {
  PortRef from;
  PortRef to;
  int index = 0;  // position in "links", for messages
};

struct RecordSpec {
  PortRef signal;
  std::vector<std::string> names;  // empty: derived from the port (and its width)
};

struct SolverSpec {
  SolverMethod method = SolverMethod::kAuto;
  double rtol = 1e-6;
  double atol = 1e-8;
  double max_step = 0.0;  // 0: no limit
  double step = 0.0;      // rk4: the fixed step (required)
};

struct TimeSpec {
  double start = 0.0;
  double stop = 10.0;
  double tick = 1e-9;
};

// A superblock that was flattened away, kept for reports and pictures and to resolve links to
// its ports: its blocks are those whose id starts with `path` + ".".
struct SuperblockSpec {
  std::string path;  // "sensors", "loop.pi"
  std::string file;  // the file its body was read from (the parent's for an inline body)
  std::vector<std::pair<std::string, std::vector<PortRef>>> inputs;  // port -> the inner inputs it feeds
  std::vector<std::pair<std::string, PortRef>> outputs;               // port -> the inner output behind it
};

struct DiagramSpec {
  std::string file;                 // for messages ("<memory>" when not from a file)
  std::filesystem::path directory;  // relative data paths resolve here
  std::string name;
  TimeSpec time;
  SolverSpec solver;
  ExpressionEvaluator parameters;   // diagram parameters after overrides
  std::vector<BlockSpec> blocks;
  std::vector<LinkSpec> links;
  std::vector<RecordSpec> records;
  std::optional<double> output_period;
  CouplingSpec coupling;
  std::vector<SuperblockSpec> superblocks;  // outermost first within each level; empty when flat
};

// NAME=VALUE from the command line: a diagram parameter (VALUE a number or an expression),
// or BLOCK.PARAM for one block parameter (VALUE parsed as JSON if it is valid JSON, else
// kept as a string), or time.stop / solver.rtol and the like.
struct Override {
  std::string name;
  std::string value;
};
Override parse_override(const std::string& text);  // throws InputError on a missing '='

// What a bare NAME in an override means, the same for every command: the diagram parameter
// NAME if there is one, else BLOCK.NAME for the one block whose params set NAME (the BACT
// diagrams give the airspeed as aero.V = "V_factor*V_F", so "V" means aero.V). Dotted names
// pass through. InputError when NAME is absent or ambiguous, with the candidates.
// parse_diagram applies it to every override.
std::string resolve_override_name(const nlohmann::ordered_json& document, const std::string& file,
                                  const std::string& name);

// Validates against the format's JSON Schema, then parses. Throws InputError naming the file
// and the offending member.
DiagramSpec parse_diagram(const nlohmann::ordered_json& document, const std::string& file,
                          const std::vector<Override>& overrides = {});
DiagramSpec load_diagram(const std::filesystem::path& path, const std::vector<Override>& overrides = {});

}  // namespace aeroblocks
