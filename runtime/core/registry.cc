#include "runtime/core/registry.h"

#include <stdexcept>

namespace aeroblocks {

BlockRegistry& BlockRegistry::global() {
  static BlockRegistry registry;
  return registry;
}

void BlockRegistry::add(BlockSchema schema, BlockFactory factory) {
  const std::string type = schema.type;
  if (entries_.count(type) || aliases_.count(type)) throw std::logic_error("block type registered twice: " + type);
  entries_.emplace(type, Entry{std::move(schema), std::move(factory)});
}

void BlockRegistry::add_alias(const std::string& alias, const std::string& type) {
  if (entries_.count(alias) || aliases_.count(alias)) throw std::logic_error("block type registered twice: " + alias);
  if (aliases_.count(type)) throw std::logic_error("alias '" + alias + "' of an alias: " + type);
  aliases_.emplace(alias, type);
}

const BlockRegistry::Entry* BlockRegistry::find(const std::string& name) const {
  auto it = entries_.find(name);
  if (it != entries_.end()) return &it->second;
  // An alias may be registered before its type (static initialization order across files).
  auto alias = aliases_.find(name);
  if (alias == aliases_.end()) return nullptr;
  it = entries_.find(alias->second);
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<std::string> BlockRegistry::types() const {
  std::vector<std::string> out;
  for (const auto& [type, entry] : entries_) out.push_back(type);
  return out;
}

std::vector<std::string> BlockRegistry::aliases_of(const std::string& type) const {
  std::vector<std::string> out;
  for (const auto& [alias, target] : aliases_)
    if (target == type) out.push_back(alias);
  return out;
}

std::vector<std::string> BlockRegistry::names() const {
  std::vector<std::string> out = types();
  for (const auto& [alias, target] : aliases_)
    if (entries_.count(target)) out.push_back(alias);
  return out;
}

}  // namespace aeroblocks

namespace aeroblocks {

std::unique_ptr<Block> instantiate_block(const std::string& type, const nlohmann::json& params,
                                         const ParamEnvironment& env, const std::string& id,
                                         const std::optional<SampleTime>& sample_time) {
  const auto& registry = BlockRegistry::global();
  const auto* entry = registry.find(type);
  if (!entry) {
    throw InputError(ErrorLocation{env.file, id, "type"},
                     "unknown block type '" + type + "'" + did_you_mean(type, registry.names()) +
                         "; `aeroblocks blocks` lists them");
  }
  Params validated(entry->schema.params, params, env, id);
  auto block = entry->factory(BlockConfig{validated, id, sample_time});
  if (block->type() != entry->schema.type) {
    throw std::logic_error("factory of '" + entry->schema.type + "' built a '" + block->type() + "'");
  }
  return block;
}

}  // namespace aeroblocks

namespace aeroblocks {
namespace {
RemoteBlockFactory& remote_factory_slot() {
  static RemoteBlockFactory factory;
  return factory;
}
}  // namespace

void set_remote_block_factory(RemoteBlockFactory factory) { remote_factory_slot() = std::move(factory); }
const RemoteBlockFactory& remote_block_factory() { return remote_factory_slot(); }

}  // namespace aeroblocks
