// Editing a diagram file ("aeroblocks/1") from the command line.
//
// The diagram is held as nlohmann::ordered_json so that the order of blocks and keys is the
// file's own. Every edit is applied to a copy, the copy is validated, and only then does it
// replace the document; so a refused edit changes nothing. Files are written atomically
// (a temporary file in the same directory, then rename) in one canonical layout, so that
// editing a file twice the same way gives the same bytes and a diff shows only the change.
//
// Validation after an edit is structural (types, parameters, ports, one driver per input,
// widths where declared, then the compiler with unconnected inputs allowed): a diagram being
// built may have inputs that are not connected yet. Problems that the file already had
// before the edit do not block the edit (so that an edit can repair a broken file); they
// are reported as notes.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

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

// Reads a JSON file (InputError naming the file and line on a syntax error).
Document read_document(const std::filesystem::path& path);

// Writes `text` to `path` atomically: a temporary file next to it, flushed, then renamed over
// it (keeping the old file's permissions). RunError if that fails; the old file is intact.
void write_atomically(const std::filesystem::path& path, const std::string& text);

// One problem found by validation, already formatted "file: block 'id': field 'f': message".
struct Problem {
  std::string message;
  bool operator==(const Problem& other) const { return message == other.message; }
};

// Structural checks of a whole document, collecting every problem (empty: fine).
std::vector<Problem> check_structure(const Document& doc, const std::string& file);
// Structural checks, then (when they pass) the compiler with unconnected inputs allowed.
std::vector<Problem> validate_document(const Document& doc, const std::string& file);

// A fresh diagram: format, name, time, solver, parameters, empty blocks, links and record.
Document new_document(const std::string& name);

// Identifiers that `set` reads as a section of the file rather than a block.
bool is_reserved_id(const std::string& id);

// The editing verbs on one document. Each throws InputError (naming the file, the block,
// the field and what was expected) and leaves the document unchanged when it refuses.
// Verbs that do more than asked (rm removes links) return what they did, for the user.
class DiagramEditor {
 public:
  DiagramEditor(Document doc, std::string file);

  const Document& document() const { return doc_; }
  const std::string& file() const { return file_; }
  // Problems the document still has after the last edit: ones it had before the edit, which
  // do not block edits (so that a broken file can be repaired).
  const std::vector<Problem>& remaining_problems() const { return remaining_; }

  void add_block(const std::string& type, const std::string& id, const std::vector<std::string>& params,
                 const std::optional<std::string>& sample_time);
  void connect(const std::string& source, const std::string& destination);
  std::string disconnect(const std::string& destination);  // returns the removed link "a.y -> b.u"
  // ID.PARAM=VALUE, ID.sample_time=P[,O], solver.KEY=V, time.KEY=V, output.period=V,
  // name=TEXT, description=TEXT. VALUE null removes a block parameter (its default applies).
  void set(const std::vector<std::string>& assignments);
  std::vector<std::string> remove_block(const std::string& id);  // what else was removed
  std::vector<std::string> rename_block(const std::string& old_id, const std::string& new_id);
  void record(const std::string& signal, const std::optional<std::string>& name);
  void set_parameter(const std::string& assignment);  // NAME=VALUE; VALUE null removes it

 private:
  // Applies `change` to a copy, validates it, and keeps it only if it adds no problem.
  void apply(const std::function<void(Document&)>& change);
  Document& block_of(Document& doc, const std::string& id, const std::string& field) const;

  Document doc_;
  std::string file_;
  // The problems of the document as first loaded: validated only when an edit finds
  // problems, to tell old ones from new ones (most edits of a good file never need it).
  std::optional<std::vector<Problem>> problems_before_;
  std::vector<Problem> remaining_;
};

// The command-line flow: read FILE, run `edit` on an editor, validate, then write FILE
// atomically, or print the result on `out` when dry_run. Notes (what rm removed, problems
// the file still has) go to `notes`.
void edit_file(const std::filesystem::path& path, bool dry_run, std::ostream& out, std::ostream& notes,
               const std::function<void(DiagramEditor&, std::vector<std::string>& notes)>& edit);

// `new FILE --name N`: refuses to overwrite an existing file unless `force`.
void create_file(const std::filesystem::path& path, const std::string& name, bool force, bool dry_run,
                 std::ostream& out);

}  // namespace aeroblocks::edit
