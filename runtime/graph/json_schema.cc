#include "runtime/graph/json_schema.h"

#include <algorithm>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "runtime/core/params.h"  // did_you_mean

namespace aeroblocks {

using json = nlohmann::json;

namespace {
std::string type_of(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "boolean";
  if (v.is_number_integer() || v.is_number_unsigned()) return "integer";
  if (v.is_number()) return "number";
  if (v.is_string()) return "string";
  if (v.is_array()) return "array";
  return "object";
}

bool has_type(const json& v, const std::string& t) {
  const std::string actual = type_of(v);
  if (t == "number") return actual == "number" || actual == "integer";
  if (t == "integer") return actual == "integer" || (v.is_number_float() && v.get<double>() == static_cast<long long>(v.get<double>()));
  return actual == t;
}

// The "pattern" keyword for the patterns a schema for identifiers needs: optional ^ and $
// anchors, literal and backslash-escaped characters, classes such as [A-Za-z0-9_], each
// optionally followed by *, + or ?. Matched by simulating the automaton over the whole set of
// pattern positions at once: time linear in the string, no recursion (std::regex recursed once
// per character and overflowed the stack on a 50,000-character id). Unsupported syntax is a
// logic_error, found by the tests that load the shipped schema.
class SimplePattern {
 public:
  explicit SimplePattern(const std::string& pattern) {
    std::size_t i = 0;
    if (i < pattern.size() && pattern[i] == '^') anchored_start_ = true, ++i;
    while (i < pattern.size()) {
      if (pattern[i] == '$' && i + 1 == pattern.size()) {
        anchored_end_ = true;
        break;
      }
      Atom atom;
      if (pattern[i] == '[') {
        const std::size_t close = pattern.find(']', i + 1);
        if (close == std::string::npos || close == i + 1) unsupported(pattern);
        for (std::size_t k = i + 1; k < close; ++k) {
          if (k + 2 < close && pattern[k + 1] == '-') {
            for (int c = static_cast<unsigned char>(pattern[k]); c <= static_cast<unsigned char>(pattern[k + 2]); ++c) atom.set[c] = true;
            k += 2;
          } else {
            atom.set[static_cast<unsigned char>(pattern[k])] = true;
          }
        }
        i = close + 1;
      } else if (pattern[i] == '\\' && i + 1 < pattern.size()) {
        atom.set[static_cast<unsigned char>(pattern[i + 1])] = true;
        i += 2;
      } else if (std::string_view("().|{}*+?^$").find(pattern[i]) == std::string_view::npos) {
        atom.set[static_cast<unsigned char>(pattern[i])] = true;
        ++i;
      } else {
        unsupported(pattern);
      }
      if (i < pattern.size() && (pattern[i] == '*' || pattern[i] == '+' || pattern[i] == '?')) {
        if (pattern[i] == '+') atoms_.push_back(atom);  // X+ is X X*
        atom.repeat = pattern[i] == '?' ? Repeat::kOptional : Repeat::kStar;
        ++i;
      }
      atoms_.push_back(atom);
    }
  }

  bool search(const std::string& text) const {
    const std::size_t n = atoms_.size();
    std::vector<char> now(n + 1, 0), next(n + 1, 0);
    auto close_over_skips = [&](std::vector<char>& states) {
      for (std::size_t j = 0; j < n; ++j)
        if (states[j] && atoms_[j].repeat != Repeat::kOne) states[j + 1] = 1;
    };
    now[0] = 1;
    close_over_skips(now);
    for (const char ch : text) {
      if (now[n] && !anchored_end_) return true;
      std::fill(next.begin(), next.end(), 0);
      const auto c = static_cast<unsigned char>(ch);
      for (std::size_t j = 0; j < n; ++j) {
        if (!now[j] || !atoms_[j].set[c]) continue;
        if (atoms_[j].repeat == Repeat::kStar) next[j] = 1;
        next[j + 1] = 1;
      }
      if (!anchored_start_) next[0] = 1;  // a match may start at any position
      close_over_skips(next);
      now.swap(next);
    }
    return now[n] != 0;
  }

 private:
  enum class Repeat { kOne, kOptional, kStar };
  struct Atom {
    std::vector<bool> set = std::vector<bool>(256, false);
    Repeat repeat = Repeat::kOne;
  };
  [[noreturn]] static void unsupported(const std::string& pattern) {
    throw std::logic_error("schema pattern uses syntax the validator does not support: " + pattern);
  }
  std::vector<Atom> atoms_;
  bool anchored_start_ = false, anchored_end_ = false;
};

std::string escape_pointer(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}
}  // namespace

const json& JsonSchema::resolve(const json& schema) const {
  if (!schema.is_object() || !schema.contains("$ref")) return schema;
  const std::string ref = schema.at("$ref").get<std::string>();
  if (ref.rfind("#", 0) != 0) throw std::logic_error("only local $ref is supported: " + ref);
  return resolve(root_.at(json::json_pointer(ref.substr(1))));
}

std::vector<std::string> JsonSchema::member_names(const std::string& pointer) const {
  std::vector<std::string> names;
  const json::json_pointer at(pointer);
  if (!root_.contains(at)) return names;
  const json& s = resolve(root_.at(at));
  if (s.is_object() && s.contains("properties"))
    for (auto it = s.at("properties").begin(); it != s.at("properties").end(); ++it) names.push_back(it.key());
  return names;
}

std::vector<std::string> JsonSchema::enum_values(const std::string& pointer) const {
  std::vector<std::string> values;
  const json::json_pointer at(pointer);
  if (!root_.contains(at)) return values;
  const json& s = resolve(root_.at(at));
  if (s.is_object() && s.contains("enum"))
    for (const auto& v : s.at("enum"))
      if (v.is_string()) values.push_back(v.get<std::string>());
  return values;
}

std::vector<SchemaViolation> JsonSchema::validate(const json& document) const {
  std::vector<SchemaViolation> out;
  check(root_, document, "", out);
  return out;
}

void JsonSchema::check(const json& raw_schema, const json& v, const std::string& where,
                       std::vector<SchemaViolation>& out) const {
  if (!out.empty()) return;  // the first violation is the most useful one
  const json& s = resolve(raw_schema);
  if (s.is_boolean()) {
    if (!s.get<bool>()) out.push_back({where, "is not allowed here"});
    return;
  }
  auto fail = [&](const std::string& message) { out.push_back({where, message}); };

  if (s.contains("type")) {
    const json& t = s.at("type");
    bool ok = false;
    std::string expected;
    if (t.is_string()) {
      ok = has_type(v, t.get<std::string>());
      expected = t.get<std::string>();
    } else {
      for (const auto& one : t) {
        ok = ok || has_type(v, one.get<std::string>());
        expected += (expected.empty() ? "" : " or ") + one.get<std::string>();
      }
    }
    if (!ok) return fail("expected " + expected + ", got " + type_of(v) + " " + v.dump());
  }
  if (s.contains("const") && v != s.at("const")) return fail("expected " + s.at("const").dump() + ", got " + v.dump());
  if (s.contains("enum")) {
    bool found = false;
    for (const auto& e : s.at("enum")) found = found || e == v;
    if (!found) return fail("expected one of " + s.at("enum").dump() + ", got " + v.dump());
  }
  if (v.is_number()) {
    const double x = v.get<double>();
    if (s.contains("minimum") && x < s.at("minimum").get<double>())
      return fail("must be at least " + s.at("minimum").dump() + ", got " + v.dump());
    if (s.contains("exclusiveMinimum") && !(x > s.at("exclusiveMinimum").get<double>()))
      return fail("must be greater than " + s.at("exclusiveMinimum").dump() + ", got " + v.dump());
  }
  if (v.is_string() && s.contains("maxLength") && v.get_ref<const std::string&>().size() > s.at("maxLength").get<std::size_t>()) {
    return fail("expected a string of at most " + s.at("maxLength").dump() + " characters, got " +
                std::to_string(v.get_ref<const std::string&>().size()));
  }
  if (v.is_string() && s.contains("pattern")) {
    if (!SimplePattern(s.at("pattern").get<std::string>()).search(v.get<std::string>()))
      return fail("\"" + v.get<std::string>() + "\" does not match " + s.at("pattern").get<std::string>() +
                  (s.contains("description") ? " (" + s.at("description").get<std::string>() + ")" : ""));
  }
  if (v.is_array()) {
    if (s.contains("minItems") && v.size() < s.at("minItems").get<std::size_t>())
      return fail("expected at least " + s.at("minItems").dump() + " items");
    if (s.contains("items")) {
      for (std::size_t i = 0; i < v.size(); ++i) check(s.at("items"), v[i], where + "/" + std::to_string(i), out);
    }
  }
  if (v.is_object()) {
    if (s.contains("required")) {
      for (const auto& r : s.at("required")) {
        if (!v.contains(r.get<std::string>())) return fail("missing required member \"" + r.get<std::string>() + "\"");
      }
    }
    const json props = s.value("properties", json::object());
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string child = where + "/" + escape_pointer(it.key());
      if (props.contains(it.key())) {
        check(props.at(it.key()), it.value(), child, out);
      } else if (s.contains("additionalProperties")) {
        const json& extra = s.at("additionalProperties");
        if (extra.is_boolean() && !extra.get<bool>()) {
          std::string known;
          std::vector<std::string> names;
          for (auto p = props.begin(); p != props.end(); ++p) {
            known += (known.empty() ? "" : ", ") + p.key();
            names.push_back(p.key());
          }
          return fail("unknown member \"" + it.key() + "\"" + did_you_mean(it.key(), names) + " (expected one of: " + known + ")");
        }
        check(extra, it.value(), child, out);
      }
      if (!out.empty()) return;
    }
  }
  for (const char* key : {"anyOf", "oneOf"}) {
    if (!s.contains(key)) continue;
    int matches = 0;
    std::vector<SchemaViolation> first;
    for (const auto& option : s.at(key)) {
      std::vector<SchemaViolation> trial;
      check(option, v, where, trial);
      if (trial.empty()) ++matches;
      else if (first.empty()) first = trial;
    }
    if (matches == 0) {
      return fail(s.contains("description") ? "expected " + s.at("description").get<std::string>() + ", got " + v.dump()
                                            : first.front().message);
    }
    if (std::string(key) == "oneOf" && matches > 1) return fail("matches more than one alternative");
  }
}

}  // namespace aeroblocks
