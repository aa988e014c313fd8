#include "cosim/remote_superblock.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <functional>

#include "cosim/protocol.h"
#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"
#include "runtime/core/params.h"
#include "runtime/graph/diagram_spec.h"
#include "runtime/graph/superblock.h"

namespace aeroblocks::cosim {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace {

constexpr const char* kPortSourcePrefix = "superblock_input_";
constexpr std::uint64_t kEveryRate = ~std::uint64_t{0};  // a due mask: every discrete block

// "a.b.y" -> {"a.b", "y"}
PortRef split(const std::string& text) {
  const auto dot = text.rfind('.');
  if (dot == std::string::npos) return {text, ""};
  return {text.substr(0, dot), text.substr(dot + 1)};
}

}  // namespace

void register_remote_superblock_block() {
  if (BlockRegistry::global().find(kRemoteSuperblockType)) return;
  BlockRegistry::global().add(RemoteSuperblockBody::schema(), [](const BlockConfig& config) {
    return std::unique_ptr<Block>(new RemoteSuperblockBody(config));
  });
}

BlockSchema RemoteSuperblockBody::schema() {
  BlockSchema s;
  s.type = kRemoteSuperblockType;
  s.summary = "the body of a superblock with \"remote\", run as one block (written by the loader, not by hand)";
  s.description =
      "A superblock with a \"remote\" member becomes this block: its body, inlined whole, travels in the "
      "co-simulation handshake and runs in the server; at each call every inner block's outputs are "
      "evaluated in the body's order, then its discrete updates applied (docs/cosim.md).";
  s.params = {string_param("body", "the superblock's body: an inline diagram (JSON text) with its mask values"),
              string_param("file", "the file the body was read from (for messages)") | with_default("")};
  s.sample_time = "the body's one discrete rate, else inherited";
  return s;
}

RemoteSuperblockBody::RemoteSuperblockBody(const BlockConfig& config)
    : Block(kRemoteSuperblockType), id_(config.id), env_(config.params.environment()) {
  file_ = config.params.string("file");
  if (file_.empty()) file_ = env_.file;
  // In a server the client's file name is for messages only: no data resolves beside it.
  if (env_.data_dirs_only) file_ = std::filesystem::path(file_).filename().string();
  try {
    body_ = ojson::parse(config.params.string("body"));
  } catch (const ojson::exception& e) {
    throw InputError(ErrorLocation{env_.file, id_, "body"}, std::string("the body is not valid JSON: ") + e.what());
  }
  if (!body_.is_object()) throw InputError(ErrorLocation{env_.file, id_, "body"}, "expected a diagram object");

  // What a server may be made to open: no superblock file and no data path, only bare data
  // names found in its data directories (the rule of single remote blocks). The client sends
  // its bodies inlined, so a file reference here is a hostile or broken client.
  std::function<void(ojson&, const std::string&)> check = [&](ojson& doc, const std::string& prefix) {
    if (!doc.contains("blocks") || !doc["blocks"].is_array()) return;
    for (auto& b : doc["blocks"]) {
      if (!b.is_object()) continue;
      const std::string inner = prefix + b.value("id", std::string("?"));
      if (b.contains("remote") && !b["remote"].is_null())
        refuse(inner, "a block inside a remote superblock cannot be remote itself: remove its \"remote\"");
      if (b.contains("diagram")) {
        if (!b["diagram"].is_object())
          refuse(inner, "a remote superblock's body arrives inline; a nested superblock file (" + b["diagram"].dump() +
                            ") is not opened");
        check(b["diagram"], inner + ".");
      }
      if (!env_.data_dirs_only || !b.contains("params") || !b["params"].is_object()) continue;
      // The reference file, and any free-text parameter naming a file (the CFD block's airfoil):
      // a bare name of a data file here becomes its full path; a path is refused; other text
      // (a NACA designation, a choice) stays as it is.
      const auto* entry = BlockRegistry::global().find(b.value("type", std::string()));
      for (auto it = b["params"].begin(); it != b["params"].end(); ++it) {
        const bool reference = it.key() == kReferenceParam;
        bool text = false;
        if (entry)
          for (const auto& decl : entry->schema.params)
            if (decl.name == it.key() && decl.kind == ParamKind::kString) text = it->is_string();
        if (!reference && !text) continue;
        const std::string name = it->is_string() ? it->get<std::string>() : it->dump();
        const std::filesystem::path p(name);
        const bool bare = it->is_string() && !name.empty() && p == p.filename() && name.front() != '.' &&
                          name.find('\\') == std::string::npos;
        std::filesystem::path found;
        if (bare) {
          for (const auto& dir : env_.data_dirs) {
            std::error_code ec;
            if (found.empty() && std::filesystem::is_regular_file(dir / p, ec)) found = dir / p;
            if (found.empty() && p.extension().empty() && std::filesystem::is_regular_file(dir / (name + ".json"), ec))
              found = dir / (name + ".json");
          }
        }
        if (!found.empty()) *it = found.string();  // the server's own file, by its full path
        else if (reference || !bare)
          refuse(inner, (reference ? "reference data '" : "data file '") + name +
                            "' is not available on this server: name a data file of its data directory (such as "
                            "\"bact\"), not a path");
      }
    }
  };
  check(body_, "");

  for (const char* key : {"inputs", "outputs"}) {
    if (!body_.contains(key)) continue;
    if (!body_[key].is_object()) throw InputError(ErrorLocation{file_, id_, key}, "expected an object of ports");
    for (auto it = body_[key].begin(); it != body_[key].end(); ++it) {
      if (std::string(key) == "inputs") {
        input_names_.push_back(it.key());
        std::vector<std::string> targets;
        if (it->is_string()) targets.push_back(it->get<std::string>());
        else if (it->is_array())
          for (const auto& t : *it) targets.push_back(t.is_string() ? t.get<std::string>() : t.dump());
        input_targets_.push_back(targets);
        declare_input(it.key());
      } else {
        output_names_.push_back(it.key());
        output_sources_.push_back(it->is_string() ? it->get<std::string>() : it->dump());
        // Every output may depend on every input: the body's paths are known only after it is compiled.
        declare_output(it.key(), kInheritWidth, Feedthrough::kAll);
      }
    }
  }
  declare_sample_time(SampleTime::inherited());
}

RemoteSuperblockBody::~RemoteSuperblockBody() = default;

void RemoteSuperblockBody::refuse(const std::string& inner, const std::string& message) const {
  throw InputError(ErrorLocation{file_, id_, "remote"},
                   "superblock '" + id_ + "' cannot run remotely: " + (inner.empty() ? "" : "its block '" + id_ + "." + inner + "': ") + message);
}

void RemoteSuperblockBody::on_input_widths(std::span<const int> widths) {
  // The body as a diagram of its own: one constant source per input port (its signal is
  // overwritten with the port's values and it is never evaluated), linked to the inner inputs.
  context_.reset();  // it refers to the body compiled before, if any
  ojson doc = body_;
  doc.erase("record");
  doc.erase("output");
  doc.erase("time");
  doc.erase("inputs");
  doc.erase("outputs");
  if (!doc.contains("format")) doc["format"] = kDiagramFormat;
  if (!doc.contains("links")) doc["links"] = ojson::array();
  for (std::size_t i = 0; i < input_names_.size(); ++i) {
    const std::string src = kPortSourcePrefix + input_names_[i];
    doc["blocks"].push_back({{"id", src}, {"type", "source.constant"}, {"params", {{"value", std::vector<double>(widths[i], 0.0)}}}});
    for (const auto& t : input_targets_[i]) doc["links"].push_back({{"from", src + ".y"}, {"to", t}});
  }
  try {
    DiagramSpec spec = parse_diagram(doc, file_);
    std::vector<PortRef> outs;
    for (const auto& text : output_sources_) {
      PortRef r = split(text);
      if (const SuperblockSpec* sb = find_superblock(spec, r.block))
        for (const auto& [name, inner] : sb->outputs)
          if (name == r.port) r = inner;
      outs.push_back(r);
    }
    // Inner parameters as each block resolves them (text such as reference names and paths
    // left out: they name files, which differ between the sides by design).
    json inner = json::array();
    ParamEnvironment base = diagram_param_environment(spec.parameters, spec.file);
    base.diagram_dir = spec.directory;
    for (const auto& bs : spec.blocks) {
      const auto* entry = BlockRegistry::global().find(bs.type);
      if (bs.id.rfind(kPortSourcePrefix, 0) == 0 || !entry) continue;  // the compiler reports an unknown type
      ParamEnvironment env = base;
      if (bs.scope) {
        env.expressions = bs.scope->parameters;
        env.diagram_dir = bs.scope->directory;
        env.file = bs.scope->file;
      }
      json resolved = Params(entry->schema.params, bs.params, env, bs.id).resolved();
      for (auto it = resolved.begin(); it != resolved.end();) it = it->is_string() ? resolved.erase(it) : std::next(it);
      inner.push_back({{"id", bs.id}, {"type", bs.type}, {"params", resolved}});
    }
    body_hash_ = parameter_hash(inner);
    diagram_ = compile_diagram(std::move(spec));
    output_signal_.clear();
    for (std::size_t o = 0; o < outs.size(); ++o) {
      const int b = diagram_->find_block(outs[o].block);
      const int port = b < 0 ? -1 : diagram_->blocks[b].block->output_index(outs[o].port);
      if (port < 0) refuse("", "its output '" + output_names_[o] + "' names no inner output (" + output_sources_[o] + ")");
      output_signal_.push_back(diagram_->blocks[b].output_signal[port]);
      set_output_width(static_cast<int>(o), diagram_->blocks[b].output_width[port]);
    }
  } catch (const InputError& e) {
    ErrorLocation where = e.where();
    where.block = where.block.empty() ? id_ : id_ + "." + where.block;
    if (where.file.empty()) where.file = file_;
    throw InputError(where, e.bare_message());
  }

  // What runs here: no continuous states (the client's solver integrates those), one rate.
  const CompiledDiagram& d = *diagram_;
  port_source_.assign(input_names_.size(), -1);
  skip_.assign(d.blocks.size(), 0);
  for (std::size_t i = 0; i < input_names_.size(); ++i) {
    port_source_[i] = d.find_block(kPortSourcePrefix + input_names_[i]);
    skip_[port_source_[i]] = 1;
  }
  int discrete_block = -1;
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const auto& cb = d.blocks[b];
    if (skip_[b]) continue;
    if (cb.nx > 0)
      refuse(cb.id, "it has continuous states, which only the client's solver integrates; make it discrete, or remove "
                    "\"remote\" from the superblock (or give \"remote\" to its discrete blocks one by one)");
    if (cb.nzc > 0) refuse(cb.id, "it has zero-crossing surfaces, which only the client's solver locates; remove \"remote\" from the superblock");
    if (cb.kind == RateKind::kContinuous)
      refuse(cb.id, "it runs at the continuous rate; give it the body's sample_time, or remove \"remote\" from the superblock");
    if (cb.kind == RateKind::kDiscrete) {
      if (d.rates.size() > 1 && cb.rate_mask != 1u) {
        // Name this block against the first block of the first rate.
        std::string first;
        for (const auto& other : d.blocks)
          if (other.kind == RateKind::kDiscrete && other.rate_mask == 1u && first.empty()) first = other.id;
        refuse(cb.id, "the body has " + std::to_string(d.rates.size()) + " discrete rates: this block's period " +
                          significant(d.rates[std::countr_zero(cb.rate_mask)].period_seconds, 10) + " s, that of block '" + id_ +
                          "." + first + "' " + significant(d.rates[0].period_seconds, 10) +
                          " s; a remote superblock runs at one rate: give its blocks one sample_time, or remove \"remote\"");
      }
      discrete_block = static_cast<int>(b);
    }
  }
  if (discrete_block >= 0) {
    // A stateless block that reads an input port without a discrete block between takes the
    // rate of the port's driver outside (continuous, say) when flattened; run here it would be
    // evaluated only at the body's hits and held between them.
    std::vector<int> owner(d.signal_size, -1);
    for (std::size_t b = 0; b < d.blocks.size(); ++b)
      for (std::size_t o = 0; o < d.blocks[b].output_signal.size(); ++o)
        for (int k = 0; k < d.blocks[b].output_width[o]; ++k) owner[d.blocks[b].output_signal[o] + k] = static_cast<int>(b);
    std::vector<char> follows_input(skip_);
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t b = 0; b < d.blocks.size(); ++b) {
        if (follows_input[b] || d.blocks[b].kind == RateKind::kDiscrete) continue;
        for (int sig : d.blocks[b].input_signal)
          if (sig >= 0 && owner[sig] >= 0 && follows_input[owner[sig]]) {
            follows_input[b] = 1;
            changed = true;
            break;
          }
      }
    }
    for (std::size_t b = 0; b < d.blocks.size(); ++b)
      if (follows_input[b] && !skip_[b])
        refuse(d.blocks[b].id, "it reads an input port of the superblock without a discrete block between, so it would "
                               "take the outside driver's rate, but a remote superblock runs only at its body's rate (" +
                                   significant(d.rates[0].period_seconds, 10) +
                                   " s); sample the input first (discrete.zoh), or remove \"remote\"");
    declare_sample_time(SampleTime::discrete(d.rates[0].period_seconds, d.rates[0].offset_seconds));
  }

  evaluated_.assign(d.blocks.size(), 1);
  for (std::size_t b = 0; b < d.blocks.size(); ++b) evaluated_[b] = !skip_[b];
  context_ = std::make_unique<DiagramContext>(*diagram_);
  int nu = 0;
  for (int w : widths) nu += w;
  last_u_.assign(nu, 0.0);
}

void RemoteSuperblockBody::initialize() {
  if (!context_) throw RunError("superblock '" + id_ + "': initialize() before its input widths were known");
  for (auto& cb : diagram_->blocks) cb.block->initialize();
  context_->set_initial_state();
  // Every call evaluates the whole schedule, constant blocks included: nothing to prime here.
  std::fill(context_->signals.begin(), context_->signals.end(), 0.0);
}

void RemoteSuperblockBody::evaluate(double t, const double* const* u, bool integrating) const {
  const CompiledDiagram& d = *diagram_;
  for (std::size_t i = 0, at = 0; i < port_source_.size(); ++i) {
    const auto& src = d.blocks[port_source_[i]];
    const int w = src.output_width[0];
    std::copy_n(u[i], w, context_->signals.data() + src.output_signal[0]);
    std::copy_n(u[i], w, last_u_.data() + at);
    at += w;
  }
  context_->outputs_of(t, context_->x.data(), evaluated_, integrating);
}

void RemoteSuperblockBody::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  evaluate(ctx.t, ctx.u, ctx.integrating);
  for (std::size_t o = 0; o < output_signal_.size(); ++o)
    std::copy_n(context_->signals.data() + output_signal_[o], y.y_width[o], y.y[o]);
}

void RemoteSuperblockBody::discrete_update(const BlockContext& ctx, std::span<double>) {
  // The inner signals are those of the last evaluation unless the inputs changed since.
  bool same = true;
  for (std::size_t i = 0, at = 0; i < port_source_.size() && same; ++i) {
    const int w = diagram_->blocks[port_source_[i]].output_width[0];
    same = std::memcmp(ctx.u[i], last_u_.data() + at, sizeof(double) * w) == 0;
    at += w;
  }
  if (!same) evaluate(ctx.t, ctx.u, false);
  // The body has one discrete rate; its port sources are constant, so never due.
  context_->compute_discrete_update(ctx.t, kEveryRate);
}

void RemoteSuperblockBody::commit_discrete_update() { context_->apply_discrete_update(kEveryRate); }

void RemoteSuperblockBody::finish() {
  if (!diagram_) return;
  for (auto& cb : diagram_->blocks) cb.block->finish();
}

}  // namespace aeroblocks::cosim
