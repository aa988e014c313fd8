#include <gtest/gtest.h>

#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;
using testing::expect_bad_params;
using testing::expect_input_error;

TEST(Sum, SignsSetInputsAndTheElementWiseSum) {
  BlockHarness h("math.sum", {{"signs", "+-+"}}, {2, 2, 2});
  ASSERT_EQ(h.block().inputs().size(), 3u);
  EXPECT_EQ(h.block().inputs()[0].name, "u1");
  EXPECT_EQ(h.block().inputs()[2].name, "u3");
  EXPECT_EQ(h.block().outputs_decl()[0].width, 2);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(h.block().output_depends_on(0, i));
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kInherited);
  EXPECT_TRUE(h.block().is_linear_time_invariant());
  h.set_input("u1", {1.0, 10.0});
  h.set_input("u2", {4.0, 20.0});
  h.set_input("u3", {0.5, 30.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{1.0 - 4.0 + 0.5, 10.0 - 20.0 + 30.0}));
}

TEST(Sum, SingleMinusNegates) {
  BlockHarness h("math.sum", {{"signs", "-"}}, {3});
  h.set_input(0, {1.0, -2.0, 0.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{-1.0, 2.0, -0.0}));
}

TEST(Sum, RejectsBadSignsAndMismatchedWidths) {
  expect_bad_params("math.sum", {{"signs", "+x-"}}, "signs", "'x' at position 2");
  expect_bad_params("math.sum", {{"signs", ""}}, "signs", "at least one sign");
  expect_bad_params("math.sum", {{"signs", "++"}}, "u2", "differs from the width of u1", {2, 3});
}

TEST(Product, MultipliesAndDividesElementWise) {
  BlockHarness h("math.product", {{"ops", "**/"}}, {2, 2, 2});
  h.set_input("u1", {3.0, -1.0});
  h.set_input("u2", {4.0, 6.0});
  h.set_input("u3", {2.0, 0.5});
  EXPECT_EQ(h.output(0), (std::vector<double>{6.0, -12.0}));
  EXPECT_FALSE(h.block().is_linear_time_invariant());
  BlockHarness inv("math.product", {{"ops", "/"}});
  inv.set_input(0, {4.0});
  EXPECT_EQ(inv.output(0)[0], 0.25);
  expect_bad_params("math.product", {{"ops", "*+"}}, "ops", "'+' at position 2");
  expect_bad_params("math.product", {{"ops", "**"}}, "u2", "same width", {1, 2});
}

TEST(Mux, ConcatenatesInOrderWithGivenOrInheritedWidths) {
  BlockHarness h("math.mux", {{"widths", {2, -1}}}, {0, 3});
  EXPECT_EQ(h.block().inputs()[0].width, 2);
  EXPECT_EQ(h.block().inputs()[1].width, 3);
  EXPECT_EQ(h.block().outputs_decl()[0].width, 5);
  h.set_input("u1", {1.0, 2.0});
  h.set_input("u2", {3.0, 4.0, 5.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{1, 2, 3, 4, 5}));
  EXPECT_TRUE(h.block().output_depends_on(0, 1));

  BlockHarness three("math.mux", {{"n", 3}});
  EXPECT_EQ(three.block().inputs().size(), 3u);
  EXPECT_EQ(three.block().outputs_decl()[0].width, 3);

  BlockHarness fixed("math.mux", {{"widths", {1, 2}}});
  EXPECT_EQ(fixed.block().outputs_decl()[0].width, 3);
}

TEST(Mux, RejectsBadWidths) {
  expect_bad_params("math.mux", {{"widths", {2, 0}}}, "widths", "whole numbers >= 1");
  expect_bad_params("math.mux", {{"widths", {1.5}}}, "widths", "whole numbers");
  expect_bad_params("math.mux", {{"widths", "two"}}, "widths", "list of port widths");
  expect_bad_params("math.mux", {{"widths", {1, 1}}, {"n", 3}}, "n", "give one of them");
}

TEST(Demux, SplitsByWidthsOrIntoEqualParts) {
  BlockHarness h("math.demux", {{"widths", {1, 2}}});
  EXPECT_EQ(h.block().inputs()[0].width, 3);
  ASSERT_EQ(h.block().outputs_decl().size(), 2u);
  EXPECT_EQ(h.block().outputs_decl()[0].name, "y1");
  EXPECT_EQ(h.block().outputs_decl()[1].width, 2);
  h.set_input(0, {7.0, 8.0, 9.0});
  EXPECT_EQ(h.output("y1"), (std::vector<double>{7.0}));
  EXPECT_EQ(h.output("y2"), (std::vector<double>{8.0, 9.0}));

  BlockHarness equal("math.demux", {{"n", 3}}, {6});
  EXPECT_EQ(equal.block().outputs_decl()[2].width, 2);
  equal.set_input(0, {1, 2, 3, 4, 5, 6});
  EXPECT_EQ(equal.output("y3"), (std::vector<double>{5, 6}));

  expect_bad_params("math.demux", {{"n", 4}}, "u", "cannot be split into n = 4", {6});
  expect_bad_params("math.demux", {{"widths", {-1, 2}}}, "widths", "whole numbers >= 1");
}

TEST(Abs, AbsoluteValueWithSignModesAndZeroCrossings) {
  BlockHarness h("math.abs", nlohmann::json::object(), {3});
  EXPECT_EQ(h.block().num_modes(), 3);
  EXPECT_EQ(h.block().num_zero_crossings(), 3);
  h.set_input(0, {-2.0, 0.0, 3.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{2.0, 0.0, 3.0}));
  EXPECT_EQ(h.modes(), (std::vector<int>{-1, 1, 1}));
  EXPECT_EQ(h.zero_crossings(), (std::vector<double>{-2.0, 0.0, 3.0}));
  // Frozen modes: the first element has crossed 0 but its mode still says negative.
  h.set_input(0, {1e-6, 0.0, 3.0});
  EXPECT_DOUBLE_EQ(h.output(0, true)[0], -1e-6);
  h.on_zero_crossing({+1, 0, 0});
  EXPECT_DOUBLE_EQ(h.output(0, true)[0], 1e-6);
  BlockHarness sampled("math.abs", nlohmann::json::object(), {2}, SampleTime::discrete(0.1));
  EXPECT_EQ(sampled.block().num_zero_crossings(), 0);
}

TEST(MinMax, ElementWiseAcrossInputsOrOverOneInput) {
  BlockHarness h("math.min_max", {{"function", "min"}, {"n", 3}}, {2, 2, 2});
  h.set_input("u1", {1.0, 5.0});
  h.set_input("u2", {-2.0, 6.0});
  h.set_input("u3", {0.0, 4.5});
  EXPECT_EQ(h.output(0), (std::vector<double>{-2.0, 4.5}));
  BlockHarness one("math.min_max", {{"function", "max"}, {"n", 1}}, {4});
  EXPECT_EQ(one.block().outputs_decl()[0].width, 1);
  one.set_input(0, {3.0, -1.0, 9.0, 2.0});
  EXPECT_EQ(one.output(0)[0], 9.0);
  expect_bad_params("math.min_max", {{"function", "mean"}}, "function", "expected one of");
  expect_bad_params("math.min_max", {{"n", 2}}, "u2", "same width", {3, 2});
}

}  // namespace
}  // namespace aeroblocks
