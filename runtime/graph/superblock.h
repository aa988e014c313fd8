// Superblocks: a block whose body is a diagram, flattened at load time so that the compiler and
// the simulator only ever see flat diagrams (the same bits and the same time as the flat copy).
//
// In a diagram, a superblock is a block of type "superblock" whose "diagram" is a file name
// (relative to the file that names it) or an inline diagram object:
//
//   {"id": "sensors", "type": "superblock", "diagram": "library/bact_sensor_chain.json",
//    "params": {"x_le": -0.15}}
//
// The body is an ordinary "aeroblocks/1" diagram that also declares its ports, each mapped
// to inner ports:
//
//   "inputs":  {"qddot": ["accel_le.qddot", "accel_te.qddot"]},   // one input may feed several
//   "outputs": {"a": "anti_alias.y"}
//
// Its "parameters" are the mask: the superblock's "params" override them (each value a number
// or an expression over the parent's parameters); the inner blocks' expressions see only
// them. A params key with a dot ("le.x") sets that parameter of an inner block instead.
// The body's time, solver, output and layout sections are ignored; its records are kept, with
// the superblock's path in front of their signals and names.
//
// Flattening renames every inner block to its path ("sensors.accel_le"), so messages, records
// and CSV headers carry the hierarchy; links to a superblock's ports are rewired to the inner
// ports behind them; records may reach inside ("sensors.accel_le.a").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "runtime/graph/diagram_spec.h"

namespace aeroblocks {

inline constexpr const char* kSuperblockType = "superblock";
// A superblock with "remote" is not flattened: it becomes one block of this type (registered
// by the co-simulation library, cosim/remote_superblock.h) whose "body" parameter is its body
// inlined whole (nested superblock files read in) with the mask's values, and whose ports are
// the superblock's.
inline constexpr const char* kRemoteSuperblockType = "cosim.superblock";

// Replaces every superblock of `spec` by its flattened body, recursively, rewiring links and
// records, and lists it in spec.superblocks. Throws InputError naming the file, the block's
// whole path and the field: a missing file, a file that includes itself, an undeclared mask
// parameter, a port that is not connected inside or names no inner block.
void expand_superblocks(DiagramSpec& spec);

// A superblock's body as read: the document, the file named in messages (the parent's for an
// inline body) and the folder its relative paths resolve in.
struct SuperblockBody {
  nlohmann::ordered_json doc;
  std::string file;
  std::filesystem::path directory;
  std::vector<std::string> inputs, outputs;  // its declared port names, in file order
};
// Reads the body a superblock's "diagram" member names (a file relative to `directory`, or an
// inline object). InputError naming `file`, `block` and the field "diagram" when the file is
// missing or unreadable or the member is neither.
SuperblockBody read_superblock_body(const nlohmann::ordered_json& diagram, const std::filesystem::path& directory,
                                    const std::string& file, const std::string& block);

// The superblock whose path is `path`, or null.
const SuperblockSpec* find_superblock(const DiagramSpec& spec, const std::string& path);

}  // namespace aeroblocks
