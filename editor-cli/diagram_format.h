// The text side of a diagram file ("aeroblocks/1") for the editor: command-line values, port
// names, reading, the canonical layout, and atomic writes.
//
// The diagram is held as nlohmann::ordered_json so that the order of blocks and keys is the
// file's own. Files are written atomically (a temporary file in the same directory, then
// rename) in one canonical layout, so that editing a file twice the same way gives the same
// bytes and a diff shows only the change.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace aeroblocks::edit {

using Document = nlohmann::ordered_json;

// "a.y" -> {"a", "y"}; InputError naming `field` unless it is BLOCK.PORT.
struct PortName {
  std::string block;
  std::string port;
  std::string text() const { return block + "." + port; }
};
PortName parse_port(const std::string& text, const std::string& file, const std::string& field);

// A command-line value: JSON when it is valid JSON (numbers, [arrays], true/false, "quoted"),
// otherwise the text itself as a string (expressions such as 2*pi*f, names).
Document parse_value(const std::string& text);

// "P" or "P,OFFSET", each a number or an expression: {"period": P[, "offset": OFFSET]}.
Document parse_sample_time(const std::string& text, const std::string& file, const std::string& block);

// The canonical text of a diagram: two-space indent; arrays of numbers, small matrices and
// objects of plain values (links, records, sample times) kept on one line when they fit in
// 100 columns; a trailing newline. Numbers print as nlohmann::json prints them.
std::string format_document(const Document& doc);
// A value on one line, as the canonical layout writes small containers (for messages).
std::string inline_text(const Document& value);

// Reads a JSON file (InputError naming the file and line on a syntax error).
Document read_document(const std::filesystem::path& path);

// Writes `text` to `path` atomically: a temporary file next to it, flushed, then renamed over
// it (keeping the old file's permissions). RunError if that fails; the old file is intact.
void write_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace aeroblocks::edit
