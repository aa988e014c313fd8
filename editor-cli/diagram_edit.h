// Editing a diagram file ("aeroblocks/1") from the command line: the verbs.
//
// Every edit is applied to a copy, the copy is validated (editor-cli/diagram_check.h), and
// only then does it replace the document; so a refused edit changes nothing. Problems that
// the file already had before the edit do not block the edit (so that an edit can repair a
// broken file); they are reported as notes. The file's text side (values, layout, atomic
// writes) is editor-cli/diagram_format.h.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "editor-cli/diagram_check.h"
#include "editor-cli/diagram_format.h"

namespace aeroblocks::edit {

// A fresh diagram: format, name, time, solver, parameters, empty blocks, links and record.
Document new_document(const std::string& name);

// Identifiers that `set` reads as a section of the file rather than a block: time, solver,
// output, coupling.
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
