// A validator for the subset of JSON Schema (draft 2020-12 keywords) that the diagram
// format's schema uses: type, properties, required, additionalProperties, items, enum,
// const, minimum, exclusiveMinimum, minItems, maxLength, pattern (anchored character classes
// and literals with *, + or ?: matched in linear time, no std::regex), anyOf, oneOf and local
// $ref. Debian packages no C++ JSON Schema validator, and this subset is small; tests check
// the shipped schema against real diagrams and against mutations of them.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace aeroblocks {

struct SchemaViolation {
  std::string pointer;  // JSON pointer into the document, e.g. "/blocks/2/sample_time"
  std::string message;
};

class JsonSchema {
 public:
  explicit JsonSchema(nlohmann::json schema) : root_(std::move(schema)) {}
  // The first violation found, or none (empty pointer and message).
  std::vector<SchemaViolation> validate(const nlohmann::json& document) const;

  // What the schema allows at `pointer` (a JSON pointer into the schema such as
  // "/properties/solver", $ref followed): the member names of that object schema, in the
  // schema's order, and the values of an enum; empty when there is no such thing. The
  // editor's suggestions come from here, so the schema stays the one list of names.
  std::vector<std::string> member_names(const std::string& pointer) const;
  std::vector<std::string> enum_values(const std::string& pointer) const;

 private:
  void check(const nlohmann::json& schema, const nlohmann::json& value, const std::string& where,
             std::vector<SchemaViolation>& out) const;
  const nlohmann::json& resolve(const nlohmann::json& schema) const;

  nlohmann::json root_;
};

// The schema of the "aeroblocks/1" diagram format, shipped as docs/diagram.schema.json and
// compiled into the program.
const JsonSchema& diagram_schema();

}  // namespace aeroblocks
