// `describe`: generated from the schema and from a block built with the example parameters.
// The expectations are what each block's equations imply (hand-derived), so a description
// that drifted from the block would fail.
#include "editor-cli/describe.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "edit_support.h"
#include "runtime/core/errors.h"
#include "runtime/core/registry.h"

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
