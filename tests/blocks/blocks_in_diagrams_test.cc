// The primitive blocks' modes and zero crossings through the real compiler and hybrid
// simulator: each event must be located (a recorded instant at the analytic switching
// time) and the integral of the switched signal must match its closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "runtime/graph/compiler.h"
#include "runtime/sim/simulator.h"

namespace aeroblocks {
namespace {

using nlohmann::ordered_json;
constexpr double kPi = std::numbers::pi;

// source -> (block under test) -> continuous.integrator, recording both; every solver step
// and event is recorded.
SimulationResult run_into_integrator(const ordered_json& source, const ordered_json& shaper, double stop) {
  ordered_json blocks = ordered_json::array({source, {{"id", "area"}, {"type", "continuous.integrator"}}});
  ordered_json links = ordered_json::array();
  std::string feeds = "src.y";
  if (!shaper.is_null()) {
    blocks.push_back(shaper);
    links.push_back({{"from", "src.y"}, {"to", "shape.u"}});
    feeds = "shape.y";
  }
  links.push_back({{"from", feeds}, {"to", "area.u"}});
  const ordered_json doc = {
      {"format", "aeroblocks/1"},
      {"name", "block_events"},
      {"time", {{"start", 0.0}, {"stop", stop}}},
      // max_step: when the integrated signal is flat (a relay that is off) nothing else limits
      // the step, and a step spanning two crossings of a surface would see no sign change.
      {"solver", {{"method", "cvode-bdf"}, {"rtol", 1e-10}, {"atol", 1e-12}, {"max_step", 0.05}}},
      {"blocks", blocks},
      {"links", links},
      {"record", ordered_json::array({{{"signal", feeds}, {"name", "signal"}}, {{"signal", "area.y"}, {"name", "area"}}})}};
  auto compiled = compile_diagram(parse_diagram(doc, "block_events.json"));
  Simulator sim(*compiled);
  return sim.run();
}

double closest_recorded_time(const SimulationResult& r, double t) {
  double best = 1e300;
  for (std::size_t i = 0; i < r.rows(); ++i) best = std::min(best, std::abs(r.at(i, 0) - t));
  return best;
}

TEST(BlocksInDiagrams, PulseEdgesAreLocatedAndItsIntegralIsExact) {
  const double period = 0.5, width = 0.1, amplitude = 3.0, delay = 0.2, stop = 2.35;
  auto r = run_into_integrator({{"id", "src"}, {"type", "source.pulse"},
                                {"params", {{"period", period}, {"width", width}, {"amplitude", amplitude}, {"delay", delay}}}},
                               nullptr, stop);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stats.events, 10);  // edges at 0.2, 0.3, 0.7, ..., 2.3
  for (int k = 0; k < 5; ++k) {
    EXPECT_LT(closest_recorded_time(r, delay + k * period), 1e-9) << "rising edge " << k;
    EXPECT_LT(closest_recorded_time(r, delay + k * period + width), 1e-9) << "falling edge " << k;
  }
  // High time up to t, summed cycle by cycle.
  auto area = [&](double t) {
    double high = 0;
    for (int k = 0; delay + k * period < t; ++k)
      high += std::min(width, t - (delay + k * period));
    return amplitude * high;
  };
  double worst = 0;
  for (std::size_t i = 0; i < r.rows(); ++i) worst = std::max(worst, std::abs(r.at(i, 2) - area(r.at(i, 0))));
  EXPECT_LT(worst, 1e-9);
}

TEST(BlocksInDiagrams, RampKinkIsOneEvent) {
  auto r = run_into_integrator({{"id", "src"}, {"type", "source.ramp"}, {"params", {{"slope", 2.0}, {"start", 0.5}}}},
                               nullptr, 2.0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stats.events, 1);
  EXPECT_LT(closest_recorded_time(r, 0.5), 1e-9);
  EXPECT_NEAR(r.at(r.rows() - 1, 2), 2.0 * 1.5 * 1.5 / 2.0, 1e-9);
}

TEST(BlocksInDiagrams, RelaySwitchesWithHysteresisAtTheThresholds) {
  // u = sin(2 pi t): on when u rises to 0.5 (t = 1/12, 13/12), off when it falls to -0.5
  // (t = 7/12, 19/12). On for 1/2 s in each period.
  auto r = run_into_integrator({{"id", "src"}, {"type", "source.sine"}, {"params", {{"frequency", 1.0}}}},
                               {{"id", "shape"}, {"type", "nonlinear.relay"},
                                {"params", {{"on_threshold", 0.5}, {"off_threshold", -0.5}}}},
                               2.0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stats.events, 4);
  for (double t : {1.0 / 12, 7.0 / 12, 13.0 / 12, 19.0 / 12}) EXPECT_LT(closest_recorded_time(r, t), 1e-9) << t;
  EXPECT_NEAR(r.at(r.rows() - 1, 2), 1.0, 1e-9);
}

TEST(BlocksInDiagrams, AbsKinksAreLocated) {
  // u = sin(2 pi t) + 0.5 is negative on (7/12, 11/12).
  auto r = run_into_integrator({{"id", "src"}, {"type", "source.sine"}, {"params", {{"frequency", 1.0}, {"bias", 0.5}}}},
                               {{"id", "shape"}, {"type", "math.abs"}}, 1.0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stats.events, 2);
  EXPECT_LT(closest_recorded_time(r, 7.0 / 12), 1e-9);
  EXPECT_LT(closest_recorded_time(r, 11.0 / 12), 1e-9);
  for (std::size_t i = 0; i < r.rows(); ++i) EXPECT_GE(r.at(i, 1), -1e-12);
  // Integral of u over [0, 1] is 0.5; the negative lobe contributes 1/6 - sqrt(3)/(2 pi).
  const double exact = 0.5 - 2.0 * (1.0 / 6 - std::sqrt(3.0) / (2 * kPi));
  EXPECT_NEAR(r.at(r.rows() - 1, 2), exact, 1e-8);  // the integration error of a sine at rtol 1e-10
}

TEST(BlocksInDiagrams, DeadZoneCornersAreLocated) {
  // u = 2 sin t leaves the band [-1, 1] at pi/6 and returns at 5 pi/6.
  auto r = run_into_integrator({{"id", "src"}, {"type", "source.sine"},
                                {"params", {{"amplitude", 2.0}, {"frequency", 1.0 / (2 * kPi)}}}},
                               {{"id", "shape"}, {"type", "nonlinear.dead_zone"}, {"params", {{"start", -1.0}, {"end", 1.0}}}},
                               3.0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stats.events, 2);
  EXPECT_LT(closest_recorded_time(r, kPi / 6), 1e-9);
  EXPECT_LT(closest_recorded_time(r, 5 * kPi / 6), 1e-9);
  EXPECT_NEAR(r.at(r.rows() - 1, 2), 2 * std::sqrt(3.0) - 2 * kPi / 3, 1e-8);
}

}  // namespace
}  // namespace aeroblocks
