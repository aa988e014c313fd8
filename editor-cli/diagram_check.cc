#include "editor-cli/diagram_check.h"

#include <algorithm>

#include "runtime/core/block.h"
#include "runtime/core/errors.h"
#include "runtime/core/params.h"
#include "runtime/graph/compiler.h"
#include "runtime/graph/diagram_spec.h"
#include "runtime/graph/json_schema.h"

namespace aeroblocks::edit {

std::vector<Problem> validate_document(const Document& doc, const std::string& file) {
  try {
    compile_diagram(parse_diagram(doc, file), CompileOptions{.allow_unconnected_inputs = true});
    return {};
  } catch (const InputError& e) {
    return {Problem{e.what()}};
  } catch (const std::exception& e) {
    return {Problem{ErrorLocation{file, "", ""}.format(std::string("the compiler failed: ") + e.what())}};
  }
}

std::vector<std::string> section_settings(const std::string& section) {
  return diagram_schema().member_names("/properties/" + section);
}

std::vector<std::string> setting_values(const std::string& section, const std::string& setting) {
  return diagram_schema().enum_values("/properties/" + section + "/properties/" + setting);
}

std::string port_hint(const Block& b, const std::string& name, bool input) {
  std::vector<std::string> same, other;
  for (const auto& p : b.inputs()) (input ? same : other).push_back(p.name);
  for (const auto& p : b.outputs_decl()) (input ? other : same).push_back(p.name);
  std::string hint = did_you_mean(name, same);
  if (std::find(other.begin(), other.end(), name) != other.end())
    hint += std::string("; '") + name + "' is an " + (input ? "output" : "input");
  return hint + "; " + (input ? "inputs" : "outputs") + " of " + b.type() + ": " + (same.empty() ? "none" : join(same));
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace aeroblocks::edit
