// `describe`: generated from the schema and from a block built with the example parameters.
// The expectations are what each block's equations imply (hand-derived), so a description
// that drifted from the block would fail.
#include "editor-cli/describe.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "edit_support.h"
#include "runtime/core/errors.h"
#include "runtime/core/json_reader.h"
#include "runtime/core/registry.h"
#include "runtime/graph/compiler.h"
#include "tests/support/paths.h"

using namespace aeroblocks;
using namespace aeroblocks::cli;

TEST(Describe, GainFeedsThroughAndTakesItsInputWidth) {
  const auto d = describe_block("math.gain");
  ASSERT_EQ(d.inputs.size(), 1u);
  ASSERT_EQ(d.outputs.size(), 1u);
  EXPECT_EQ(d.inputs[0].name, "u");
  EXPECT_EQ(d.inputs[0].width, -1);          // scalar k: any width
  EXPECT_EQ(d.outputs[0].example_width, 1);  // y = k u has u's width
  EXPECT_EQ(d.outputs[0].feedthrough, (std::vector<std::string>{"u"}));
  EXPECT_EQ(d.continuous_states + d.discrete_states, 0);
  EXPECT_TRUE(d.linear_time_invariant);
  ASSERT_EQ(d.params.size(), 1u);
  EXPECT_EQ(d.params[0].name, "k");
  EXPECT_EQ(d.params[0].kind, "matrix");
  EXPECT_EQ(d.params[0].default_value, 1.0);
  const std::string text = describe_text(d);
  EXPECT_NE(text.find("feedthrough from u"), std::string::npos) << text;
  EXPECT_NE(text.find("default 1"), std::string::npos) << text;
  EXPECT_EQ(describe_json(d)["outputs"][0]["feedthrough"], nlohmann::json::array({"u"}));
}

TEST(Describe, IntegratorHasAStateAndNoFeedthrough) {
  ASSERT_NE(BlockRegistry::global().find("continuous.integrator"), nullptr) << "continuous.integrator is a shipped block type";
  const auto d = describe_block("continuous.integrator");
  ASSERT_EQ(d.outputs.size(), 1u);
  EXPECT_TRUE(d.outputs[0].feedthrough.empty());  // y = x: the output reads no input directly
  EXPECT_EQ(d.continuous_states, 1);              // one state per element of a 1-wide input
  EXPECT_EQ(d.declared_sample_time, "continuous");
  EXPECT_NE(describe_text(d).find("no direct feedthrough"), std::string::npos);
}

TEST(Describe, UnitDelayIsShownWithAPeriodAndOneDiscreteState) {
  ASSERT_NE(BlockRegistry::global().find("discrete.unit_delay"), nullptr) << "discrete.unit_delay is a shipped block type";
  const auto d = describe_block("discrete.unit_delay");
  EXPECT_TRUE(d.example_error.empty()) << d.example_error;
  EXPECT_NE(d.example_note.find("sample_time"), std::string::npos);
  EXPECT_EQ(d.declared_sample_time, "discrete, period 0.01 s");
  EXPECT_EQ(d.discrete_states, 1);
  EXPECT_TRUE(d.outputs[0].feedthrough.empty());  // y_k = z_k
}

TEST(Describe, SumHasOnePortPerSignAndRangesAreShown) {
  ASSERT_NE(BlockRegistry::global().find("math.sum"), nullptr) << "math.sum is a shipped block type";
  const auto d = describe_block("math.sum");
  // The example's signs decide the ports: each input feeds y directly.
  ASSERT_FALSE(d.inputs.empty());
  EXPECT_EQ(d.inputs[0].name, "u1");
  EXPECT_FALSE(d.inputs[0].doc.empty());  // documented by the schema's "u*" entry
  EXPECT_EQ(d.outputs[0].feedthrough.size(), d.inputs.size());
}

TEST(Describe, EveryRegisteredTypeDescribesItself) {
  for (const auto& type : BlockRegistry::global().types()) {
    const auto d = describe_block(type);
    EXPECT_TRUE(d.example_error.empty()) << type << ": " << d.example_error;
    EXPECT_FALSE(d.summary.empty()) << type;
    EXPECT_FALSE(describe_markdown(d).empty());
  }
}

TEST(Describe, UnknownTypeSuggestsTheClosest) {
  try {
    describe_block("math.gian");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'math.gain'"), std::string::npos) << e.what();
  }
  const auto r = test::run_cli({"describe", "math.gain"});
  EXPECT_NE(r.out.find("math.gain:"), std::string::npos);
  const auto j = nlohmann::json::parse(test::run_cli({"describe", "math.gain", "--json"}).out);
  EXPECT_EQ(j["type"], "math.gain");
}

// A parameter whose default is null may be left out (math.mux: widths, else n inherited
// inputs); only one without any default is required.
TEST(Describe, ANullDefaultIsOptionalNotRequired) {
  const auto d = describe_block("math.mux");
  const auto widths = std::find_if(d.params.begin(), d.params.end(), [](const auto& p) { return p.name == "widths"; });
  ASSERT_NE(widths, d.params.end());
  EXPECT_FALSE(widths->required);
  const std::string text = describe_text(d);
  EXPECT_NE(text.find("optional"), std::string::npos) << text;
  EXPECT_FALSE(describe_json(d)["params"][1].contains("required")) << describe_json(d).dump();
  // continuous.transfer_function's num has no default: required.
  const auto tf = describe_block("continuous.transfer_function");
  ASSERT_FALSE(tf.params.empty());
  EXPECT_EQ(tf.params[0].name, "num");
  EXPECT_TRUE(tf.params[0].required);
  EXPECT_NE(describe_text(tf).find("required"), std::string::npos);
}

// aero.cfd2d is another name of aero.cfd_euler2d (the block runs Euler, RANS-SA or laminar
// flow). The shipped RANS diagram names it; the same document under the older name is the
// reference: both must compile to one block type with the same ports and widths.
TEST(BlockAlias, Cfd2dCompilesToTheBlockOfTheOlderName) {
  const auto path = std::filesystem::path(::aeroblocks::testing::source_dir()) / "diagrams" / "bact_rans_open_loop.json";
  auto document = read_json_file(path);
  nlohmann::ordered_json* aero = nullptr;
  for (auto& b : document["blocks"])
    if (b["id"] == "aero") aero = &b;
  ASSERT_NE(aero, nullptr);
  ASSERT_EQ((*aero)["type"], "aero.cfd2d") << "the RANS diagram flies the block by its new name";
  const auto by_new_name = compile_diagram(parse_diagram(document, path.string()));
  (*aero)["type"] = "aero.cfd_euler2d";
  const auto by_old_name = compile_diagram(parse_diagram(document, path.string()));

  const auto& a = *by_new_name->blocks[by_new_name->find_block("aero")].block;
  const auto& b = *by_old_name->blocks[by_old_name->find_block("aero")].block;
  EXPECT_EQ(a.type(), b.type());
  ASSERT_EQ(a.inputs().size(), b.inputs().size());
  for (std::size_t i = 0; i < a.inputs().size(); ++i) {
    EXPECT_EQ(a.inputs()[i].name, b.inputs()[i].name);
    EXPECT_EQ(a.inputs()[i].width, b.inputs()[i].width) << a.inputs()[i].name;
  }
  ASSERT_EQ(a.outputs_decl().size(), b.outputs_decl().size());
  for (std::size_t o = 0; o < a.outputs_decl().size(); ++o) {
    EXPECT_EQ(a.outputs_decl()[o].name, b.outputs_decl()[o].name);
    EXPECT_EQ(a.outputs_decl()[o].width, b.outputs_decl()[o].width) << a.outputs_decl()[o].name;
  }
  EXPECT_EQ(a.sample_time().describe(), b.sample_time().describe());
}

// The listing has one entry for the block, naming the alias in it; `describe` of the alias
// describes the block under its type, and a misspelt alias is suggested.
TEST(BlockAlias, TheListingNamesTheAliasInTheOneEntry) {
  const std::string list = block_list_text();
  const auto entry = list.find("aero.cfd_euler2d  ");
  ASSERT_NE(entry, std::string::npos) << list;
  // The entry runs to the next line that does not start with spaces.
  std::size_t end = entry;
  while ((end = list.find('\n', end)) != std::string::npos && end + 1 < list.size() && list[end + 1] == ' ') ++end;
  const std::string cfd_entry = list.substr(entry, end == std::string::npos ? std::string::npos : end - entry);
  EXPECT_NE(cfd_entry.find("also named: aero.cfd2d (the same block)"), std::string::npos) << cfd_entry;
  EXPECT_EQ(list.find("\naero.cfd2d"), std::string::npos) << "aero.cfd2d listed as a second block";

  const auto d = describe_block("aero.cfd2d");
  EXPECT_EQ(d.type, "aero.cfd_euler2d");
  EXPECT_EQ(d.aliases, (std::vector<std::string>{"aero.cfd2d"}));
  EXPECT_NE(describe_text(d).find("Also named: aero.cfd2d"), std::string::npos);
  EXPECT_EQ(describe_json(d)["aliases"], nlohmann::json::array({"aero.cfd2d"}));
  try {
    describe_block("aero.cfd2");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'aero.cfd2d'"), std::string::npos) << e.what();
  }
}
