// The diagram-editing commands: new, add, connect, disconnect, set, rm, rename, record,
// param; and the inspection commands describe and dot. Each edit validates the result and
// writes the file atomically, or prints it with --dry-run; a refusal is an InputError
// (exit 2) and leaves the file as it was.
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "editor-cli/commands.h"
#include "editor-cli/describe.h"
#include "editor-cli/diagram_edit.h"
#include "editor-cli/dot.h"
#include "runtime/core/errors.h"
#include "runtime/core/registry.h"

namespace aeroblocks::cli {

namespace {

struct EditArgs {
  std::string file;
  bool dry_run = false;
};

CLI::App* edit_command(CLI::App& app, const std::string& name, const std::string& help, EditArgs& args) {
  auto* sub = app.add_subcommand(name, help);
  sub->add_option("FILE", args.file, "the diagram file (JSON, format aeroblocks/1)")->required();
  sub->add_flag("--dry-run", args.dry_run, "print the resulting diagram instead of writing the file");
  return sub;
}

// Runs one edit: notes on stdout, or on stderr with --dry-run (stdout then holds the JSON).
void run_edit(const EditArgs& args, const std::string& done,
              const std::function<void(edit::DiagramEditor&, std::vector<std::string>&)>& edit) {
  std::ostream& notes = args.dry_run ? std::cerr : std::cout;
  edit::edit_file(args.file, args.dry_run, std::cout, notes, edit);
  if (!args.dry_run && !done.empty()) std::cout << done << "\n";
}

}  // namespace

void add_edit_commands(CLI::App& app) {
  {
    auto args = std::make_shared<EditArgs>();
    auto name = std::make_shared<std::string>();
    auto force = std::make_shared<bool>(false);
    auto* sub = edit_command(app, "new", "create an empty, valid diagram", *args);
    sub->add_option("--name", *name, "the diagram's name (default: the file name without .json)");
    sub->add_flag("--force", *force, "overwrite an existing file");
    sub->callback([args, name, force] {
      edit::create_file(args->file, *name, *force, args->dry_run, std::cout);
      if (!args->dry_run) std::cout << "created " << args->file << "\n";
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto type = std::make_shared<std::string>();
    auto id = std::make_shared<std::string>();
    auto params = std::make_shared<std::vector<std::string>>();
    auto sample_time = std::make_shared<std::string>();
    auto* sub = edit_command(app, "add", "add a block: add FILE TYPE --id ID [--param k=v ...] [--sample-time P[,OFFSET]]", *args);
    sub->add_option("TYPE", *type, "the block type, e.g. math.gain (`aeroblocks blocks` lists them)")->required();
    sub->add_option("--id", *id, "the new block's id (letters, digits, _)")->required();
    sub->add_option("--param,-p", *params, "a parameter NAME=VALUE (VALUE: JSON, or an expression such as 2*pi*f)");
    sub->add_option("--sample-time", *sample_time, "PERIOD or PERIOD,OFFSET in seconds (discrete blocks need one)");
    sub->callback([args, type, id, params, sample_time] {
      run_edit(*args, "added block " + *id + " (" + *type + ") to " + args->file,
               [&](edit::DiagramEditor& e, std::vector<std::string>&) {
                 e.add_block(*type, *id, *params,
                             sample_time->empty() ? std::nullopt : std::optional<std::string>(*sample_time));
               });
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto src = std::make_shared<std::string>();
    auto dst = std::make_shared<std::string>();
    auto* sub = edit_command(app, "connect", "link an output to an input: connect FILE SRC.PORT DST.PORT", *args);
    sub->add_option("SRC.PORT", *src, "the driving output, e.g. gain.y")->required();
    sub->add_option("DST.PORT", *dst, "the driven input, e.g. plant.u")->required();
    sub->callback([args, src, dst] {
      run_edit(*args, "connected " + *src + " -> " + *dst,
               [&](edit::DiagramEditor& e, std::vector<std::string>&) { e.connect(*src, *dst); });
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto dst = std::make_shared<std::string>();
    auto* sub = edit_command(app, "disconnect", "remove the link into an input: disconnect FILE DST.PORT", *args);
    sub->add_option("DST.PORT", *dst, "the driven input, e.g. plant.u")->required();
    sub->callback([args, dst] {
      run_edit(*args, "", [&](edit::DiagramEditor& e, std::vector<std::string>& notes) {
        notes.push_back("removed link " + e.disconnect(*dst));
      });
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto assignments = std::make_shared<std::vector<std::string>>();
    auto* sub = edit_command(app, "set",
                             "set block parameters and settings: set FILE ID.PARAM=VALUE ... (also ID.sample_time=P[,O], "
                             "solver.rtol=1e-8, time.stop=20, output.period=0.01, name=TEXT; VALUE null removes)",
                             *args);
    sub->add_option("ASSIGNMENTS", *assignments, "ID.PARAM=VALUE ...")->required();
    sub->callback([args, assignments] {
      run_edit(*args, "set " + std::to_string(assignments->size()) + (assignments->size() == 1 ? " value" : " values") +
                          " in " + args->file,
               [&](edit::DiagramEditor& e, std::vector<std::string>&) { e.set(*assignments); });
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto id = std::make_shared<std::string>();
    auto* sub = edit_command(app, "rm", "remove a block with its links and records: rm FILE ID", *args);
    sub->add_option("ID", *id, "the block to remove")->required();
    sub->callback([args, id] {
      run_edit(*args, "", [&](edit::DiagramEditor& e, std::vector<std::string>& notes) {
        const auto removed = e.remove_block(*id);
        notes.push_back("removed block " + *id);
        for (const auto& r : removed) notes.push_back("removed " + r);
      });
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto old_id = std::make_shared<std::string>();
    auto new_id = std::make_shared<std::string>();
    auto* sub = edit_command(app, "rename", "rename a block, updating links and records: rename FILE OLD NEW", *args);
    sub->add_option("OLD", *old_id, "the block's id")->required();
    sub->add_option("NEW", *new_id, "its new id")->required();
    sub->callback([args, old_id, new_id] {
      run_edit(*args, "", [&](edit::DiagramEditor& e, std::vector<std::string>& notes) {
        const auto changed = e.rename_block(*old_id, *new_id);
        std::string s = "renamed " + *old_id + " to " + *new_id;
        for (std::size_t i = 0; i < changed.size(); ++i) s += (i ? ", " : "; updated ") + changed[i];
        notes.push_back(s);
      });
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto signal = std::make_shared<std::string>();
    auto name = std::make_shared<std::string>();
    auto* sub = edit_command(app, "record", "record an output signal: record FILE ID.PORT [--name N]", *args);
    sub->add_option("ID.PORT", *signal, "the output to record, e.g. wing.q")->required();
    sub->add_option("--name", *name, "its CSV column name; for a vector, one per element: --name h,theta");
    sub->callback([args, signal, name] {
      run_edit(*args, "recording " + *signal + (name->empty() ? "" : " as " + *name), [&](edit::DiagramEditor& e, std::vector<std::string>&) {
        e.record(*signal, name->empty() ? std::nullopt : std::optional<std::string>(*name));
      });
    });
  }
  {
    auto args = std::make_shared<EditArgs>();
    auto assignment = std::make_shared<std::string>();
    auto* sub = edit_command(app, "param", "set a diagram parameter: param FILE NAME=VALUE (VALUE a number or an expression; null removes)", *args);
    sub->add_option("NAME=VALUE", *assignment, "e.g. V=114.09 or omega=2*pi*f")->required();
    sub->callback([args, assignment] {
      run_edit(*args, "set parameter " + *assignment, [&](edit::DiagramEditor& e, std::vector<std::string>&) {
        e.set_parameter(*assignment);
      });
    });
  }
  {
    auto types = std::make_shared<std::vector<std::string>>();
    auto as_json = std::make_shared<bool>(false);
    auto markdown = std::make_shared<bool>(false);
    auto* sub = app.add_subcommand("describe", "describe block types: ports, widths, parameters, sample time, feedthrough");
    sub->add_option("TYPE", *types, "block types (none: every type)");
    sub->add_flag("--json", *as_json, "print JSON");
    sub->add_flag("--markdown", *markdown, "print Markdown (for documentation)");
    sub->callback([types, as_json, markdown] {
      std::vector<std::string> list = *types;
      if (list.empty()) list = BlockRegistry::global().types();
      nlohmann::json all = nlohmann::json::array();
      for (std::size_t i = 0; i < list.size(); ++i) {
        const auto d = describe_block(list[i]);
        if (*as_json) all.push_back(describe_json(d));
        else if (*markdown) std::cout << describe_markdown(d);
        else std::cout << (i ? "\n" : "") << describe_text(d);
      }
      if (*as_json) std::cout << (list.size() == 1 ? all[0] : all).dump(2) << "\n";
    });
  }
  {
    auto file = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto png = std::make_shared<std::string>();
    auto declared = std::make_shared<bool>(false);
    auto* sub = app.add_subcommand("dot", "write the diagram as Graphviz DOT, blocks coloured by sample rate");
    sub->add_option("FILE", *file, "the diagram file")->required();
    sub->add_option("-o,--out", *out, "write the DOT text here (default: print it, unless --png)");
    sub->add_option("--png", *png, "render a PNG with Graphviz (Debian package graphviz)");
    sub->add_flag("--declared", *declared, "colour by the declared sample times, not the compiler's resolved rates");
    sub->callback([file, out, png, declared] {
      const auto doc = edit::read_document(*file);
      const auto rates = *declared ? declared_rates(doc, *file) : resolved_rates(doc, *file);
      const std::string text = diagram_to_dot(doc, *file, rates);
      if (!out->empty()) {
        std::ofstream o(*out);
        o << text;
        if (!o) throw RunError("cannot write " + *out);
      }
      if (!png->empty()) {
        render_dot_png(text, *png);
        std::cout << "wrote " << *png << "\n";
      }
      if (out->empty() && png->empty()) std::cout << text;
    });
  }
}

}  // namespace aeroblocks::cli
