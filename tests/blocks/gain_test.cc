#include <gtest/gtest.h>

#include "tests/support/block_harness.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;

TEST(Gain, ScalarGainTakesTheInputWidth) {
  BlockHarness h("math.gain", {{"k", 2.5}}, {3});
  EXPECT_EQ(h.block().outputs_decl()[0].width, 3);
  h.set_input(0, {1.0, -2.0, 4.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{2.5, -5.0, 10.0}));
  EXPECT_TRUE(h.block().output_depends_on(0, 0));
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kInherited);
}

TEST(Gain, MatrixGainIsAMatrixVectorProduct) {
  BlockHarness h("math.gain", {{"k", {{1.0, 2.0}, {3.0, 4.0}, {5.0, 6.0}}}});
  EXPECT_EQ(h.block().inputs()[0].width, 2);
  h.set_input(0, {1.0, -1.0});
  // By hand: [1-2, 3-4, 5-6].
  EXPECT_EQ(h.output(0), (std::vector<double>{-1.0, -1.0, -1.0}));
}

TEST(Gain, ExpressionParameterUsesDiagramParameters) {
  BlockHarness h("math.gain", {{"k", "2*w"}}, {1}, std::nullopt, {{"w", 3.0}});
  h.set_input(0, {1.0});
  EXPECT_DOUBLE_EQ(h.output(0)[0], 6.0);
}

TEST(Gain, UnknownParameterIsRejectedWithSuggestion) {
  try {
    BlockHarness h("math.gain", {{"gain", 2.0}});
    FAIL() << "accepted an unknown parameter";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().block, "under_test");
    EXPECT_EQ(e.where().field, "gain");
    EXPECT_NE(std::string(e.what()).find("unknown parameter"), std::string::npos);
  }
}

}  // namespace
}  // namespace aeroblocks
