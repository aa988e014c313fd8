#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;
using testing::expect_bad_params;

constexpr int kLower = -1, kLinear = 0, kUpper = 1;

TEST(Saturation, ModesFromInputsAndLimitedOutputs) {
  BlockHarness h("nonlinear.saturation", {{"lower", -0.5}, {"upper", 1.0}}, {4});
  EXPECT_EQ(h.block().outputs_decl()[0].width, 4);
  EXPECT_EQ(h.block().num_modes(), 4);
  EXPECT_EQ(h.block().num_zero_crossings(), 8);
  EXPECT_TRUE(h.block().output_depends_on(0, 0));
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kInherited);
  h.set_input(0, {-2.0, 0.25, 1.0, 7.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{-0.5, 0.25, 1.0, 1.0}));
  EXPECT_EQ(h.modes(), (std::vector<int>{kLower, kLinear, kUpper, kUpper}));
  // g = {u - lower, u - upper} per element.
  EXPECT_EQ(h.zero_crossings(), (std::vector<double>{-1.5, -3.0, 0.75, -0.75, 1.5, 0.0, 7.5, 6.0}));
}

TEST(Saturation, FrozenModeExtendsPastTheLimitUntilTheCrossingSwitchesIt) {
  BlockHarness h("nonlinear.saturation", {{"lower", -1.0}, {"upper", 1.0}});
  h.set_input(0, {0.5});
  EXPECT_EQ(h.output(0)[0], 0.5);
  EXPECT_EQ(h.modes()[0], kLinear);
  // The solver probes slightly past the upper limit with the mode frozen: still linear.
  h.set_input(0, {1.001});
  EXPECT_EQ(h.output(0, /*integrating=*/true)[0], 1.001);
  EXPECT_GT(h.zero_crossings()[1], 0.0);
  h.on_zero_crossing({0, +1});
  EXPECT_EQ(h.modes()[0], kUpper);
  EXPECT_EQ(h.output(0, true)[0], 1.0);
  // Coming back down through the upper limit: linear again.
  h.set_input(0, {0.999});
  EXPECT_EQ(h.output(0, true)[0], 1.0);  // frozen at the limit until the event
  h.on_zero_crossing({0, -1});
  EXPECT_EQ(h.modes()[0], kLinear);
  EXPECT_EQ(h.output(0, true)[0], 0.999);
  // Through the lower limit and back.
  h.on_zero_crossing({-1, 0});
  EXPECT_EQ(h.modes()[0], kLower);
  h.on_zero_crossing({+1, 0});
  EXPECT_EQ(h.modes()[0], kLinear);
  // A jump across both limits in one step (falling): ends at the lower one.
  h.modes()[0] = kUpper;
  h.on_zero_crossing({-1, -1});
  EXPECT_EQ(h.modes()[0], kLower);
}

TEST(Saturation, UpperSurfaceVanishesWhereTheInputReachesTheLimit) {
  // u(t) = 2 sin t reaches upper = 1 at t = pi/6. Bisection on the block's surface, as a
  // root finder would do, finds that instant to rounding.
  BlockHarness h("nonlinear.saturation", {{"lower", -1.0}, {"upper", 1.0}});
  auto g_upper = [&](double t) {
    h.set_input(0, {2.0 * std::sin(t)});
    return h.zero_crossings()[1];
  };
  double lo = 0.0, hi = 1.0;
  ASSERT_LT(g_upper(lo), 0.0);
  ASSERT_GT(g_upper(hi), 0.0);
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g_upper(mid) < 0.0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(hi, std::numbers::pi / 6.0, 1e-15);
}

TEST(Saturation, RejectsLowerAboveUpperAndDropsCrossingsWhenSampled) {
  expect_bad_params("nonlinear.saturation", {{"lower", 2.0}, {"upper", 1.0}}, "lower", "must not exceed upper");
  BlockHarness sampled("nonlinear.saturation", nlohmann::json::object(), {2}, SampleTime::discrete(0.01));
  EXPECT_EQ(sampled.block().sample_time().kind, SampleKind::kDiscrete);
  EXPECT_EQ(sampled.block().num_zero_crossings(), 0);
  sampled.set_input(0, {3.0, -0.5});
  EXPECT_EQ(sampled.output(0), (std::vector<double>{1.0, -0.5}));
}

TEST(DeadZone, ZeroInsideShiftedOutside) {
  BlockHarness h("nonlinear.dead_zone", {{"start", -0.5}, {"end", 1.0}}, {3});
  EXPECT_EQ(h.block().num_zero_crossings(), 6);
  h.set_input(0, {-2.0, 0.3, 4.0});
  EXPECT_EQ(h.output(0), (std::vector<double>{-1.5, 0.0, 3.0}));
  EXPECT_EQ(h.modes(), (std::vector<int>{-1, 0, 1}));
  // Frozen dead mode past the edge: still 0 until the crossing.
  h.set_input(0, {-2.0, 1.01, 4.0});
  EXPECT_EQ(h.output(0, true)[1], 0.0);
  h.on_zero_crossing({0, 0, 0, +1, 0, 0});
  EXPECT_NEAR(h.output(0, true)[1], 0.01, 1e-15);
  expect_bad_params("nonlinear.dead_zone", {{"start", 1.0}, {"end", 0.0}}, "start", "must not exceed end");
}

TEST(Relay, HysteresisKeepsTheStateBetweenThresholds) {
  BlockHarness h("nonlinear.relay",
                 {{"on_threshold", 0.5}, {"off_threshold", -0.5}, {"on_value", 2.0}, {"off_value", -1.0}});
  EXPECT_EQ(h.block().num_zero_crossings(), 1);
  // A sequence of inputs and the states a relay must go through (by hand).
  const double inputs[] = {0.0, 0.4, 0.5, 0.0, -0.4, -0.5, -0.1, 0.49, 0.7};
  const double expected[] = {-1, -1, 2, 2, 2, -1, -1, -1, 2};
  for (int i = 0; i < 9; ++i) {
    h.set_input(0, {inputs[i]});
    EXPECT_EQ(h.output(0)[0], expected[i]) << "step " << i;
  }
  // On: the surface is u - off_threshold; off: u - on_threshold.
  h.set_input(0, {0.0});
  EXPECT_EQ(h.zero_crossings()[0], 0.5);
  h.on_zero_crossing({-1});
  EXPECT_EQ(h.output(0, true)[0], -1.0);
  EXPECT_EQ(h.zero_crossings()[0], -0.5);
  expect_bad_params("nonlinear.relay", {{"on_threshold", -1.0}, {"off_threshold", 0.0}}, "off_threshold",
                    "must not exceed on_threshold");
  BlockHarness on("nonlinear.relay", {{"initially_on", true}});
  EXPECT_EQ(on.output(0)[0], 1.0);
}

}  // namespace
}  // namespace aeroblocks
