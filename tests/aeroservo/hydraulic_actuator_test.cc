// aeroservo.hydraulic_actuator: the step response against the partial-fraction solution,
// the instant the hard stop is reached, the rest on the stop and the release, the rate limit.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "tests/aeroservo/bact_model.h"
#include "tests/support/block_harness.h"

namespace aeroblocks {
namespace {

using testing::bact;
using testing::BlockHarness;
using cd = std::complex<double>;

// Unit-step response of wa^2 p / ((s+p)(s^2 + 2 za wa s + wa^2)) and its first two
// derivatives, by residues: y(t) = 1 + sum_i r_i e^{s_i t}, r_i = N / (s_i prod_{j!=i}(s_i - s_j)).
struct StepResponse {
  double wa = bact("/actuator/wa/value"), za = bact("/actuator/za/value"), p = bact("/actuator/p/value");
  std::array<cd, 3> poles() const {
    const cd wd = wa * std::sqrt(cd(1.0 - za * za));
    return {cd(-p, 0), -za * wa + cd(0, 1) * wd, -za * wa - cd(0, 1) * wd};
  }
  double derivative(double t, int order) const {  // order 0: y, 1: y', 2: y''
    const auto s = poles();
    cd sum = order == 0 ? cd(1.0) : cd(0.0);
    for (int i = 0; i < 3; ++i) {
      cd den = s[i];
      for (int j = 0; j < 3; ++j)
        if (j != i) den *= s[i] - s[j];
      sum += wa * wa * p / den * std::pow(s[i], order) * std::exp(s[i] * t);
    }
    return sum.real();
  }
};

TEST(HydraulicActuator, DeclarationsFromBactJson) {
  BlockHarness h("aeroservo.hydraulic_actuator", {{"reference", "bact"}});
  EXPECT_EQ(h.block().num_continuous_states(), 3);
  EXPECT_EQ(h.block().num_modes(), 1);
  EXPECT_EQ(h.block().num_zero_crossings(), 2);
  EXPECT_FALSE(h.block().output_depends_on(0, 0));
  EXPECT_EQ(h.block().outputs_decl()[0].width, 3);
  EXPECT_TRUE(h.block().is_linear_time_invariant());
  BlockHarness r("aeroservo.hydraulic_actuator", {{"reference", "bact"}, {"rate_max", 2.0}});
  EXPECT_EQ(r.block().num_modes(), 2);
  EXPECT_EQ(r.block().num_zero_crossings(), 4);
}

// A small step (no saturation): RK4 through the block vs the closed form, for all outputs.
TEST(HydraulicActuator, StepResponseMatchesTheResidues) {
  BlockHarness h("aeroservo.hydraulic_actuator", {{"reference", "bact"}});
  const StepResponse exact;
  const double step = 0.05, dt = 1e-5;
  h.set_input(0, {step});
  h.output(0);  // modes from the state: linear
  double worst[3] = {0, 0, 0};
  for (int k = 1; k <= 10000; ++k) {  // 0.1 s
    h.integrate(dt, 1);
    const auto flap = h.output(0, true);
    for (int d = 0; d < 3; ++d) {
      const double scale = d == 0 ? step : d == 1 ? step * 50 : step * 2e4;
      worst[d] = std::max(worst[d], std::abs(flap[d] - step * exact.derivative(k * dt, d)) / scale);
    }
  }
  EXPECT_LT(worst[0], 1e-9);
  EXPECT_LT(worst[1], 1e-9);
  EXPECT_LT(worst[2], 1e-9);
  EXPECT_NEAR(h.output(0, true)[0], step, 1e-4 * step);  // settled, unit DC gain
}

// A step to 0.5 rad: the servo position crosses delta_max at t* (bisection on the closed
// form); the block's surface changes sign in the RK4 step that contains t*, and bisection
// on the block's own integration finds t* to 1e-9 s. On the stop the outputs are
// (delta_max, 0, 0); after the command returns to 0 the flap leaves the stop.
TEST(HydraulicActuator, SaturationInstantAndHardStop) {
  const double dmax = bact("/actuator/delta_max/value"), step = 0.5;
  const StepResponse exact;
  double lo = 0.0, hi = 0.05;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (step * exact.derivative(mid, 0) < dmax ? lo : hi) = mid;
  }
  const double t_star = 0.5 * (lo + hi);

  BlockHarness h("aeroservo.hydraulic_actuator", {{"reference", "bact"}});
  h.set_input(0, {step});
  h.output(0);
  const double dt = 1e-4;
  double t = 0.0;
  while (h.zero_crossings()[0] < 0.0) {
    h.integrate(dt, 1);
    t += dt;
    ASSERT_LT(t, 0.1) << "never reached the stop";
  }
  EXPECT_GT(t, t_star);
  EXPECT_LE(t - dt, t_star);
  // Root finding by bisection on the block's integration from the start of that step.
  double a = t - dt, b = t;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (a + b);
    BlockHarness probe("aeroservo.hydraulic_actuator", {{"reference", "bact"}});
    probe.set_input(0, {step});
    probe.integrate(mid, static_cast<int>(std::ceil(mid / 1e-5)));
    (probe.zero_crossings()[0] < 0.0 ? a : b) = mid;
  }
  EXPECT_NEAR(0.5 * (a + b), t_star, 1e-9);
  EXPECT_LT(t_star, 0.02);  // the stop is hit within the first instants (~11 ms)

  // The impact is inelastic: the piston is put on the stop at rest and stays there while
  // the valve stage pushes outward.
  ASSERT_GT(h.x()[0], dmax);
  h.on_zero_crossing({+1, 0});
  EXPECT_EQ(h.modes()[0], 1);
  EXPECT_EQ(h.x()[1], dmax);
  EXPECT_EQ(h.x()[2], 0.0);
  auto flap = h.output(0, true);
  EXPECT_EQ(flap[0], dmax);
  EXPECT_EQ(flap[1], 0.0);
  EXPECT_EQ(flap[2], 0.0);
  h.integrate(0.05, 500);  // the command stays beyond the stop: the flap rests on it
  EXPECT_EQ(h.x()[1], dmax);  // no overtravel is stored
  EXPECT_EQ(h.x()[2], 0.0);
  EXPECT_GT(h.zero_crossings()[0], 0.0);
  EXPECT_EQ(h.output(0, true)[0], dmax);
  // Round-off in a solver may move the resting piston a hair (the exact stepper's matrix
  // exponential moved it by 1e-11): at a hit it still rests, as long as the valve pushes.
  h.x()[1] = dmax - 1e-11;
  EXPECT_EQ(h.output(0, false)[0], dmax);
  EXPECT_EQ(h.modes()[0], 1);
  h.x()[1] = dmax;
  // Command back to 0: the valve stage decays, x1 = x1(0) exp(-p t), and the piston leaves
  // the stop when x1 passes it (the servo force reverses), after ln(x1(0)/dmax)/p.
  const double p = bact("/actuator/p/value");
  const double release = std::log(h.x()[0] / dmax) / p;
  h.set_input(0, {0.0});
  double released = 0.0;
  const double fine = 1e-6;
  while (h.zero_crossings()[0] > 0.0) {
    h.integrate(fine, 1);
    released += fine;
    ASSERT_LT(released, 0.1) << "never left the stop";
  }
  EXPECT_NEAR(released, release, 2 * fine);
  EXPECT_LT(release, 0.004);  // 2.8 ms: a fraction of the servo lag, and nothing stored
  h.on_zero_crossing({-1, 0});
  EXPECT_EQ(h.modes()[0], 0);
  flap = h.output(0, true);
  EXPECT_EQ(flap[0], dmax);
  EXPECT_EQ(flap[1], 0.0);
  EXPECT_LT(flap[2], 0.0);  // from rest, accelerating away from the stop
  h.integrate(0.002, 200);
  flap = h.output(0, true);
  EXPECT_LT(flap[0], dmax);
  EXPECT_LT(flap[1], 0.0);

  // The lower stop is symmetric, and modes follow the state at a hit.
  BlockHarness low("aeroservo.hydraulic_actuator", {{"reference", "bact"}});
  low.x() = {-0.4, -0.3, 0.0};
  EXPECT_EQ(low.output(0)[0], -dmax);
  EXPECT_EQ(low.modes()[0], -1);
}

// A command just inside the stop: the servo's overshoot reaches the stop with the valve stage
// inside it, so the piston stops dead (velocity 0) and leaves at once.
TEST(HydraulicActuator, OvershootIntoTheStopBouncesOffInelastically) {
  const double dmax = bact("/actuator/delta_max/value");
  BlockHarness h("aeroservo.hydraulic_actuator", {{"reference", "bact"}});
  h.set_input(0, {0.99 * dmax});
  h.output(0);
  double t = 0.0;
  while (h.zero_crossings()[0] < 0.0) {
    h.integrate(1e-5, 1);
    t += 1e-5;
    ASSERT_LT(t, 0.1) << "the overshoot never reached the stop";
  }
  ASSERT_LT(h.x()[0], dmax);
  h.on_zero_crossing({+1, 0});
  EXPECT_EQ(h.modes()[0], 0);  // not resting: the valve stage is inside the stop
  EXPECT_EQ(h.x()[1], dmax);
  EXPECT_EQ(h.x()[2], 0.0);
  EXPECT_LT(h.output(0, true)[2], 0.0);
  h.integrate(0.001, 100);
  EXPECT_LT(h.x()[1], dmax);
  EXPECT_LT(h.x()[2], 0.0);
}

// Rate limit: the valve stage ramps at rate_max while p |cmd - x1| > rate_max.
TEST(HydraulicActuator, RateLimitOfTheValveStage) {
  const double rate_max = 1.0, step = 0.1, p = bact("/actuator/p/value");
  BlockHarness h("aeroservo.hydraulic_actuator", {{"reference", "bact"}, {"rate_max", rate_max}});
  h.set_input(0, {step});
  h.output(0);
  EXPECT_EQ(h.modes()[1], 1);  // p * 0.1 = 31 rad/s > 1 rad/s: limited from the start
  h.integrate(0.05, 500);
  EXPECT_NEAR(h.x()[0], rate_max * 0.05, 1e-12);  // x1 ramps exactly at rate_max
  // The limit lets go where p (cmd - x1) = rate_max: x1 = step - rate_max / p at t1.
  const double t1 = (step - rate_max / p) / rate_max;
  double t = 0.05;
  const double dt = 1e-4;
  while (h.zero_crossings()[2] > 0.0) {
    h.integrate(dt, 1);
    t += dt;
  }
  EXPECT_NEAR(t, t1, dt);
  h.on_zero_crossing({0, 0, -1, 0});
  EXPECT_EQ(h.modes()[1], 0);
  // The flap itself followed within the servo lag and never exceeded the command's pace much.
  EXPECT_NEAR(h.output(0, true)[1], rate_max, 0.2 * rate_max);
}

}  // namespace
}  // namespace aeroblocks
