// State jumps at located events (Block::jump_continuous_state; the zero-crossing sentence of
// the timing contract in runtime/sim/simulator.h): a bouncing ball against its closed form,
// with CVODE and with the exact LTI stepper.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/core/registry.h"
#include "tests/runtime/diagram_fixtures.h"

namespace aeroblocks {
namespace runtimetest {

// A ball under gravity: h' = v, v' = -g; at h = 0 falling, v := -e v (restitution e).
class BouncingBall final : public Block {
 public:
  static BlockSchema schema() {
    BlockSchema s;
    s.type = "runtimetest.bouncing_ball";
    s.summary = "test: a ball bouncing with restitution e";
    s.params = {number_param("h0", "drop height", "m"), number_param("e", "restitution", "-"),
                number_param("g", "gravity", "m/s^2")};
    s.sample_time = "continuous";
    return s;
  }
  explicit BouncingBall(const BlockConfig& config) : Block("runtimetest.bouncing_ball") {
    e_ = config.params.number("e");
    g_ = config.params.number("g");
    declare_output("y", 2, Feedthrough::kNone);
    declare_continuous_state({config.params.number("h0"), 0.0});
    declare_zero_crossings(1);
    declare_sample_time(SampleTime::continuous());
  }
  bool is_linear_time_invariant() const override { return true; }
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override {
    y[0][0] = ctx.x[0];
    y[0][1] = ctx.x[1];
  }
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override {
    xdot[0] = ctx.x[1];
    xdot[1] = -g_;
  }
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override { g[0] = ctx.x[0]; }
  void jump_continuous_state(const BlockContext& ctx, std::span<const int> directions,
                             std::span<double> x) const override {
    if (directions[0] < 0) {
      x[0] = 0.0;
      x[1] = -e_ * ctx.x[1];  // reads the state at the event, writes the new one
    }
  }

 private:
  double e_ = 0.0, g_ = 0.0;
};
AEROBLOCKS_REGISTER_BLOCK(BouncingBall);

}  // namespace runtimetest

namespace {

constexpr double kH0 = 1.0, kE = 0.8, kG = 9.81, kStop = 3.0;

// Impact instants of the closed form before kStop.
std::vector<double> impacts() {
  std::vector<double> t;
  double when = std::sqrt(2 * kH0 / kG), speed = std::sqrt(2 * kG * kH0);
  while (when < kStop) {
    t.push_back(when);
    speed *= kE;
    when += 2 * speed / kG;
  }
  return t;
}

SimulationResult bounce(const std::string& method) {
  auto doc = testing::diagram({{{"id", "ball"}, {"type", "runtimetest.bouncing_ball"},
                                {"params", {{"h0", kH0}, {"e", kE}, {"g", kG}}}}},
                              nlohmann::ordered_json::array(), {{{"signal", "ball.y"}, {"name", "ball"}}}, kStop);
  doc["solver"]["method"] = method;
  doc["output"] = {{"period", 0.001}};
  auto d = testing::compile_json(doc);
  Simulator sim(*d);
  return sim.run();
}

class StateJump : public ::testing::TestWithParam<std::string> {};

TEST_P(StateJump, BouncingBallMatchesItsClosedForm) {
  const auto r = bounce(GetParam());
  ASSERT_TRUE(r.ok) << r.error;
  const auto expected = impacts();
  ASSERT_GE(expected.size(), 5u);
  EXPECT_EQ(r.stats.events, static_cast<long>(expected.size()));
  // Between impacts k and k+1 the closed form is a parabola from the floor at speed
  // e^k v1: compare every recorded instant.
  const double v1 = std::sqrt(2 * kG * kH0);
  double worst = 0.0, apex = 0.0;
  for (std::size_t i = 0; i < r.rows(); ++i) {
    const double t = r.at(i, 0);
    double h = 0.0;
    if (t < expected[0]) {
      h = kH0 - 0.5 * kG * t * t;
    } else {
      std::size_t k = 0;
      while (k + 1 < expected.size() && expected[k + 1] <= t) ++k;
      const double speed = v1 * std::pow(kE, static_cast<double>(k + 1)), tau = t - expected[k];
      h = speed * tau - 0.5 * kG * tau * tau;
    }
    worst = std::max(worst, std::abs(r.at(i, 1) - h));
    if (t > expected[0] && t < expected[1]) apex = std::max(apex, r.at(i, 1));
  }
  EXPECT_LT(worst, 1e-6) << GetParam();
  // The first apex is e^2 h0 (energy after the jump), seen to the 1 ms recording grid.
  EXPECT_NEAR(apex, kE * kE * kH0, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Solvers, StateJump, ::testing::Values("cvode-bdf", "exact-lti"),
                         [](const auto& info) { return info.param == "cvode-bdf" ? std::string("Cvode") : std::string("ExactLti"); });

}  // namespace
}  // namespace aeroblocks
