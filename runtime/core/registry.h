// The block registry: type name -> schema (documentation and parameter declarations) and
// factory. Blocks register themselves with AEROBLOCKS_REGISTER_BLOCK in their own source
// file; the runtime never names a concrete block type.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/core/block.h"
#include "runtime/core/params.h"

namespace aeroblocks {

struct PortDoc {
  std::string name;
  std::string doc;    // meaning, units, and the width rule in words ("2: h, theta")
};

struct BlockSchema {
  std::string type;        // "family.name", e.g. "math.gain"
  std::string summary;     // one line
  std::string description; // a paragraph: equations, conventions
  std::vector<ParamDecl> params;
  std::vector<PortDoc> inputs;   // a name ending in "*" documents numbered ports (u1, u2, ...)
  std::vector<PortDoc> outputs;
  std::string sample_time;       // behaviour in words ("continuous", "discrete: needs sample_time")
  nlohmann::json example_params = nlohmann::json::object();  // a valid set, for describe/tests
};

// Everything a factory gets: validated parameters, the block id, and the diagram's
// sample_time for this block if it gave one.
struct BlockConfig {
  const Params& params;
  std::string id;
  std::optional<SampleTime> sample_time;
};

using BlockFactory = std::function<std::unique_ptr<Block>(const BlockConfig&)>;

class BlockRegistry {
 public:
  struct Entry {
    BlockSchema schema;
    BlockFactory factory;
  };

  static BlockRegistry& global();

  void add(BlockSchema schema, BlockFactory factory);
  // `alias` names the registered `type` too (e.g. a name that says what a block has become,
  // beside the older one that existing diagrams use): find() resolves it, types() omits it.
  void add_alias(const std::string& alias, const std::string& type);
  // The entry of a type or of an alias of it; nullptr for neither.
  const Entry* find(const std::string& name) const;
  // The registered types, without their aliases (one name per block).
  std::vector<std::string> types() const;
  // The aliases of `type`, sorted; empty for none.
  std::vector<std::string> aliases_of(const std::string& type) const;
  // Every name find() accepts, types and aliases (for "did you mean").
  std::vector<std::string> names() const;

 private:
  std::map<std::string, Entry> entries_;
  std::map<std::string, std::string> aliases_;  // alias -> type
};

namespace detail {
struct BlockRegistrar {
  BlockRegistrar(BlockSchema (*schema)(), BlockFactory factory) {
    BlockRegistry::global().add(schema(), std::move(factory));
  }
};
struct BlockAliasRegistrar {
  BlockAliasRegistrar(BlockSchema (*schema)(), const char* alias) {
    BlockRegistry::global().add_alias(alias, schema().type);
  }
};
}  // namespace detail

// In a block's .cc file: AEROBLOCKS_REGISTER_BLOCK(Gain) for a class with
// `static BlockSchema schema();` and a constructor `Gain(const BlockConfig&)`.
#define AEROBLOCKS_REGISTER_BLOCK(Class)                                         \
  static const ::aeroblocks::detail::BlockRegistrar aeroblocks_registrar_##Class( \
      &Class::schema, [](const ::aeroblocks::BlockConfig& config) {               \
        return std::unique_ptr<::aeroblocks::Block>(new Class(config));           \
      })

// After AEROBLOCKS_REGISTER_BLOCK(Class): AEROBLOCKS_REGISTER_BLOCK_ALIAS(Class, "family.other")
// accepts a second name for the same block (its type() stays the schema's).
#define AEROBLOCKS_REGISTER_BLOCK_ALIAS(Class, alias)                                      \
  static const ::aeroblocks::detail::BlockAliasRegistrar aeroblocks_alias_registrar_##Class( \
      &Class::schema, alias)

}  // namespace aeroblocks

namespace aeroblocks {

// Validates `params` against the type's declarations and builds the block. Throws
// InputError (unknown type with suggestions, bad parameter) naming file, block and field.
std::unique_ptr<Block> instantiate_block(const std::string& type, const nlohmann::json& params,
                                         const ParamEnvironment& env, const std::string& id,
                                         const std::optional<SampleTime>& sample_time = std::nullopt);

}  // namespace aeroblocks

namespace aeroblocks {

// Co-simulation hook. When a diagram block carries "remote": {...}, the compiler builds the
// block locally (for its declarations only: ports, widths, sample time; it is never
// initialized or stepped) and hands it to this factory, which returns the proxy that runs
// it in the remote server. The co-simulation library installs the factory; without one, a
// remote block is an InputError.
struct RemoteBlockRequest {
  std::string id;
  std::string type;
  nlohmann::json params;             // as resolved by Params (defaults, reference values)
  std::optional<SampleTime> sample_time;
  nlohmann::json remote;             // the diagram's "remote" object
  std::string file;                  // for error messages
  double tick = 1e-9;                // the diagram's time quantum (seconds)
};
using RemoteBlockFactory = std::function<std::unique_ptr<Block>(
    std::unique_ptr<Block> local_declaration, const RemoteBlockRequest& request)>;
void set_remote_block_factory(RemoteBlockFactory factory);
const RemoteBlockFactory& remote_block_factory();

}  // namespace aeroblocks
