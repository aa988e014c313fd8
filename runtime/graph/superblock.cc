#include "runtime/graph/superblock.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "runtime/core/errors.h"
#include "runtime/core/params.h"
#include "runtime/core/registry.h"

namespace aeroblocks {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace {

// The superblock files being expanded on this thread, outermost first: a file met again
// includes itself.
struct OpenFile {
  std::string key;      // canonical path
  std::string display;  // as the messages show it
};
thread_local std::vector<OpenFile> t_open_files;

class OpenFileGuard {
 public:
  explicit OpenFileGuard(OpenFile f) { t_open_files.push_back(std::move(f)); }
  ~OpenFileGuard() { t_open_files.pop_back(); }
  OpenFileGuard(const OpenFileGuard&) = delete;
  OpenFileGuard& operator=(const OpenFileGuard&) = delete;
};

[[noreturn]] void fail(const std::string& file, const std::string& block, const std::string& field,
                       const std::string& message) {
  throw InputError(ErrorLocation{file, block, field}, message);
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

// "a.b.y" -> {"a.b", "y"}: the port is after the last dot, the block path before it.
PortRef split_path(const std::string& text) {
  const auto dot = text.rfind('.');
  return {text.substr(0, dot), text.substr(dot + 1)};
}

PortRef prefixed(const std::string& path, const PortRef& r) { return {path + "." + r.block, r.port}; }

const SuperblockSpec* find_in(const std::vector<SuperblockSpec>& subs, const std::string& path) {
  for (const auto& s : subs)
    if (s.path == path) return &s;
  return nullptr;
}

// A reference to an output at this level, through a superblock's declared output if it
// names one, else the block path and port as written.
PortRef resolve_output(const std::vector<SuperblockSpec>& subs, const PortRef& ref, const std::string& file,
                       const std::string& field) {
  const PortRef r = split_path(ref.text());
  const SuperblockSpec* sb = find_in(subs, r.block);
  if (!sb) return r;
  std::vector<std::string> names;
  for (const auto& [name, inner] : sb->outputs) {
    if (name == r.port) return inner;
    names.push_back(name);
  }
  std::string hint = did_you_mean(r.port, names);
  for (const auto& in : sb->inputs)
    if (in.first == r.port) hint = "; '" + r.port + "' is an input";
  fail(file, r.block, field, "the superblock has no output port '" + r.port + "'" + hint + "; its outputs: " + join(names));
}

// The inner inputs a reference to an input at this level feeds.
std::vector<PortRef> resolve_input(const std::vector<SuperblockSpec>& subs, const PortRef& ref, const std::string& file,
                                   const std::string& field) {
  const PortRef r = split_path(ref.text());
  const SuperblockSpec* sb = find_in(subs, r.block);
  if (!sb) return {r};
  std::vector<std::string> names;
  for (const auto& [name, inner] : sb->inputs) {
    if (name == r.port) return inner;
    names.push_back(name);
  }
  std::string hint = did_you_mean(r.port, names);
  for (const auto& out : sb->outputs)
    if (out.first == r.port) hint = "; '" + r.port + "' is an output";
  fail(file, r.block, field, "the superblock has no input port '" + r.port + "'" + hint + "; its inputs: " + join(names));
}

void require_block(const DiagramSpec& inner, const PortRef& r, const std::string& file, const std::string& block,
                   const std::string& field) {
  std::vector<std::string> ids;
  for (const auto& b : inner.blocks) {
    if (b.id == r.block) return;
    ids.push_back(b.id);
  }
  fail(file, block, field, "no inner block '" + r.block + "'" + did_you_mean(r.block, ids) + "; its blocks: " + join(ids));
}

// What one superblock becomes: its blocks, links, records and superblocks, already prefixed.
struct Flattened {
  std::vector<BlockSpec> blocks;
  std::vector<LinkSpec> links;
  std::vector<RecordSpec> records;
  std::vector<SuperblockSpec> superblocks;  // itself first, then the ones nested in it
};

// The mask: the body's parameters, given values by the superblock's params (evaluated over
// the parent's parameters); a dotted name sets a parameter of an inner block and is returned.
std::vector<Override> apply_mask(const BlockSpec& bs, const DiagramSpec& parent, ojson& doc) {
  const std::string& pfile = parent.file;
  std::vector<std::string> declared;
  if (doc.contains("parameters") && doc["parameters"].is_object())
    for (auto it = doc["parameters"].begin(); it != doc["parameters"].end(); ++it) declared.push_back(it.key());
  std::vector<Override> forwarded;
  for (auto it = bs.params.begin(); it != bs.params.end(); ++it) {
    const std::string& key = it.key();
    const json& value = it.value();
    const std::string field = "params/" + key;
    if (key.find('.') != std::string::npos) {
      forwarded.push_back({key, value.is_string() ? value.get<std::string>() : value.dump()});
      continue;
    }
    if (std::find(declared.begin(), declared.end(), key) == declared.end())
      fail(pfile, bs.id, field, "the superblock's mask has no parameter '" + key + "'" + did_you_mean(key, declared) +
                                    "; its parameters (the body's \"parameters\"): " + join(declared));
    double v = 0.0;
    if (value.is_number()) {
      v = value.get<double>();
    } else if (value.is_string()) {
      try {
        v = parent.parameters.evaluate(value.get<std::string>());
      } catch (const std::invalid_argument& e) {
        fail(pfile, bs.id, field, e.what());
      }
    } else {
      fail(pfile, bs.id, field, "expected a number or an expression over the diagram's parameters, got " + value.dump());
    }
    doc["parameters"][key] = v;
  }
  return forwarded;
}

Flattened flatten(const BlockSpec& bs, const DiagramSpec& parent) {
  const std::string& pfile = parent.file;
  if (bs.body.is_null())
    fail(pfile, bs.id, "diagram", "a superblock needs a \"diagram\": a file name or an inline diagram object");
  if (bs.sample_time)
    fail(pfile, bs.id, "sample_time", "a superblock takes no sample_time; give its inner blocks their rates (a mask parameter can carry the period)");

  std::optional<OpenFileGuard> top_guard, guard;
  if (t_open_files.empty() && !pfile.empty()) {
    // The top-level file is not on the stack yet: a body that names it includes it too.
    std::error_code ec;
    if (fs::is_regular_file(pfile, ec)) top_guard.emplace(OpenFile{fs::weakly_canonical(pfile, ec).string(), pfile});
  }
  if (bs.body.is_string()) {
    fs::path path = fs::path(bs.body.get<std::string>());
    if (path.is_relative()) path = parent.directory / path;
    std::error_code ec;
    const std::string key = fs::weakly_canonical(path.lexically_normal(), ec).string();
    for (std::size_t i = 0; i < t_open_files.size(); ++i) {
      if (t_open_files[i].key != key) continue;
      std::string chain;
      for (std::size_t k = i; k < t_open_files.size(); ++k) chain += t_open_files[k].display + " -> ";
      fail(pfile, bs.id, "diagram", "the superblock file includes itself: " + chain + path.lexically_normal().string());
    }
    guard.emplace(OpenFile{key, path.lexically_normal().string()});
  }
  SuperblockBody body = read_superblock_body(bs.body, parent.directory, pfile, bs.id);
  ojson& doc = body.doc;
  const std::string& body_file = body.file;

  const std::vector<Override> forwarded = apply_mask(bs, parent, doc);

  DiagramSpec inner;
  try {
    inner = parse_diagram(doc, body_file, forwarded);
  } catch (const InputError& e) {
    // Name the whole path: each enclosing superblock adds its id in front.
    ErrorLocation where = e.where();
    where.block = where.block.empty() ? bs.id : bs.id + "." + where.block;
    if (where.file.empty()) where.file = body_file;
    throw InputError(where, e.bare_message());
  }

  // The ports, resolved to flat inner ports (through nested superblocks) before prefixing.
  SuperblockSpec self;
  self.path = bs.id;
  self.file = body_file;
  if (doc.contains("inputs")) {
    for (auto it = doc["inputs"].begin(); it != doc["inputs"].end(); ++it) {
      const std::string field = "inputs/" + it.key();
      if (!is_identifier(it.key())) fail(body_file, bs.id, field, "expected a port name: a letter or _, then letters, digits or _");
      std::vector<std::string> texts;
      if (it->is_string()) texts = {it->get<std::string>()};
      else for (const auto& t : *it) texts.push_back(t.get<std::string>());
      if (texts.empty())
        fail(body_file, bs.id, field, "the input feeds nothing inside: list the inner inputs it drives (\"block.port\")");
      std::vector<PortRef> targets;
      for (const auto& t : texts) {
        for (const auto& r : resolve_input(inner.superblocks, split_path(t), body_file, field)) {
          require_block(inner, r, body_file, bs.id, field);
          targets.push_back(prefixed(bs.id, r));
        }
      }
      self.inputs.emplace_back(it.key(), std::move(targets));
    }
  }
  if (doc.contains("outputs")) {
    for (auto it = doc["outputs"].begin(); it != doc["outputs"].end(); ++it) {
      const std::string field = "outputs/" + it.key();
      if (!is_identifier(it.key())) fail(body_file, bs.id, field, "expected a port name: a letter or _, then letters, digits or _");
      for (const auto& in : self.inputs)
        if (in.first == it.key()) fail(body_file, bs.id, field, "'" + it.key() + "' is declared both as an input and an output");
      const PortRef r = resolve_output(inner.superblocks, split_path(it->get<std::string>()), body_file, field);
      require_block(inner, r, body_file, bs.id, field);
      self.outputs.emplace_back(it.key(), prefixed(bs.id, r));
    }
  }

  Flattened out;
  auto scope = std::make_shared<BlockScope>(BlockScope{inner.parameters, inner.directory, inner.file});
  for (auto& b : inner.blocks) {
    b.id = bs.id + "." + b.id;
    if (!b.scope) b.scope = scope;
    out.blocks.push_back(std::move(b));
  }
  for (const auto& l : inner.links) out.links.push_back({prefixed(bs.id, l.from), prefixed(bs.id, l.to), l.index});
  for (auto r : inner.records) {
    if (r.names.empty()) r.names = {r.signal.text()};
    for (auto& n : r.names) n = bs.id + "." + n;
    r.signal = prefixed(bs.id, r.signal);
    out.records.push_back(std::move(r));
  }
  out.superblocks.push_back(std::move(self));
  for (auto sb : inner.superblocks) {
    sb.path = bs.id + "." + sb.path;
    for (auto& [name, targets] : sb.inputs)
      for (auto& t : targets) t = prefixed(bs.id, t);
    for (auto& [name, source] : sb.outputs) source = prefixed(bs.id, source);
    out.superblocks.push_back(std::move(sb));
  }
  return out;
}

// Reads the superblock files nested in a body into it, so that the body travels whole.
void inline_bodies(ojson& doc, const fs::path& directory, const std::string& file, const std::string& path, int depth) {
  if (depth > 32) fail(file, path, "diagram", "superblocks nested more than 32 deep: does a file include itself?");
  if (!doc.contains("blocks") || !doc["blocks"].is_array()) return;
  for (auto& b : doc["blocks"]) {
    if (!b.is_object() || b.value("type", std::string()) != kSuperblockType || !b.contains("diagram")) continue;
    const std::string id = path + "." + b.value("id", std::string("?"));
    SuperblockBody inner = read_superblock_body(b["diagram"], directory, file, id);
    inline_bodies(inner.doc, inner.directory, inner.file, id, depth + 1);
    b["diagram"] = std::move(inner.doc);
  }
}

// A superblock with "remote": one block of kRemoteSuperblockType with the superblock's ports,
// its body inlined with the mask's values (the co-simulation library runs it, here for its
// declarations and in the server).
BlockSpec remote_superblock(const BlockSpec& bs, const DiagramSpec& parent, SuperblockSpec& self) {
  const std::string& pfile = parent.file;
  if (bs.body.is_null())
    fail(pfile, bs.id, "diagram", "a superblock needs a \"diagram\": a file name or an inline diagram object");
  if (bs.sample_time)
    fail(pfile, bs.id, "sample_time", "a superblock takes no sample_time; give its inner blocks their rates (a mask parameter can carry the period)");
  if (!BlockRegistry::global().find(kRemoteSuperblockType))
    fail(pfile, bs.id, "remote", "co-simulation is not available in this program (it serves superblocks through the "
                                 "aeroblocks_cosim library: cosim::install_remote_blocks())");
  SuperblockBody body = read_superblock_body(bs.body, parent.directory, pfile, bs.id);
  ojson& doc = body.doc;
  inline_bodies(doc, body.directory, body.file, bs.id, 0);
  for (const auto& o : apply_mask(bs, parent, doc)) {
    const auto dot = o.name.find('.');
    const std::string inner = o.name.substr(0, dot), rest = o.name.substr(dot + 1);
    ojson* target = nullptr;
    if (doc.contains("blocks") && doc["blocks"].is_array())
      for (auto& b : doc["blocks"])
        if (b.is_object() && b.value("id", std::string()) == inner) target = &b;
    if (!target) fail(pfile, bs.id, "params/" + o.name, "no inner block '" + inner + "'");
    (*target)["params"][rest] = ojson::accept(o.value) ? ojson::parse(o.value) : ojson(o.value);
  }
  BlockSpec out;
  out.id = bs.id;
  out.type = kRemoteSuperblockType;
  out.params = {{"body", doc.dump()}, {"file", body.file}};
  out.remote = bs.remote;
  out.coupling = bs.coupling;
  // Relative data paths of the body resolve beside its file, as when it is flattened.
  out.scope = std::make_shared<BlockScope>(BlockScope{ExpressionEvaluator{}, body.directory, body.file});
  self.path = bs.id;
  self.file = body.file;
  for (const auto& name : body.inputs) self.inputs.emplace_back(name, std::vector<PortRef>{PortRef{bs.id, name}});
  for (const auto& name : body.outputs) self.outputs.emplace_back(name, PortRef{bs.id, name});
  return out;
}

}  // namespace

SuperblockBody read_superblock_body(const ojson& diagram, const fs::path& directory, const std::string& file,
                                    const std::string& block) {
  SuperblockBody body;
  if (diagram.is_string()) {
    const std::string name = diagram.get<std::string>();
    fs::path path = name;
    if (path.is_relative()) path = directory / path;
    path = path.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(path, ec))
      fail(file, block, "diagram", "cannot find the superblock file \"" + name + "\" (looked for " + path.string() + ")");
    body.doc = read_json_file(path);
    body.file = path.string();
    body.directory = path.parent_path();
  } else if (diagram.is_object()) {
    body.doc = diagram;
    if (!body.doc.contains("format")) body.doc["format"] = kDiagramFormat;
    body.file = file;
    body.directory = directory;
  } else {
    fail(file, block, "diagram", "expected a file name or an inline diagram object, got " + diagram.dump());
  }
  if (!body.doc.is_object()) fail(body.file, block, "", "a superblock's body must be a diagram object");
  for (const char* key : {"inputs", "outputs"}) {
    if (!body.doc.contains(key) || !body.doc[key].is_object()) continue;
    for (auto it = body.doc[key].begin(); it != body.doc[key].end(); ++it)
      (std::string(key) == "inputs" ? body.inputs : body.outputs).push_back(it.key());
  }
  return body;
}

const SuperblockSpec* find_superblock(const DiagramSpec& spec, const std::string& path) {
  return find_in(spec.superblocks, path);
}

void expand_superblocks(DiagramSpec& spec) {
  bool any = false;
  for (const auto& b : spec.blocks) {
    if (b.type == kSuperblockType) any = true;
    else if (!b.body.is_null())
      fail(spec.file, b.id, "diagram", "only a block of type \"superblock\" has a \"diagram\" (this one is " + b.type + ")");
  }
  if (!any) return;

  std::vector<BlockSpec> blocks;
  std::vector<LinkSpec> inner_links;
  std::vector<RecordSpec> inner_records;
  std::vector<SuperblockSpec> superblocks;
  std::vector<std::string> remote_ids;
  for (auto& b : spec.blocks) {
    if (b.type != kSuperblockType) {
      blocks.push_back(std::move(b));
      continue;
    }
    if (!b.remote.is_null()) {
      SuperblockSpec self;
      blocks.push_back(remote_superblock(b, spec, self));
      remote_ids.push_back(b.id);
      superblocks.push_back(std::move(self));
      continue;
    }
    Flattened f = flatten(b, spec);
    // Inner blocks take the superblock's place, so the flat order (and with it the state
    // layout and the evaluation order) is that of the same diagram written flat.
    for (auto& ib : f.blocks) blocks.push_back(std::move(ib));
    for (auto& l : f.links) inner_links.push_back(std::move(l));
    for (auto& r : f.records) inner_records.push_back(std::move(r));
    for (auto& s : f.superblocks) superblocks.push_back(std::move(s));
  }

  std::vector<LinkSpec> links;
  for (const auto& l : spec.links) {
    const std::string where = "links/" + std::to_string(l.index);
    const PortRef from = resolve_output(superblocks, l.from, spec.file, where + "/from");
    for (const auto& to : resolve_input(superblocks, l.to, spec.file, where + "/to")) links.push_back({from, to, l.index});
  }
  for (auto& l : inner_links) links.push_back(std::move(l));

  std::vector<RecordSpec> records;
  int index = 0;
  for (auto r : spec.records) {
    // The column keeps the name the user wrote, not the inner port's.
    if (r.names.empty()) r.names = {r.signal.text()};
    for (const auto& id : remote_ids)
      if (split_path(r.signal.text()).block.rfind(id + ".", 0) == 0)
        fail(spec.file, id, "record/" + std::to_string(index),
             "the superblock runs remotely: only its output ports can be recorded, not \"" + r.signal.text() + "\"");
    r.signal = resolve_output(superblocks, r.signal, spec.file, "record/" + std::to_string(index++));
    records.push_back(std::move(r));
  }
  for (auto& r : inner_records) records.push_back(std::move(r));

  spec.blocks = std::move(blocks);
  spec.links = std::move(links);
  spec.records = std::move(records);
  spec.superblocks = std::move(superblocks);
}

}  // namespace aeroblocks
