// control.pi: the continuous law against its closed form, the discrete difference equations
// by hand, continuous-vs-discrete convergence with the period (order 2 for Tustin, 1 for
// Euler), and the clamping anti-windup in both forms.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/block_harness.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;

const nlohmann::json kGains = {{"kp", {2.0, -3.0}}, {"ki", {5.0, 0.5}}, {"anti_windup", "none"}};

TEST(Pi, DeclarationsContinuousAndDiscrete) {
  BlockHarness c("control.pi", kGains);
  EXPECT_EQ(c.block().inputs()[0].width, 2);
  EXPECT_EQ(c.block().num_continuous_states(), 2);
  EXPECT_EQ(c.block().sample_time().kind, SampleKind::kContinuous);
  EXPECT_TRUE(c.block().output_depends_on(0, 0));
  EXPECT_TRUE(c.block().is_linear_time_invariant());
  BlockHarness d("control.pi", kGains, {}, SampleTime::discrete(0.005));
  EXPECT_EQ(d.block().num_discrete_states(), 2);
  EXPECT_EQ(d.block().num_continuous_states(), 0);
  EXPECT_EQ(d.block().sample_time().kind, SampleKind::kDiscrete);
  // Pure integral, forward Euler: u_k = ki z_k reads no input at the hit.
  BlockHarness fe("control.pi", {{"kp", {0.0}}, {"ki", {1.0}}, {"discretization", "forward_euler"}}, {},
                  SampleTime::discrete(0.01));
  EXPECT_FALSE(fe.block().output_depends_on(0, 0));
  EXPECT_THROW(BlockHarness("control.pi", {{"kp", {1.0, 2.0}}, {"ki", {1.0}}}), InputError);
  EXPECT_THROW(BlockHarness("control.pi", {{"kp", {1.0}}, {"ki", {1.0}}, {"discretization", "euler"}}),
               InputError);
}

// Constant q: u(t) = kp.q + ki.q t, exactly (RK4 is exact on a linear ramp).
TEST(Pi, ContinuousIsProportionalPlusIntegral) {
  BlockHarness h("control.pi", kGains);
  h.set_input(0, {0.3, -0.1});
  const double kpq = 2.0 * 0.3 + 3.0 * 0.1, kiq = 5.0 * 0.3 - 0.5 * 0.1;
  EXPECT_NEAR(h.output(0)[0], kpq, 1e-15);
  h.integrate(1.5, 10);
  EXPECT_NEAR(h.output(0, true)[0], kpq + kiq * 1.5, 1e-12);
}

// The difference equation by hand: I_k = T sum_{j<k} q_j + beta T q_k.
TEST(Pi, DiscreteDifferenceEquationsByHand) {
  const double T = 0.1;
  const std::vector<double> q = {1.0, -2.0, 0.5, 3.0};
  for (const auto& [name, beta] : std::vector<std::pair<std::string, double>>{
           {"tustin", 0.5}, {"forward_euler", 0.0}, {"backward_euler", 1.0}}) {
    BlockHarness h("control.pi", {{"kp", {0.7}}, {"ki", {4.0}}, {"discretization", name}, {"anti_windup", "none"}},
                   {}, SampleTime::discrete(T));
    double sum = 0.0;
    for (double qk : q) {
      h.set_input(0, {qk});
      const double expected = 0.7 * qk + 4.0 * (T * sum + beta * T * qk);
      EXPECT_NEAR(h.output(0)[0], expected, 1e-14) << name;
      h.step_discrete();
      sum += qk;
    }
  }
}

// q(t) = sin(3t) + 0.5 sin(5t): the discrete output at t = 1 converges to the continuous
// closed form u = kp q + ki ((1 - cos 3t)/3 + 0.1 (1 - cos 5t)) as T shrinks: order 2 (Tustin),
// 1 (Euler). (q(0) = 0: the trapezoidal integrator's start, I_0 = T/2 q_0 as in Simulink's
// discrete integrator, adds an O(T) term when q_0 != 0.)
TEST(Pi, DiscreteConvergesToContinuousAsThePeriodShrinks) {
  auto q = [](double t) { return std::sin(3 * t) + 0.5 * std::sin(5 * t); };
  const double kp = 1.5, ki = 4.0, t_end = 1.0;
  const double exact = kp * q(t_end) + ki * ((1 - std::cos(3 * t_end)) / 3 + 0.1 * (1 - std::cos(5 * t_end)));
  // The continuous block itself, RK4 with the input at the step midpoints.
  BlockHarness c("control.pi", {{"kp", {kp}}, {"ki", {ki}}, {"anti_windup", "none"}});
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    c.set_input(0, {q((k + 0.5) * t_end / n)});
    c.integrate(t_end / n, 1);
  }
  c.set_input(0, {q(t_end)});
  EXPECT_NEAR(c.output(0, true)[0], exact, 1e-6);

  for (const auto& [name, order] : std::vector<std::pair<std::string, double>>{{"tustin", 2.0}, {"backward_euler", 1.0}}) {
    std::vector<double> errors;
    for (int steps : {50, 100, 200, 400, 800}) {
      const double T = t_end / steps;
      BlockHarness d("control.pi", {{"kp", {kp}}, {"ki", {ki}}, {"discretization", name}, {"anti_windup", "none"}},
                     {}, SampleTime::discrete(T));
      double u = 0.0;
      for (int k = 0; k <= steps; ++k) {
        d.set_input(0, {q(k * T)});
        u = d.output(0)[0];
        d.step_discrete();
      }
      errors.push_back(std::abs(u - exact));
    }
    for (std::size_t i = 1; i < errors.size(); ++i) {
      EXPECT_NEAR(std::log2(errors[i - 1] / errors[i]), order, 0.15) << name << " halving " << i;
    }
    EXPECT_LT(errors.back(), order == 2.0 ? 1e-5 : 1e-2) << name;
  }
}

// Discrete clamping: while kp q + ki I > u_max and ki q > 0 the integral stops; when q
// reverses it integrates again at once.
TEST(Pi, DiscreteClampingAntiWindup) {
  const double T = 0.01, u_max = 0.2;
  BlockHarness h("control.pi", {{"kp", {0.1}}, {"ki", {10.0}}, {"u_max", u_max}}, {}, SampleTime::discrete(T));
  h.set_input(0, {1.0});
  double last = 0;
  for (int k = 0; k < 100; ++k) {
    last = h.output(0)[0];
    h.step_discrete();
  }
  // Integration stopped at the first sample whose output exceeded u_max: z_k = T * k until
  // 0.1 + 10 (z + T/2) > 0.2, i.e. z + 0.005 > 0.01 -> z = 0.01 (k = 1), then frozen.
  EXPECT_NEAR(h.xd()[0], 0.01, 1e-15);
  EXPECT_NEAR(last, 0.1 + 10.0 * (0.01 + 0.005), 1e-14);
  h.set_input(0, {-1.0});
  h.step_discrete();
  EXPECT_NEAR(h.xd()[0], 0.0, 1e-15);  // integrating again (ki q < 0 unwinds)
  // Without anti-windup it keeps integrating.
  BlockHarness w("control.pi", {{"kp", {0.1}}, {"ki", {10.0}}, {"u_max", u_max}, {"anti_windup", "none"}}, {},
                 SampleTime::discrete(T));
  w.set_input(0, {1.0});
  for (int k = 0; k < 100; ++k) w.step_discrete();
  EXPECT_NEAR(w.xd()[0], 1.0, 1e-12);
  // limit_output clamps the command too.
  BlockHarness l("control.pi", {{"kp", {1.0}}, {"ki", {0.0}}, {"u_max", u_max}, {"limit_output", true}}, {},
                 SampleTime::discrete(T));
  l.set_input(0, {-5.0});
  EXPECT_EQ(l.output(0)[0], -u_max);
}

// Continuous clamping: a mode frozen at the located crossing of u - u_max, released when
// ki q changes sign.
TEST(Pi, ContinuousClampingAntiWindupByModes) {
  const double u_max = 0.2;
  BlockHarness h("control.pi", {{"kp", {0.05}}, {"ki", {2.0}}, {"u_max", u_max}});
  EXPECT_EQ(h.block().num_modes(), 1);
  EXPECT_EQ(h.block().num_zero_crossings(), 3);
  h.set_input(0, {1.0});
  h.output(0);
  EXPECT_EQ(h.modes()[0], 0);
  // u = 0.05 + 2 z, z = t: crosses u_max at t = 0.075.
  double t = 0.0;
  const double dt = 1e-3;
  while (h.zero_crossings()[0] < 0.0) {
    h.integrate(dt, 1);
    t += dt;
  }
  EXPECT_NEAR(t, 0.075, dt);
  h.on_zero_crossing({+1, 0, 0});
  EXPECT_EQ(h.modes()[0], 1);
  const double z_frozen = h.x()[0];
  h.integrate(1.0, 10);
  EXPECT_EQ(h.x()[0], z_frozen);  // no windup
  // The input reverses: ki q falls through 0 -> integrating again.
  h.set_input(0, {-0.5});
  h.on_zero_crossing({0, 0, -1});
  EXPECT_EQ(h.modes()[0], 0);
  h.integrate(0.1, 10);
  EXPECT_NEAR(h.x()[0], z_frozen - 0.05, 1e-12);
  // At a hit, a state clearly beyond the limit with ki q > 0 freezes.
  h.x()[0] = 1.0;
  h.set_input(0, {1.0});
  h.output(0);
  EXPECT_EQ(h.modes()[0], 1);
}

}  // namespace
}  // namespace aeroblocks
