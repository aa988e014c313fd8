#include "editor-cli/describe.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"
#include "runtime/core/params.h"
#include "runtime/core/registry.h"
#include "runtime/core/build_paths.h"

namespace aeroblocks::cli {

namespace {


std::string range_text(const ParamDecl& d) {
  const bool low = std::isfinite(d.min), high = std::isfinite(d.max);
  if (!low && !high) return "";
  return std::string(low && !d.min_exclusive ? "[" : "(") + significant(d.min, 10) + ", " + significant(d.max, 10) +
         (high ? "]" : ")");
}

// The schema documents numbered ports with a trailing '*' ("u*" for u1, u2, ...).
std::string port_doc(const std::vector<PortDoc>& docs, const std::string& name) {
  for (const auto& d : docs)
    if (d.name == name) return d.doc;
  for (const auto& d : docs) {
    if (!d.name.empty() && d.name.back() == '*' && name.rfind(d.name.substr(0, d.name.size() - 1), 0) == 0)
      return d.doc;
  }
  return "";
}

std::unique_ptr<Block> build_example(const BlockRegistry::Entry& entry, const std::optional<SampleTime>& st) {
  const ParamEnvironment env = diagram_param_environment({}, "<describe>");
  return instantiate_block(entry.schema.type, entry.schema.example_params, env, "example", st);
}

std::string width_text(int width, int example) {
  if (width >= 0) return std::to_string(width);
  return example >= 0 ? "inherited (" + std::to_string(example) + " with 1-wide inputs)" : "inherited";
}

// Words of `text` on lines of at most `width` columns, each indented by `indent`.
std::string wrap(const std::string& text, std::size_t indent, std::size_t width) {
  std::istringstream words(text);
  std::string out, line, word;
  while (words >> word) {
    if (!line.empty() && indent + line.size() + 1 + word.size() > width) {
      out += std::string(indent, ' ') + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += std::string(indent, ' ') + line + "\n";
  return out;
}

std::string join_names(const std::vector<std::string>& names, const std::string& quote) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + quote + n + quote;
  return out;
}

std::string pad(const std::string& s, std::size_t n) { return s.size() >= n ? s + " " : s + std::string(n - s.size(), ' '); }

}  // namespace

BlockDescription describe_block(const std::string& type) {
  const auto& registry = BlockRegistry::global();
  const auto* entry = registry.find(type);
  if (!entry)
    throw InputError(ErrorLocation{"", "", "TYPE"}, "unknown block type '" + type + "'" +
                                                        did_you_mean(type, registry.names()) +
                                                        "; `aeroblocks blocks` lists them");
  const BlockSchema& schema = entry->schema;
  BlockDescription d;
  d.type = schema.type;
  d.aliases = registry.aliases_of(schema.type);
  d.summary = schema.summary;
  d.description = schema.description;
  d.sample_time_doc = schema.sample_time;
  d.example_params = schema.example_params;
  for (const auto& p : schema.params) {
    ParamDescription pd;
    pd.name = p.name;
    pd.kind = to_string(p.kind);
    pd.unit = p.unit;
    pd.doc = p.doc;
    pd.range = range_text(p);
    pd.reference = p.reference_path;
    pd.choices = p.choices;
    if (p.default_value) pd.default_value = *p.default_value;
    pd.required = !p.default_value;
    d.params.push_back(pd);
  }

  // The declarations come from a real block: first as the example parameters give it, then,
  // for a discrete block that needs a period, with one.
  std::unique_ptr<Block> block;
  std::optional<SampleTime> st;
  try {
    block = build_example(*entry, st);
  } catch (const InputError& e) {
    if (e.where().field.rfind("sample_time", 0) == 0) {
      st = SampleTime::discrete(0.01);
      try {
        block = build_example(*entry, st);
        d.example_note = "the example was given sample_time {\"period\": 0.01}";
      } catch (const std::exception& e2) {
        d.example_error = e2.what();
      }
    } else {
      d.example_error = e.what();
    }
  } catch (const std::exception& e) {
    d.example_error = e.what();
  }
  if (!block) return d;

  // Output widths that follow the inputs: shown for 1-wide inputs, on a second instance.
  std::vector<int> example_out;
  std::unique_ptr<Block> probe;
  bool any_inherited = false;
  try {
    probe = build_example(*entry, st);
    std::vector<int> widths;
    for (std::size_t i = 0; i < probe->inputs().size(); ++i) {
      if (probe->inputs()[i].width < 0) {
        probe->resolve_input_width(static_cast<int>(i), 1);
        any_inherited = true;
      }
      widths.push_back(probe->inputs()[i].width);
    }
    probe->on_input_widths(widths);
    for (const auto& o : probe->outputs_decl()) example_out.push_back(o.width);
  } catch (const std::exception&) {
    example_out.clear();
    probe.reset();
  }

  for (const auto& in : block->inputs())
    d.inputs.push_back({in.name, in.width, in.width >= 0 ? in.width : 1, port_doc(schema.inputs, in.name), {}});
  for (std::size_t o = 0; o < block->outputs_decl().size(); ++o) {
    const auto& out = block->outputs_decl()[o];
    PortDescription pd{out.name, out.width, o < example_out.size() ? example_out[o] : -1,
                       port_doc(schema.outputs, out.name), {}};
    for (std::size_t i = 0; i < block->inputs().size(); ++i)
      if (block->output_depends_on(static_cast<int>(o), static_cast<int>(i))) pd.feedthrough.push_back(block->inputs()[i].name);
    d.outputs.push_back(pd);
  }
  d.declared_sample_time = block->sample_time().describe();
  // States may be sized from the input widths (a scalar x0 takes the input's width).
  const Block& sized = probe ? *probe : *block;
  if (probe && any_inherited &&
      (probe->num_continuous_states() != block->num_continuous_states() ||
       probe->num_discrete_states() != block->num_discrete_states() ||
       probe->num_zero_crossings() != block->num_zero_crossings() || probe->num_modes() != block->num_modes()))
    d.states_note = "with 1-wide inputs";
  d.continuous_states = sized.num_continuous_states();
  d.discrete_states = sized.num_discrete_states();
  d.zero_crossings = sized.num_zero_crossings();
  d.modes = sized.num_modes();
  d.linear_time_invariant = block->is_linear_time_invariant();
  return d;
}

std::string block_list_text() {
  const auto& registry = BlockRegistry::global();
  std::ostringstream s;
  for (const auto& type : registry.types()) {
    const auto& schema = registry.find(type)->schema;
    s << type << "  " << schema.summary << "\n";
    const auto aliases = registry.aliases_of(type);
    if (!aliases.empty()) s << "    also named: " << join_names(aliases, "") << " (the same block)\n";
    std::string ins, outs;
    for (const auto& p : schema.inputs) ins += (ins.empty() ? "" : ", ") + p.name;
    for (const auto& p : schema.outputs) outs += (outs.empty() ? "" : ", ") + p.name;
    s << "    in: " << (ins.empty() ? "-" : ins) << "   out: " << (outs.empty() ? "-" : outs) << "   sample time: "
      << (schema.sample_time.empty() ? "inherited" : schema.sample_time) << "\n";
    std::string params;
    for (const auto& p : schema.params) {
      params += (params.empty() ? "" : ", ") + p.name;
      if (!p.unit.empty() && p.unit != "-") params += " [" + p.unit + "]";
      if (p.default_value) params += "=" + p.default_value->dump();
    }
    s << "    params: " << (params.empty() ? "-" : params) << "\n";
  }
  return s.str();
}

std::string describe_text(const BlockDescription& d) {
  std::ostringstream s;
  s << d.type << ": " << d.summary << "\n";
  if (!d.aliases.empty()) s << "Also named: " << join_names(d.aliases, "") << " (the same block)\n";
  if (!d.description.empty()) s << "\n" << wrap(d.description, 2, 92);
  s << "\nParameters:";
  if (d.params.empty()) s << " none";
  s << "\n";
  std::size_t name_w = 4, kind_w = 4;
  for (const auto& p : d.params) {
    name_w = std::max(name_w, p.name.size());
    kind_w = std::max(kind_w, p.kind.size());
  }
  for (const auto& p : d.params) {
    s << "  " << pad(p.name, name_w + 2) << pad(p.kind, kind_w + 2)
      << pad(p.required ? (p.reference.empty() ? "required" : "from reference")
                        : p.default_value.is_null() ? "optional" : "default " + p.default_value.dump(),
             18)
      << p.doc << "\n";
    std::vector<std::string> extra;
    if (!p.unit.empty()) extra.push_back("unit " + p.unit);
    if (!p.range.empty()) extra.push_back("range " + p.range);
    if (!p.choices.empty()) {
      std::string c;
      for (const auto& x : p.choices) c += (c.empty() ? "" : ", ") + ("\"" + x + "\"");
      extra.push_back("one of " + c);
    }
    if (!p.reference.empty()) extra.push_back("if not given: reference file at " + p.reference);
    if (!extra.empty()) {
      s << "  " << std::string(name_w + 2, ' ');
      for (std::size_t i = 0; i < extra.size(); ++i) s << (i ? "; " : "") << extra[i];
      s << "\n";
    }
  }
  if (!d.example_error.empty()) {
    s << "\n(the example parameters do not build a block: " << d.example_error << ")\n";
    return s.str();
  }
  auto ports = [&](const char* title, const std::vector<PortDescription>& list, bool outputs) {
    s << "\n" << title << ":";
    if (list.empty()) s << " none";
    s << "\n";
    std::size_t w = 4;
    for (const auto& p : list) w = std::max(w, p.name.size());
    for (const auto& p : list) {
      s << "  " << pad(p.name, w + 2) << "width " << width_text(p.width, p.example_width);
      if (outputs) {
        std::string ft;
        for (const auto& f : p.feedthrough) ft += (ft.empty() ? "" : ", ") + f;
        s << "; " << (ft.empty() ? "no direct feedthrough" : "direct feedthrough from " + ft);
      }
      s << "\n";
      if (!p.doc.empty()) s << "  " << std::string(w + 2, ' ') << p.doc << "\n";
    }
  };
  ports("Inputs", d.inputs, false);
  ports("Outputs", d.outputs, true);
  s << "\nSample time: " << d.sample_time_doc << " (the example declares: " << d.declared_sample_time << ")\n";
  s << "States: " << d.continuous_states << " continuous, " << d.discrete_states << " discrete; zero crossings: "
    << d.zero_crossings << "; modes: " << d.modes << (d.states_note.empty() ? "" : " (" + d.states_note + ")") << "\n";
  s << "Linear time-invariant: " << (d.linear_time_invariant ? "yes" : "no") << "\n";
  s << "Example parameters: " << d.example_params.dump() << (d.example_note.empty() ? "" : " (" + d.example_note + ")")
    << "\n";
  return s.str();
}

std::string describe_markdown(const BlockDescription& d) {
  std::ostringstream s;
  auto cell = [](std::string text) {
    std::string out;
    for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  s << "### `" << d.type << "`\n\n" << d.summary << "\n\n";
  if (!d.aliases.empty()) s << "Also named " << join_names(d.aliases, "`") << " (the same block).\n\n";
  if (!d.description.empty()) s << d.description << "\n\n";
  if (!d.params.empty()) {
    s << "| parameter | kind | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& p : d.params) {
      std::string range = p.range;
      if (!p.choices.empty()) {
        for (const auto& c : p.choices) range += (range.empty() ? "" : ", ") + ("`" + c + "`");
      }
      s << "| `" << p.name << "` | " << p.kind << " | " << cell(p.unit) << " | "
        << (p.required ? (p.reference.empty() ? "required" : "reference `" + p.reference + "`")
            : p.default_value.is_null() ? "optional"
                                        : "`" + cell(p.default_value.dump()) + "`")
        << " | " << cell(range) << " | " << cell(p.doc) << " |\n";
    }
    s << "\n";
  }
  if (d.example_error.empty()) {
    s << "| port | direction | width | feedthrough | meaning |\n|---|---|---|---|---|\n";
    for (const auto& p : d.inputs)
      s << "| `" << p.name << "` | in | " << width_text(p.width, p.example_width) << " | | " << cell(p.doc) << " |\n";
    for (const auto& p : d.outputs) {
      std::string ft;
      for (const auto& f : p.feedthrough) ft += (ft.empty() ? "" : ", ") + f;
      s << "| `" << p.name << "` | out | " << width_text(p.width, p.example_width) << " | " << (ft.empty() ? "none" : ft)
        << " | " << cell(p.doc) << " |\n";
    }
    s << "\nSample time: " << d.sample_time_doc << ". States: " << d.continuous_states << " continuous, "
      << d.discrete_states << " discrete; " << d.zero_crossings << " zero crossings"
      << (d.linear_time_invariant ? "; linear time-invariant" : "") << ".\n\n";
  }
  return s.str();
}

nlohmann::json describe_json(const BlockDescription& d) {
  using nlohmann::json;
  json params = json::array();
  for (const auto& p : d.params) {
    json j = {{"name", p.name}, {"kind", p.kind}, {"doc", p.doc}};
    if (!p.unit.empty()) j["unit"] = p.unit;
    if (!p.default_value.is_null()) j["default"] = p.default_value;
    else if (p.required && p.reference.empty()) j["required"] = true;
    if (!p.range.empty()) j["range"] = p.range;
    if (!p.choices.empty()) j["choices"] = p.choices;
    if (!p.reference.empty()) j["reference"] = p.reference;
    params.push_back(j);
  }
  auto ports = [](const std::vector<PortDescription>& list, bool outputs) {
    json a = json::array();
    for (const auto& p : list) {
      json j = {{"name", p.name}, {"width", p.width >= 0 ? json(p.width) : json("inherited")}, {"doc", p.doc}};
      if (p.width < 0 && p.example_width >= 0) j["width_with_1_wide_inputs"] = p.example_width;
      if (outputs) j["feedthrough"] = p.feedthrough;
      a.push_back(j);
    }
    return a;
  };
  json j = {{"type", d.type}, {"summary", d.summary}, {"description", d.description}, {"parameters", params},
            {"sample_time", d.sample_time_doc}, {"example_params", d.example_params}};
  if (!d.aliases.empty()) j["aliases"] = d.aliases;
  if (!d.example_error.empty()) {
    j["example_error"] = d.example_error;
    return j;
  }
  j["inputs"] = ports(d.inputs, false);
  j["outputs"] = ports(d.outputs, true);
  j["declared_sample_time"] = d.declared_sample_time;
  j["continuous_states"] = d.continuous_states;
  j["discrete_states"] = d.discrete_states;
  j["zero_crossings"] = d.zero_crossings;
  j["modes"] = d.modes;
  if (!d.states_note.empty()) j["states_note"] = d.states_note;
  j["linear_time_invariant"] = d.linear_time_invariant;
  return j;
}

std::string describe_hierarchy(const DiagramSpec& spec) {
  if (spec.superblocks.empty()) return "";
  std::ostringstream out;
  out << "\nSuperblocks:\n";
  for (const auto& sb : spec.superblocks) {
    const auto depth = std::count(sb.path.begin(), sb.path.end(), '.');
    const std::string indent(2 + 2 * static_cast<std::size_t>(depth), ' ');
    const std::string prefix = sb.path + ".";
    const auto blocks = std::count_if(spec.blocks.begin(), spec.blocks.end(),
                                      [&](const BlockSpec& b) { return b.id.rfind(prefix, 0) == 0; });
    out << indent << sb.path << " (" << (sb.file == spec.file ? "inline" : sb.file) << "): " << blocks << " blocks\n";
    for (const auto& [name, targets] : sb.inputs) {
      out << indent << "  in  " << name << " -> ";
      for (std::size_t i = 0; i < targets.size(); ++i) out << (i ? ", " : "") << targets[i].text();
      out << "\n";
    }
    for (const auto& [name, source] : sb.outputs) out << indent << "  out " << name << " <- " << source.text() << "\n";
  }
  return out.str();
}

}  // namespace aeroblocks::cli
