#include "editor-cli/diagram_format.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include "runtime/core/atomic_file.h"
#include "runtime/core/errors.h"
#include "runtime/core/json_reader.h"

namespace aeroblocks::edit {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

[[noreturn]] void refuse(const std::string& file, const std::string& block, const std::string& field,
                         const std::string& message) {
  throw InputError(ErrorLocation{file, block, field}, message);
}

// ---- canonical formatting ----------------------------------------------------------

constexpr std::size_t kLineWidth = 100;

bool all_scalars(const Document& v) {
  return std::all_of(v.begin(), v.end(), [](const Document& e) { return !e.is_structured(); });
}

// Containers printed on one line when they fit: arrays of numbers and strings, matrices
// (arrays of such arrays), and objects whose values are scalars, arrays of scalars or matrices.
bool may_inline(const Document& v) {
  if (v.empty()) return true;
  if (v.is_array()) {
    return all_scalars(v) ||
           std::all_of(v.begin(), v.end(), [](const Document& e) { return e.is_array() && all_scalars(e); });
  }
  const auto matrix = [](const Document& e) {
    return std::all_of(e.begin(), e.end(), [](const Document& row) { return row.is_array() && all_scalars(row); });
  };
  return std::all_of(v.begin(), v.end(), [&](const Document& e) {
    return !e.is_structured() || (e.is_array() && (all_scalars(e) || matrix(e)));
  });
}

}  // namespace

std::string inline_text(const Document& v) {
  if (!v.is_structured()) return v.dump();
  if (v.empty()) return v.is_array() ? "[]" : "{}";
  std::string out = v.is_array() ? "[" : "{";
  bool first = true;
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (!first) out += ", ";
    first = false;
    if (v.is_object()) out += json(it.key()).dump() + ": ";
    out += inline_text(*it);
  }
  return out + (v.is_array() ? "]" : "}");
}

namespace {

void write_value(const Document& v, std::size_t indent, std::size_t prefix, bool allow_inline, std::string& out) {
  if (!v.is_structured()) {
    out += v.dump();
    return;
  }
  if (v.empty() || (allow_inline && may_inline(v))) {
    const std::string text = inline_text(v);
    if (v.empty() || indent + prefix + text.size() + 1 <= kLineWidth) {
      out += text;
      return;
    }
  }
  const std::string pad(indent + 2, ' ');
  out += v.is_array() ? "[\n" : "{\n";
  bool first = true;
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (!first) out += ",\n";
    first = false;
    out += pad;
    std::size_t key_width = 0;
    if (v.is_object()) {
      const std::string key = json(it.key()).dump() + ": ";
      out += key;
      key_width = key.size();
    }
    // A block is always spread over lines, so that editing one of its members changes
    // one line and the blocks of a file look alike.
    const bool is_block = indent == 2 && v.is_array() && it->is_object() && it->contains("type");
    write_value(*it, indent + 2, key_width, !is_block, out);
  }
  out += "\n" + std::string(indent, ' ') + (v.is_array() ? "]" : "}");
}

}  // namespace

PortName parse_port(const std::string& text, const std::string& file, const std::string& field) {
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size() || text.find('.', dot + 1) != std::string::npos)
    refuse(file, "", field, "expected BLOCK.PORT (e.g. gain.y), got \"" + text + "\"");
  return {text.substr(0, dot), text.substr(dot + 1)};
}

Document parse_value(const std::string& text) {
  check_json_depth(text, "the value");
  try {
    return Document::parse(text);
  } catch (const json::exception&) {
    return text;
  }
}

Document parse_sample_time(const std::string& text, const std::string& file, const std::string& block) {
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == ',') parts.emplace_back();
    else if (c != ' ') parts.back() += c;
  }
  if (parts.empty() || parts.size() > 2 || parts[0].empty() || (parts.size() == 2 && parts[1].empty()))
    refuse(file, block, "sample_time", "expected PERIOD or PERIOD,OFFSET in seconds (e.g. 0.005 or 0.01,0.002), got \"" + text + "\"");
  Document st = Document::object();
  const char* names[] = {"period", "offset"};
  for (std::size_t i = 0; i < parts.size(); ++i) {
    Document v = parse_value(parts[i]);
    if (!v.is_number() && !v.is_string())
      refuse(file, block, std::string("sample_time/") + names[i], "expected a number or an expression, got " + parts[i]);
    st[names[i]] = v;
  }
  if (st["period"].is_number() && !(st["period"].get<double>() > 0))
    refuse(file, block, "sample_time/period", "expected a positive period in seconds");
  if (st.contains("offset") && st["offset"].is_number() && st["period"].is_number()) {
    const double o = st["offset"].get<double>(), p = st["period"].get<double>();
    if (o < 0 || o >= p) refuse(file, block, "sample_time/offset", "expected 0 <= offset < period");
  }
  return st;
}

std::string format_document(const Document& doc) {
  std::string out;
  write_value(doc, 0, 0, false, out);
  return out + "\n";
}

Document read_document(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(path.string(), "", "", "cannot open the file (create one with `aeroblocks new " + path.string() + "`)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_json_text(buffer.str(), path.string());
}

void write_atomically(const fs::path& path, const std::string& text) { write_file_atomically(path, text); }

}  // namespace aeroblocks::edit
