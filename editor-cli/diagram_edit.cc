#include "editor-cli/diagram_edit.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>

#include "runtime/core/errors.h"
#include "runtime/core/params.h"
#include "runtime/core/registry.h"
#include "runtime/graph/superblock.h"
#include "editor-cli/superblock_commands.h"

namespace aeroblocks::edit {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const std::regex& identifier_pattern() {
  static const std::regex re("^[A-Za-z_][A-Za-z0-9_]*$");
  return re;
}
bool is_identifier(const std::string& s) { return std::regex_match(s, identifier_pattern()); }

std::string quoted_list(const std::vector<std::string>& items) {
  std::vector<std::string> q;
  for (const auto& s : items) q.push_back("'" + s + "'");
  return q.empty() ? "none" : join(q);
}

[[noreturn]] void refuse(const std::string& file, const std::string& block, const std::string& field,
                         const std::string& message) {
  throw InputError(ErrorLocation{file, block, field}, message);
}

// ---- values -----------------------------------------------------------------------

double number_or_expression(const Document& v, const ExpressionEvaluator& eval) {
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return eval.evaluate(v.get<std::string>());  // std::invalid_argument
  throw std::invalid_argument("expected a number or an expression string, got " + v.dump());
}

// ---- document helpers ----------------------------------------------------------------

Document& array_member(Document& doc, const char* key) {
  if (!doc.contains(key) || !doc[key].is_array()) doc[key] = Document::array();
  return doc[key];
}

ParamEnvironment environment_of(const Document& doc, const std::string& file) {
  ParamEnvironment env = diagram_param_environment({}, file);
  if (doc.contains("parameters") && doc["parameters"].is_object()) {
    for (auto it = doc["parameters"].begin(); it != doc["parameters"].end(); ++it) {
      try {
        env.expressions.set(it.key(), number_or_expression(*it, env.expressions));
      } catch (const std::invalid_argument&) {
        // reported by validation
      }
    }
  }
  return env;
}

std::vector<std::string> block_ids(const Document& doc) {
  std::vector<std::string> ids;
  if (doc.contains("blocks") && doc["blocks"].is_array())
    for (const auto& b : doc["blocks"])
      if (b.is_object() && b.contains("id") && b["id"].is_string()) ids.push_back(b["id"].get<std::string>());
  return ids;
}

// Builds the block with this id as the file describes it, for its port declarations.
std::unique_ptr<Block> build_block(const Document& doc, const Document& b, const std::string& file) {
  const std::string id = b["id"].get<std::string>();
  if (b.value("type", "") == kSuperblockType) return cli::superblock_port_block(b, file);
  std::optional<SampleTime> st;
  const ParamEnvironment env = environment_of(doc, file);
  if (b.contains("sample_time") && b["sample_time"].is_object() && b["sample_time"].contains("period")) {
    try {
      const double period = number_or_expression(b["sample_time"]["period"], env.expressions);
      const double offset = b["sample_time"].contains("offset")
                                ? number_or_expression(b["sample_time"]["offset"], env.expressions)
                                : 0.0;
      st = SampleTime::discrete(period, offset);
    } catch (const std::invalid_argument& e) {
      refuse(file, id, "sample_time", e.what());
    }
  }
  return instantiate_block(b.value("type", ""), b.value("params", json::object()), env, id, st);
}

void check_new_id(const Document& doc, const std::string& id, const std::string& file) {
  if (!is_identifier(id)) refuse(file, id, "id", "expected a letter or _, then letters, digits or _");
  if (is_reserved_id(id))
    refuse(file, id, "id", "'" + id + "' names a section of the file (`set FILE " + id + ".KEY=V`); choose another id");
  for (const auto& b : doc.value("blocks", Document::array())) {
    if (b.is_object() && b.value("id", "") == id)
      refuse(file, id, "id", "a block with this id already exists (" + b.value("type", std::string("?")) +
                                 "); choose another id, or `rm` it first");
  }
}

std::pair<std::string, std::string> split_assignment(const std::string& text, const std::string& file,
                                                     const std::string& field, const std::string& shape) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) refuse(file, "", field, "expected " + shape + ", got \"" + text + "\"");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

}  // namespace

// ---- public functions --------------------------------------------------------------------

Document new_document(const std::string& name) {
  Document doc = Document::object();
  doc["format"] = "aeroblocks/1";
  doc["name"] = name;
  doc["time"] = {{"start", 0}, {"stop", 10}};
  doc["solver"] = {{"method", "auto"}, {"rtol", 1e-6}, {"atol", 1e-8}};
  doc["parameters"] = Document::object();
  doc["blocks"] = Document::array();
  doc["links"] = Document::array();
  doc["record"] = Document::array();
  return doc;
}

bool is_reserved_id(const std::string& id) {
  return id == "solver" || id == "time" || id == "output" || id == "coupling" || id == "flight";
}

// ---- the editor --------------------------------------------------------------------------

DiagramEditor::DiagramEditor(Document doc, std::string file) : doc_(std::move(doc)), file_(std::move(file)) {}

void DiagramEditor::apply(const std::function<void(Document&)>& change) {
  Document copy = doc_;
  change(copy);
  const auto problems = validate_document(copy, file_);
  if (!problems.empty() && !problems_before_) problems_before_ = validate_document(doc_, file_);
  std::vector<Problem> fresh;
  for (const auto& p : problems)
    if (std::find(problems_before_->begin(), problems_before_->end(), p) == problems_before_->end()) fresh.push_back(p);
  if (!fresh.empty()) {
    std::string message = fresh.front().message;
    if (fresh.size() > 1) message += " (and " + std::to_string(fresh.size() - 1) + " more problems)";
    throw InputError(message);
  }
  doc_ = std::move(copy);
  remaining_ = problems;
}

Document& DiagramEditor::block_of(Document& doc, const std::string& id, const std::string& field) const {
  if (doc.contains("blocks") && doc["blocks"].is_array())
    for (auto& b : doc["blocks"])
      if (b.is_object() && b.value("id", "") == id) return b;
  refuse(file_, id, field, "no block with id '" + id + "'" + did_you_mean(id, block_ids(doc)) +
                               "; blocks: " + quoted_list(block_ids(doc)));
}

void DiagramEditor::add_block(const std::string& type, const std::string& id, const std::vector<std::string>& params,
                              const std::optional<std::string>& sample_time) {
  check_new_id(doc_, id, file_);
  const auto& registry = BlockRegistry::global();
  const auto* entry = registry.find(type);
  if (!entry)
    refuse(file_, id, "type", "unknown block type '" + type + "'" + did_you_mean(type, registry.names()) +
                                  "; `aeroblocks blocks` lists them");
  Document values = Document::object();
  for (const auto& p : params) {
    const auto [name, text] = split_assignment(p, file_, "--param", "NAME=VALUE");
    if (values.contains(name)) refuse(file_, id, name, "given twice");
    values[name] = parse_value(text);
  }
  Document block = Document::object();
  block["id"] = id;
  block["type"] = type;
  block["params"] = values;
  if (sample_time) block["sample_time"] = parse_sample_time(*sample_time, file_, id);
  // Instantiating names the parameter at fault (unknown, ill-typed, out of range, missing).
  Document probe = doc_;
  array_member(probe, "blocks").push_back(block);
  build_block(probe, block, file_);
  apply([&](Document& doc) { array_member(doc, "blocks").push_back(block); });
}

void DiagramEditor::connect(const std::string& source, const std::string& destination) {
  const PortName from = parse_port(source, file_, "SRC.PORT");
  const PortName to = parse_port(destination, file_, "DST.PORT");
  Document& src_json = block_of(doc_, from.block, "SRC.PORT");
  Document& dst_json = block_of(doc_, to.block, "DST.PORT");
  const auto src = build_block(doc_, src_json, file_);
  const auto dst = build_block(doc_, dst_json, file_);
  if (src->output_index(from.port) < 0)
    refuse(file_, from.block, from.port, "no output port '" + from.port + "'" + port_hint(*src, from.port, false) +
                                             " (a link goes from an output to an input)");
  if (dst->input_index(to.port) < 0)
    refuse(file_, to.block, to.port, "no input port '" + to.port + "'" + port_hint(*dst, to.port, true) +
                                         " (a link goes from an output to an input)");
  for (const auto& l : doc_.value("links", Document::array())) {
    if (l.is_object() && l.value("to", "") == to.text())
      refuse(file_, to.block, to.port, "input '" + to.port + "' is already driven by " + l.value("from", std::string("?")) +
                                           "; an input has one driver (`disconnect " + file_ + " " + to.text() + "` first)");
  }
  apply([&](Document& doc) {
    Document link = Document::object();
    link["from"] = from.text();
    link["to"] = to.text();
    array_member(doc, "links").push_back(link);
  });
}

std::string DiagramEditor::disconnect(const std::string& destination) {
  const PortName to = parse_port(destination, file_, "DST.PORT");
  block_of(doc_, to.block, "DST.PORT");
  std::string removed;
  apply([&](Document& doc) {
    auto& links = array_member(doc, "links");
    for (auto it = links.begin(); it != links.end(); ++it) {
      if (it->is_object() && it->value("to", "") == to.text()) {
        removed = it->value("from", std::string("?")) + " -> " + to.text();
        links.erase(it);
        return;
      }
    }
    refuse(file_, to.block, to.port, "input '" + to.port + "' is not connected: there is no link to " + to.text());
  });
  return removed;
}

void DiagramEditor::set(const std::vector<std::string>& assignments) {
  if (assignments.empty()) refuse(file_, "", "", "expected at least one ID.PARAM=VALUE");
  apply([&](Document& doc) {
    for (const auto& a : assignments) {
      const auto [target, text] = split_assignment(a, file_, "set", "ID.PARAM=VALUE (or solver.rtol=1e-8, time.stop=20)");
      const Document value = parse_value(text);
      const auto dot = target.find('.');
      if (dot == std::string::npos) {
        if (target == "name" || target == "description") {
          doc[target] = text;  // free text, never parsed
          continue;
        }
        refuse(file_, "", target, "expected ID.PARAM=VALUE, a section setting such as solver.rtol=1e-8, "
                                  "or name=TEXT; for a diagram parameter use `aeroblocks param " + file_ + " " + a + "`");
      }
      const std::string head = target.substr(0, dot), key = target.substr(dot + 1);
      if (key.empty()) refuse(file_, head, "", "expected a name after '" + head + ".'");
      const auto ids = block_ids(doc);
      const bool is_block = std::find(ids.begin(), ids.end(), head) != ids.end();
      if (!is_block && is_reserved_id(head)) {
        const auto keys = section_settings(head);
        if (std::find(keys.begin(), keys.end(), key) == keys.end())
          refuse(file_, "", target, "unknown setting" + did_you_mean(key, keys) + "; " + head + " has: " + join(keys));
        if (value.is_null()) {
          if (doc.contains(head)) doc[head].erase(key);
          continue;
        }
        if (!doc.contains(head) || !doc[head].is_object()) doc[head] = Document::object();
        const auto names = setting_values(head, key);
        if (!names.empty()) {  // a setting with a fixed set of names (solver.method, coupling.scheme)
          if (std::find(names.begin(), names.end(), text) == names.end())
            refuse(file_, "", target, "expected one of " + join(names) + did_you_mean(text, names));
          doc[head][key] = text;
          continue;
        }
        if (!value.is_number() && !value.is_string())
          refuse(file_, "", target, "expected a number or an expression, got " + text);
        doc[head][key] = value;
        continue;
      }
      Document& b = block_of(doc, head, key);
      if (key == "sample_time") {
        if (value.is_null() || text == "none") b.erase("sample_time");
        else b["sample_time"] = parse_sample_time(text, file_, head);
        continue;
      }
      if (key == "remote") {  // a block member beside params (docs/cosim.md); the schema checks it
        if (value.is_null()) b.erase("remote");
        else b["remote"] = value;
        continue;
      }
      if (key == "id" || key == "type")
        refuse(file_, head, key, key == "id" ? "use `aeroblocks rename FILE OLD NEW` to change an id (it updates links)"
                                             : "a block's type cannot be changed: `rm` it and `add` a new one");
      const std::string type = b.value("type", "");
      const auto* entry = BlockRegistry::global().find(type);
      if (entry) {
        std::vector<std::string> names;
        bool takes_reference = false;
        for (const auto& d : entry->schema.params) {
          names.push_back(d.name);
          takes_reference |= !d.reference_path.empty();
        }
        if (takes_reference) names.push_back(kReferenceParam);
        if (std::find(names.begin(), names.end(), key) == names.end())
          refuse(file_, head, key, "unknown parameter of " + type + did_you_mean(key, names) + "; it takes: " +
                                       (names.empty() ? "no parameters" : join(names)) +
                                       " (and sample_time)");
      }
      if (!b.contains("params") || !b["params"].is_object()) {
        // Keep "params" right after "type", where `add` puts it.
        Document rebuilt = Document::object();
        for (auto it = b.begin(); it != b.end(); ++it) {
          rebuilt[it.key()] = *it;
          if (it.key() == "type") rebuilt["params"] = Document::object();
        }
        if (!rebuilt.contains("params")) rebuilt["params"] = Document::object();
        b = rebuilt;
      }
      if (value.is_null()) b["params"].erase(key);
      else b["params"][key] = value;
    }
  });
}

std::vector<std::string> DiagramEditor::remove_block(const std::string& id) {
  block_of(doc_, id, "id");
  std::vector<std::string> removed;
  apply([&](Document& doc) {
    auto& blocks = array_member(doc, "blocks");
    for (auto it = blocks.begin(); it != blocks.end(); ++it)
      if (it->is_object() && it->value("id", "") == id) {
        blocks.erase(it);
        break;
      }
    auto mentions = [&](const Document& v) {
      return v.is_string() && v.get<std::string>().rfind(id + ".", 0) == 0;
    };
    if (doc.contains("links") && doc["links"].is_array()) {
      Document kept = Document::array();
      for (const auto& l : doc["links"]) {
        if (l.is_object() && (mentions(l.value("from", Document())) || mentions(l.value("to", Document()))))
          removed.push_back("link " + l.value("from", std::string("?")) + " -> " + l.value("to", std::string("?")));
        else kept.push_back(l);
      }
      doc["links"] = kept;
    }
    if (doc.contains("record") && doc["record"].is_array()) {
      Document kept = Document::array();
      for (const auto& r : doc["record"]) {
        if (r.is_object() && mentions(r.value("signal", Document())))
          removed.push_back("record " + r.value("signal", std::string("?")) +
                            (r.contains("name") ? " (" + inline_text(r["name"]) + ")" : ""));
        else kept.push_back(r);
      }
      doc["record"] = kept;
    }
    if (doc.contains("layout") && doc["layout"].is_object() && doc["layout"].contains(id)) {
      doc["layout"].erase(id);
      removed.push_back("layout entry " + id);
    }
  });
  return removed;
}

std::vector<std::string> DiagramEditor::rename_block(const std::string& old_id, const std::string& new_id) {
  block_of(doc_, old_id, "id");
  if (old_id == new_id) refuse(file_, old_id, "id", "the new id is the same as the old one");
  check_new_id(doc_, new_id, file_);
  std::vector<std::string> changed;
  apply([&](Document& doc) {
    block_of(doc, old_id, "id")["id"] = new_id;
    auto rewrite = [&](Document& v) {
      if (v.is_string() && v.get<std::string>().rfind(old_id + ".", 0) == 0) {
        v = new_id + v.get<std::string>().substr(old_id.size());
        return true;
      }
      return false;
    };
    int links = 0, records = 0;
    if (doc.contains("links") && doc["links"].is_array())
      for (auto& l : doc["links"])
        if (l.is_object()) {
          bool touched = false;
          if (l.contains("from")) touched |= rewrite(l["from"]);
          if (l.contains("to")) touched |= rewrite(l["to"]);
          links += touched;
        }
    if (doc.contains("record") && doc["record"].is_array())
      for (auto& r : doc["record"])
        if (r.is_object() && r.contains("signal")) records += rewrite(r["signal"]);
    if (links) changed.push_back(std::to_string(links) + (links == 1 ? " link" : " links"));
    if (records) changed.push_back(std::to_string(records) + (records == 1 ? " record" : " records"));
    if (doc.contains("layout") && doc["layout"].is_object() && doc["layout"].contains(old_id)) {
      Document rebuilt = Document::object();
      for (auto it = doc["layout"].begin(); it != doc["layout"].end(); ++it)
        rebuilt[it.key() == old_id ? new_id : it.key()] = *it;
      doc["layout"] = rebuilt;
      changed.push_back("the layout entry");
    }
  });
  return changed;
}

void DiagramEditor::record(const std::string& signal, const std::optional<std::string>& name) {
  const PortName port = parse_port(signal, file_, "ID.PORT");
  const auto block = build_block(doc_, block_of(doc_, port.block, "ID.PORT"), file_);
  const int out = block->output_index(port.port);
  if (out < 0) refuse(file_, port.block, port.port, "no output port '" + port.port + "'" + port_hint(*block, port.port, false));
  for (const auto& r : doc_.value("record", Document::array()))
    if (r.is_object() && r.value("signal", "") == port.text())
      refuse(file_, port.block, port.port, "already recorded" + (r.contains("name") ? " as " + inline_text(r["name"]) : std::string()));
  Document entry = Document::object();
  entry["signal"] = port.text();
  if (name) {
    if (name->empty()) refuse(file_, port.block, "--name", "expected a name");
    if (name->find(',') == std::string::npos) {
      entry["name"] = *name;
    } else {
      // One name per element: --name h,theta.
      Document names = Document::array();
      std::stringstream in(*name);
      for (std::string part; std::getline(in, part, ',');) names.push_back(part);
      const int width = block->outputs_decl()[out].width;
      if (width >= 0 && static_cast<int>(names.size()) != width)
        refuse(file_, port.block, "--name", std::to_string(names.size()) + " names given for " + port.text() +
                                                ", which has width " + std::to_string(width));
      entry["name"] = names;
    }
  }
  apply([&](Document& doc) { array_member(doc, "record").push_back(entry); });
}

void DiagramEditor::set_parameter(const std::string& assignment) {
  const auto [name, text] = split_assignment(assignment, file_, "param", "NAME=VALUE (e.g. V=114.09 or f=\"2*V\")");
  const std::string field = "parameters/" + name;
  if (!is_identifier(name)) refuse(file_, "", field, "expected a name made of letters, digits and _ (usable in expressions)");
  const Document value = parse_value(text);
  if (!value.is_null() && !value.is_number() && !value.is_string())
    refuse(file_, "", field, "expected a number or an expression over the other parameters, got " + text);
  if (value.is_null() && !(doc_.contains("parameters") && doc_["parameters"].contains(name)))
    refuse(file_, "", field, "there is no parameter '" + name + "' to remove");
  apply([&](Document& doc) {
    if (!doc.contains("parameters") || !doc["parameters"].is_object()) {
      // A new "parameters" section goes before "blocks", where `new` puts it.
      Document rebuilt = Document::object();
      for (auto it = doc.begin(); it != doc.end(); ++it) {
        if (it.key() == "blocks") rebuilt["parameters"] = Document::object();
        rebuilt[it.key()] = *it;
      }
      if (!rebuilt.contains("parameters")) rebuilt["parameters"] = Document::object();
      doc = rebuilt;
    }
    if (value.is_null()) doc["parameters"].erase(name);
    else doc["parameters"][name] = value;
  });
}

// ---- file-level flows --------------------------------------------------------------------

void edit_file(const fs::path& path, bool dry_run, std::ostream& out, std::ostream& notes,
               const std::function<void(DiagramEditor&, std::vector<std::string>& notes)>& edit) {
  DiagramEditor editor(read_document(path), path.string());
  std::vector<std::string> said;
  edit(editor, said);
  const std::string text = format_document(editor.document());
  if (dry_run) out << text;
  else write_atomically(path, text);
  for (const auto& s : said) notes << s << "\n";
  for (const auto& p : editor.remaining_problems())
    notes << "note: the diagram still has a problem: " << p.message << "\n";
}

void create_file(const fs::path& path, const std::string& name, bool force, bool dry_run, std::ostream& out) {
  if (!dry_run && !force && fs::exists(path))
    refuse(path.string(), "", "", "the file exists already (use --force to overwrite it)");
  const std::string text = format_document(new_document(name.empty() ? path.stem().string() : name));
  if (dry_run) out << text;
  else write_atomically(path, text);
}

}  // namespace aeroblocks::edit
