// Whether a diagram being edited is sound, and the names the editor suggests from.
//
// There is one definition of a valid diagram: the format's JSON Schema and the parser
// (runtime/graph/diagram_spec) and the compiler (runtime/graph/compiler). Validation while
// editing is exactly those, with the one allowance an unfinished diagram needs: inputs that
// are not connected yet (and the widths they would give). The section and value names the
// `set` verb suggests are read from the schema, never kept in a second list.
#pragma once

#include <string>
#include <vector>

#include "editor-cli/diagram_format.h"

namespace aeroblocks {
class Block;
}

namespace aeroblocks::edit {

// One problem found by validation, already formatted "file: block 'id': field 'f': message".
struct Problem {
  std::string message;
  bool operator==(const Problem& other) const { return message == other.message; }
};

// The schema, the parser and the compiler with unconnected inputs allowed; the first problem
// they find (empty: fine).
std::vector<Problem> validate_document(const Document& doc, const std::string& file);

// The settings of a section of the file ("time", "solver", "output", "coupling") and the
// values a setting with a fixed set of names takes (solver.method), as the schema gives them.
std::vector<std::string> section_settings(const std::string& section);
std::vector<std::string> setting_values(const std::string& section, const std::string& setting);

// "; inputs of math.gain: u" with the closest name, and a note when `name` is a port of the
// other direction: the tail of a "no input port 'x'" message.
std::string port_hint(const Block& block, const std::string& name, bool input);

// "a, b, c".
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");

}  // namespace aeroblocks::edit
