#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;
using testing::expect_bad_params;

TEST(ConstantSource, OutputsItsVectorWithConstantRate) {
  BlockHarness h("source.constant", {{"value", {1.5, -2.0, 4.0}}});
  EXPECT_TRUE(h.block().inputs().empty());
  ASSERT_EQ(h.block().outputs_decl().size(), 1u);
  EXPECT_EQ(h.block().outputs_decl()[0].width, 3);
  EXPECT_EQ(h.output(0), (std::vector<double>{1.5, -2.0, 4.0}));
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kConstant);
  EXPECT_TRUE(h.block().is_linear_time_invariant());
}

TEST(ConstantSource, DiagramSampleTimeMakesItSampled) {
  BlockHarness h("source.constant", {{"value", 2.0}}, {}, SampleTime::discrete(0.1, 0.05));
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kDiscrete);
  EXPECT_DOUBLE_EQ(h.block().sample_time().period, 0.1);
  EXPECT_DOUBLE_EQ(h.block().sample_time().offset, 0.05);
  EXPECT_EQ(h.output(0), (std::vector<double>{2.0}));
}

TEST(StepSource, SwitchesAtItsTimeAndReportsTheEdgeAsAZeroCrossing) {
  BlockHarness h("source.step", {{"time", 0.5}, {"before", -1.0}, {"after", 3.0}});
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kContinuous);
  EXPECT_EQ(h.block().num_zero_crossings(), 1);
  EXPECT_EQ(h.block().num_modes(), 1);
  h.set_time(0.0);
  EXPECT_EQ(h.output(0)[0], -1.0);
  EXPECT_EQ(h.modes()[0], 0);
  h.set_time(0.25);
  EXPECT_DOUBLE_EQ(h.zero_crossings()[0], 0.25 - 0.5);
  // While integrating the mode is frozen: past the edge the output keeps its value until
  // the located crossing switches the mode.
  h.set_time(0.5000001);
  EXPECT_EQ(h.output(0, /*integrating=*/true)[0], -1.0);
  EXPECT_GT(h.zero_crossings()[0], 0.0);
  h.on_zero_crossing({+1});
  EXPECT_EQ(h.modes()[0], 1);
  EXPECT_EQ(h.output(0, true)[0], 3.0);
  // Set from time at a hit or restart; the edge itself counts as after.
  h.set_time(0.5);
  EXPECT_EQ(h.output(0)[0], 3.0);
  h.set_time(0.4999999);
  EXPECT_EQ(h.output(0)[0], -1.0);
}

TEST(StepSource, SampledStepTakesTheValueAtItsHitsWithoutZeroCrossings) {
  BlockHarness h("source.step", {{"time", 0.5}}, {}, SampleTime::discrete(0.1));
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kDiscrete);
  EXPECT_EQ(h.block().num_zero_crossings(), 0);
  h.set_time(0.4);
  EXPECT_EQ(h.output(0)[0], 0.0);
  h.set_time(0.5);
  EXPECT_EQ(h.output(0)[0], 1.0);
  h.set_time(0.6);
  EXPECT_EQ(h.output(0)[0], 1.0);
}

TEST(SineSource, MatchesTheFormulaAtHandPickedTimes) {
  BlockHarness h("source.sine", {{"amplitude", 2.0}, {"frequency", 0.5}, {"phase", 0.0}, {"bias", 1.0}});
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kContinuous);
  // 2 pi 0.5 t = pi t: sin is 0, 1, 0, -1 at t = 0, 0.5, 1, 1.5.
  const double expected[] = {1.0, 3.0, 1.0, -1.0};
  for (int i = 0; i < 4; ++i) {
    h.set_time(0.5 * i);
    EXPECT_NEAR(h.output(0)[0], expected[i], 1e-14) << "t = " << 0.5 * i;
  }
  BlockHarness shifted("source.sine", {{"phase", std::numbers::pi / 2}});
  shifted.set_time(0.0);
  EXPECT_NEAR(shifted.output(0)[0], 1.0, 1e-15);  // cos(0)
  expect_bad_params("source.sine", {{"frequency", -1.0}}, "frequency", "out of range");
}

TEST(ClockSource, OutputsTime) {
  BlockHarness h("source.clock", nlohmann::json::object());
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kContinuous);
  h.set_time(12.375);
  EXPECT_EQ(h.output(0)[0], 12.375);
  BlockHarness sampled("source.clock", nlohmann::json::object(), {}, SampleTime::discrete(0.25));
  EXPECT_EQ(sampled.block().sample_time().kind, SampleKind::kDiscrete);
}

TEST(RampSource, HoldsThenRampsWithTheKinkAsAZeroCrossing) {
  BlockHarness h("source.ramp", {{"slope", 2.0}, {"start", 1.0}, {"initial", -1.0}});
  EXPECT_EQ(h.block().num_zero_crossings(), 1);
  h.set_time(0.5);
  EXPECT_EQ(h.output(0)[0], -1.0);
  EXPECT_DOUBLE_EQ(h.zero_crossings()[0], -0.5);
  h.set_time(3.0);
  EXPECT_DOUBLE_EQ(h.output(0)[0], -1.0 + 2.0 * 2.0);
  // Frozen ramping mode continues the line slightly before start (smooth right-hand side).
  h.set_time(0.9);
  EXPECT_DOUBLE_EQ(h.output(0, true)[0], -1.0 + 2.0 * (0.9 - 1.0));
  h.on_zero_crossing({-1});
  EXPECT_EQ(h.output(0, true)[0], -1.0);
  BlockHarness sampled("source.ramp", {{"slope", 1.0}}, {}, SampleTime::discrete(0.5));
  EXPECT_EQ(sampled.block().num_zero_crossings(), 0);
  sampled.set_time(1.5);
  EXPECT_DOUBLE_EQ(sampled.output(0)[0], 1.5);
}

// The pulse by definition: high on [delay + k period, delay + k period + width).
double pulse_value(double t, double period, double width, double amplitude, double delay) {
  if (t < delay) return 0.0;
  const double phase = std::fmod(t - delay, period);
  return phase < width ? amplitude : 0.0;
}

TEST(PulseSource, EventWalkVisitsEveryEdgeInOrder) {
  BlockHarness h("source.pulse", {{"period", 0.5}, {"width", 0.1}, {"amplitude", 3.0}, {"delay", 0.2}});
  EXPECT_EQ(h.block().sample_time().kind, SampleKind::kContinuous);
  EXPECT_EQ(h.block().num_zero_crossings(), 1);
  h.set_time(0.0);
  EXPECT_EQ(h.output(0)[0], 0.0);
  // As the simulator does: the surface g = t - next_edge tells where the next event is; the
  // root finder stops where g has changed sign (t >= the edge), the crossing advances the
  // modes, and the frozen output must be the new level.
  const double edges[] = {0.2, 0.3, 0.7, 0.8, 1.2, 1.3, 1.7, 1.8};
  for (int i = 0; i < 8; ++i) {
    const double t_before = edges[i] - 0.01;
    h.set_time(t_before);
    const double g = h.zero_crossings()[0];
    EXPECT_LT(g, 0.0);
    const double edge = t_before - g;
    EXPECT_NEAR(edge, edges[i], 1e-12) << "edge " << i;
    // Level between events is constant (frozen modes).
    EXPECT_EQ(h.output(0, true)[0], i % 2 == 0 ? 0.0 : 3.0);
    h.set_time(edge);
    EXPECT_GE(h.zero_crossings()[0], 0.0);
    h.on_zero_crossing({+1});
    EXPECT_EQ(h.output(0, true)[0], i % 2 == 0 ? 3.0 : 0.0) << "after edge " << i;
    // Re-deriving the modes from time at the edge agrees with the switched ones.
    const std::vector<int> switched = h.modes();
    EXPECT_EQ(h.output(0)[0], i % 2 == 0 ? 3.0 : 0.0);
    EXPECT_EQ(h.modes(), switched) << "at edge " << i;
  }
}

TEST(PulseSource, OutputFromTimeMatchesTheDefinition) {
  const double period = 0.3, duty = 0.25, amplitude = -2.0, delay = 0.05;
  BlockHarness h("source.pulse", {{"period", period}, {"duty", duty}, {"amplitude", amplitude}, {"delay", delay}});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> when(0.0, 10.0);
  for (int i = 0; i < 2000; ++i) {
    const double t = when(rng);
    h.set_time(t);
    const double expected = pulse_value(t, period, duty * period, amplitude, delay);
    // Skip points within rounding of an edge, where fmod and the block may disagree.
    const double phase = std::fmod(t - delay, period);
    if (std::abs(phase) < 1e-9 || std::abs(phase - duty * period) < 1e-9) continue;
    ASSERT_EQ(h.output(0)[0], expected) << "t = " << t;
    // The next edge reported by g is ahead, and within one period.
    const double g = h.zero_crossings()[0];
    EXPECT_LT(g, 0.0);
    EXPECT_GT(g, -period - 1e-12);
  }
}

TEST(PulseSource, RejectsBadWidths) {
  expect_bad_params("source.pulse", {{"period", 1.0}, {"width", 1.0}}, "width", "0 < width < period");
  expect_bad_params("source.pulse", {{"width", 0.2}, {"duty", 0.5}}, "width", "not both");
  expect_bad_params("source.pulse", {{"duty", 1.0}}, "duty", "0 < duty < 1");
  expect_bad_params("source.pulse", {{"period", 0.0}}, "period", "out of range");
}

TEST(PulseSource, SampledPulseTakesTheLevelAtItsHits) {
  BlockHarness h("source.pulse", {{"period", 1.0}, {"duty", 0.5}}, {}, SampleTime::discrete(0.25));
  EXPECT_EQ(h.block().num_zero_crossings(), 0);
  const double expected[] = {1, 1, 0, 0, 1, 1, 0, 0};
  for (int k = 0; k < 8; ++k) {
    h.set_time(0.25 * k);
    EXPECT_EQ(h.output(0)[0], expected[k]) << "k = " << k;
  }
}

}  // namespace
}  // namespace aeroblocks
