// Every `aeroblocks` command that README.md and docs/*.md show is run, in the order of its page,
// and must succeed; where the page quotes what a command prints, the output must contain it.
//
// A command is a line of an indented (4 spaces) or fenced code block that starts with
// `aeroblocks ` or `./build/aeroblocks ` (a line ending in `\` continues on the next; a trailing
// `# comment` is dropped). Synopses (a `[` or an upper-case placeholder such as DIAGRAM.json or
// NAME=VALUE) are not run. Each page runs in its own scratch folder holding links to the tree's
// diagrams/, data/ and bench/ (so outputs such as --out docs/img/compare land in the scratch
// folder, never in the tree); `/tmp/` in a command is that folder too.
//
// Run times are kept small: `run`, `compare` and `sweep` get `--stop 0.2` (a larger --stop is
// cut to 0.2) unless the block is marked `full`. Markup, an HTML comment on its own line before
// a code block, applies to that block (several directives separated by ";"):
//
//   <!-- docs-test: skip -->                  the block is not run (say why in the page)
//   <!-- docs-test: skip serve -->            its `aeroblocks serve` lines are not run
//   <!-- docs-test: replace DIAGRAM.json diagrams/bact_open_loop.json -->   text substitution
//   <!-- docs-test: full -->                  stop times as written
//   <!-- docs-test: expect flutter at V = 108.659927 -->   the block's output contains the text
//   <!-- docs-test: slow -->                  run only by docs_slow_tests (label slow)
//
// Figures that depend on the machine (wall times, memory) are not given an `expect`.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/support/paths.h"
#include "tests/support/scratch.h"

namespace aeroblocks {
namespace {

namespace fs = std::filesystem;

struct Command {
  int line = 0;
  std::string text;  // as written, joined over continuation lines
};

struct Block {
  int line = 0;
  std::vector<Command> commands;
  std::vector<std::string> skip_commands;  // subcommand names not to run
  std::vector<std::pair<std::string, std::string>> replacements;
  std::vector<std::string> expects;
  bool skip = false, full = false, slow = false;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

void apply_directives(const std::string& text, Block& b) {
  std::stringstream parts(text);
  for (std::string part; std::getline(parts, part, ';');) {
    part = trim(part);
    const auto space = part.find(' ');
    const std::string verb = part.substr(0, space), rest = space == std::string::npos ? "" : trim(part.substr(space));
    if (verb == "skip" && rest.empty()) b.skip = true;
    else if (verb == "skip") b.skip_commands.push_back(rest);
    else if (verb == "full") b.full = true;
    else if (verb == "slow") b.slow = true;
    else if (verb == "expect") b.expects.push_back(rest);
    else if (verb == "replace") {
      const auto sp = rest.find(' ');
      b.replacements.emplace_back(rest.substr(0, sp), sp == std::string::npos ? "" : trim(rest.substr(sp)));
    } else {
      ADD_FAILURE() << "unknown docs-test directive '" << verb << "'";
    }
  }
}

// The code blocks of a Markdown page with their commands and markup.
std::vector<Block> blocks_of(const fs::path& page) {
  std::ifstream in(page);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::vector<Block> blocks;
  Block pending;  // markup waiting for its block
  bool have_pending = false, fenced = false, in_block = false;
  auto close = [&] {
    if (in_block) {
      blocks.push_back(pending);
      pending = Block{};
      have_pending = false;
    }
    in_block = false;
  };
  const std::regex markup(R"(^\s*<!--\s*docs-test:(.*)-->\s*$)");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    std::smatch m;
    if (!fenced && std::regex_match(l, m, markup)) {
      close();
      apply_directives(m[1].str(), pending);
      have_pending = true;
      continue;
    }
    if (trim(l).rfind("```", 0) == 0) {
      if (fenced) {
        fenced = false;
        close();
      } else {
        close();
        fenced = true;
        in_block = true;
        pending.line = static_cast<int>(i) + 1;
      }
      continue;
    }
    const bool indented = !fenced && l.rfind("    ", 0) == 0;
    if (!fenced && !indented) {
      if (!trim(l).empty()) close();
      continue;
    }
    if (!in_block) {
      in_block = true;
      pending.line = static_cast<int>(i) + 1;
    }
    std::string text = trim(l);
    if (text.rfind("aeroblocks ", 0) != 0 && text.rfind("./build/aeroblocks ", 0) != 0) continue;
    Command c{static_cast<int>(i) + 1, ""};
    while (!text.empty() && text.back() == '\\' && i + 1 < lines.size()) {
      c.text += trim(text.substr(0, text.size() - 1)) + " ";
      text = trim(lines[++i]);
    }
    c.text += text;
    pending.commands.push_back(c);
  }
  close();
  (void)have_pending;
  blocks.erase(std::remove_if(blocks.begin(), blocks.end(), [](const Block& b) { return b.commands.empty(); }), blocks.end());
  return blocks;
}

// Drops a trailing "# comment" outside quotes.
std::string without_comment(const std::string& s) {
  bool single = false, dbl = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\'' && !dbl) single = !single;
    else if (s[i] == '"' && !single) dbl = !dbl;
    else if (s[i] == '#' && !single && !dbl && (i == 0 || s[i - 1] == ' ')) return trim(s.substr(0, i));
  }
  return trim(s);
}

// A synopsis: an optional part in brackets (" [--grid", " [C.json ...]") or a placeholder
// (DIAGRAM.json, NAME=VALUE, TYPE, FILE) outside quotes.
bool is_synopsis(const std::string& s) {
  std::string bare;  // without quoted text ("value=[0, 0, 0]", a --title)
  char quote = 0;
  for (char c : s) {
    if (quote) quote = c == quote ? 0 : quote;
    else if (c == '"' || c == '\'') quote = c;
    else bare += c;
  }
  static const std::regex optional(R"( \[(-|[A-Z]|\.\.\.))");
  static const std::regex placeholder(R"((^|[ =])([A-Z][A-Z0-9_]*\.(json|csv|png|svg)|NAME=VALUE|TYPE|FILE)( |$))");
  return std::regex_search(bare, optional) || std::regex_search(bare, placeholder);
}

std::string subcommand_of(const std::string& s) {
  std::stringstream in(s);
  std::string program, sub;
  in >> program >> sub;
  return sub;
}

// --stop 0.2 for the commands that simulate (cut a larger one).
std::string shortened(const std::string& s) {
  const std::string sub = subcommand_of(s);
  if (sub != "run" && sub != "compare" && sub != "sweep") return s;
  static const std::regex stop(R"(--stop(=| )([0-9.eE+-]+))");
  std::smatch m;
  if (std::regex_search(s, m, stop)) {
    if (std::stod(m[2].str()) <= 0.2) return s;
    return std::regex_replace(s, stop, "--stop 0.2");
  }
  return s + " --stop 0.2";
}

struct Outcome {
  int code;
  std::string output;
};

Outcome shell(const std::string& command, const fs::path& dir) {
  const auto log = dir / ".docs_test_output.txt";
  const std::string cmd = "cd '" + dir.string() + "' && (" + command + ") >'" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1,
          std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>())};
}

// Runs the page's commands; `slow_pass`: only the blocks marked slow, else only the others.
void run_page(const std::string& relative, bool slow_pass) {
  const fs::path source = testing::source_dir();
  const fs::path page = source / relative;
  ASSERT_TRUE(fs::exists(page)) << page;
  const fs::path dir = testing::scratch_path("docs_" + fs::path(relative).stem().string());
  fs::remove_all(dir);
  fs::create_directories(dir / "docs");
  for (const char* linked : {"diagrams", "data", "bench"})
    if (fs::exists(source / linked)) fs::create_directory_symlink(source / linked, dir / linked);
  int ran = 0;
  for (const Block& b : blocks_of(page)) {
    if (b.skip || b.slow != slow_pass) continue;
    std::string output;
    for (const Command& c : b.commands) {
      std::string text = without_comment(c.text);
      for (const auto& [from, to] : b.replacements)
        for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
          text.replace(at, from.size(), to);
      const std::string sub = subcommand_of(text);
      if (std::find(b.skip_commands.begin(), b.skip_commands.end(), sub) != b.skip_commands.end()) continue;
      if (is_synopsis(text) || text.find('&') != std::string::npos) continue;
      if (!b.full) text = shortened(text);
      std::string command = text.substr(text.find("aeroblocks ") + 11);
      for (std::size_t at = command.find("/tmp/"); at != std::string::npos; at = command.find("/tmp/", at + 1))
        command.replace(at, 5, dir.string() + "/");
      SCOPED_TRACE(relative + ":" + std::to_string(c.line) + ": aeroblocks " + command);
      const Outcome o = shell(testing::aeroblocks_binary() + " " + command, dir);
      // A build without Qt cannot draw what a page asks for by name: that is not the page's fault.
      if (o.code != 0 && o.output.find("plotting needs Qt 6") != std::string::npos) continue;
      EXPECT_EQ(o.code, 0) << o.output;
      output += o.output;
      ++ran;
    }
    for (const auto& e : b.expects)
      EXPECT_NE(output.find(e), std::string::npos)
          << relative << ":" << b.line << ": the page quotes \"" << e << "\"; the commands printed:\n" << output;
  }
  ::testing::Test::RecordProperty("commands_run", ran);
}

#ifndef AEROBLOCKS_DOCS_SLOW
constexpr bool kSlowPass = false;
#else
constexpr bool kSlowPass = true;
#endif

class DocsCommands : public ::testing::TestWithParam<std::string> {};

TEST_P(DocsCommands, EveryCommandShownSucceedsAndPrintsWhatThePageQuotes) { run_page(GetParam(), kSlowPass); }

// Not yet here: docs/editor.md (its sweep runs on the half-built wing.json), docs/cosim.md (its
// `serve` blocks run until stopped) and docs/superblocks.md (its `dot --png` writes into docs/img
// from the scratch folder): each needs markup first.
INSTANTIATE_TEST_SUITE_P(Pages, DocsCommands,
                         ::testing::Values("README.md", "docs/analysis.md", "docs/aeroservo.md", "docs/blocks.md",
                                           "docs/cfd.md", "docs/compare.md", "docs/performance.md",
                                           "docs/semantics.md", "docs/python.md", "docs/bact_model.md",
                                           "docs/editor.md", "docs/cosim.md", "docs/superblocks.md", "docs/fmi.md",
                                           "docs/rans.md"),
                         [](const auto& info) {
                           std::string name = fs::path(info.param).stem().string();
                           std::replace(name.begin(), name.end(), '.', '_');
                           return name;
                         });

TEST(DocsMarkup, CommandsAndDirectivesAreFound) {
  // The parser against a page written here: continuation lines, comments, fenced and
  // indented blocks, markup, synopses.
  const auto page = testing::scratch_path("markup.md");
  std::ofstream(page) << "Text.\n\n<!-- docs-test: expect 42; replace X.json diagrams/a.json -->\n"
                         "    aeroblocks run X.json \\\n        --stop 5   # a comment\n    aeroblocks validate FILE\n\n"
                         "```\n./build/aeroblocks flutter diagrams/b.json --sweep V=1:2:0.5\n```\n";
  const auto blocks = blocks_of(page);
  ASSERT_EQ(blocks.size(), 2u);
  ASSERT_EQ(blocks[0].commands.size(), 2u);
  EXPECT_EQ(without_comment(blocks[0].commands[0].text), "aeroblocks run X.json --stop 5");
  EXPECT_EQ(blocks[0].expects, std::vector<std::string>{"42"});
  ASSERT_EQ(blocks[0].replacements.size(), 1u);
  EXPECT_TRUE(is_synopsis(blocks[0].commands[1].text));
  EXPECT_FALSE(is_synopsis("aeroblocks run diagrams/bact_open_loop.json --set V=110"));
  EXPECT_FALSE(is_synopsis("aeroblocks add wing.json source.constant --id flap --param \"value=[0, 0, 0]\""));
  EXPECT_FALSE(is_synopsis("aeroblocks compare a.json b.json --title \"analog vs digital PI loop\""));
  EXPECT_TRUE(is_synopsis("aeroblocks compare A.json B.json [C.json ...] [--stop T]"));
  EXPECT_EQ(shortened("aeroblocks run x.json --stop 5"), "aeroblocks run x.json --stop 0.2");
  EXPECT_EQ(shortened("aeroblocks compare a.json b.json"), "aeroblocks compare a.json b.json --stop 0.2");
  EXPECT_EQ(blocks[1].commands[0].text, "./build/aeroblocks flutter diagrams/b.json --sweep V=1:2:0.5");
  EXPECT_TRUE(blocks[1].expects.empty());  // markup applies to the next block only
}

}  // namespace
}  // namespace aeroblocks
