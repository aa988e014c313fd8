// The one way the program reads JSON it did not write itself (diagrams, design targets,
// reference data, --set values, the co-simulation handshake): nesting bounded by
// limits::kMaxJsonDepth before the parser runs, and every failure an InputError that names the
// source and the line in words, without the JSON library's exception prefix.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <string_view>

namespace aeroblocks {

// Throws InputError naming `source` and the line if `text` nests arrays and objects deeper than
// limits::kMaxJsonDepth. A linear scan with no recursion.
void check_json_depth(std::string_view text, const std::string& source);

// The library's exception as an InputError naming `source`: syntax errors with their line and
// column, a number out of the range of a double (1e999) with its line.
[[noreturn]] void throw_json_input_error(std::string_view text, const std::string& source,
                                         const nlohmann::json::exception& e);

template <class Json = nlohmann::ordered_json>
Json parse_json_text(std::string_view text, const std::string& source) {
  check_json_depth(text, source);
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw_json_input_error(text, source, e);
  }
}

// Reads and parses a JSON file (InputError naming the file, and the line on a syntax error).
nlohmann::ordered_json read_json_file(const std::filesystem::path& path);

}  // namespace aeroblocks
