// aeroservo.quasi_steady_aero against the bact.md forces evaluated by hand: lift and moment
// written in their physical form (alpha, alpha', pitch rate, flap), not as matrices.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/aeroservo/bact_model.h"
#include "tests/support/block_harness.h"

namespace aeroblocks {
namespace {

using testing::bact;
using testing::BlockHarness;

TEST(QuasiSteadyAero, PortsFeedthroughAndLti) {
  BlockHarness h("aeroservo.quasi_steady_aero", {{"reference", "bact"}, {"V", 100.0}});
  const Block& b = h.block();
  ASSERT_EQ(b.inputs().size(), 3u);
  EXPECT_EQ(b.inputs()[0].name, "q");
  EXPECT_EQ(b.inputs()[1].name, "qdot");
  EXPECT_EQ(b.inputs()[2].name, "flap");
  const int Q = b.output_index("Q"), Ma = b.output_index("Ma");
  EXPECT_EQ(b.outputs_decl()[Ma].width, 4);
  for (int in = 0; in < 3; ++in) {
    EXPECT_TRUE(b.output_depends_on(Q, in));
    EXPECT_FALSE(b.output_depends_on(Ma, in));
  }
  EXPECT_EQ(b.num_continuous_states(), 0);
  EXPECT_EQ(b.sample_time().kind, SampleKind::kInherited);
  EXPECT_TRUE(b.is_linear_time_invariant());
}

// Every aerodynamic derivative non-zero so that each term of bact.md is exercised.
TEST(QuasiSteadyAero, ForcesMatchBactMdByHand) {
  const double V = 113.7;
  const double cl_ad = 0.31, cm_ad = -0.22, cl_q = 1.1, cl_dd = 0.05, cm_dd = -0.02;
  BlockHarness h("aeroservo.quasi_steady_aero",
                 {{"reference", "bact"}, {"V", V}, {"CL_alphadot", cl_ad}, {"CM_alphadot", cm_ad},
                  {"CL_q", cl_q}, {"CL_deltadot", cl_dd}, {"CM_deltadot", cm_dd}});
  const double hh = 0.004, th = 0.021, hd = 0.13, thd = -0.47;
  const double delta = 0.06, delta_d = 0.8, delta_dd = 12.0;
  const double hdd = -2.5, thdd = 7.0;  // for the added-mass term only
  h.set_input("q", {hh, th});
  h.set_input("qdot", {hd, thd});
  h.set_input("flap", {delta, delta_d, delta_dd});
  const auto Q = h.output("Q");
  const auto Ma = h.output("Ma");

  // By hand, bact.md with rho fixed: q_dyn = rho V^2/2; alpha = theta + (h' + l theta')/V;
  // the pitch-rate and alpha' derivatives are per La/V; alpha' = theta' + (h'' + l theta'')/V.
  const double rho = bact("/flow/rho/value"), c = bact("/geometry/c/value");
  const double S = bact("/geometry/S/value"), l = bact("/geometry/l/value");
  const double La = bact("/geometry/La/value");
  const double cl_a = bact("/aero_derivatives/CL_alpha/value");
  const double cm_a = bact("/aero_derivatives/CM_alpha/value");
  const double cm_q = bact("/aero_derivatives/CM_q/value");
  const double cl_d = bact("/aero_derivatives/CL_delta/value");
  const double cm_d = bact("/aero_derivatives/CM_delta/value");
  const double qdyn = 0.5 * rho * V * V;
  const double alpha = th + (hd + l * thd) / V;
  const double k = La / V;  // reduced-rate factor
  // Without the added-mass part (alpha' without its h'', theta'' contribution).
  const double lift = qdyn * S *
                      (cl_a * alpha + k * (cl_ad + cl_q) * thd + cl_d * delta + k * cl_dd * delta_d);
  const double moment = qdyn * S * c *
                        (cm_a * alpha + k * (cm_ad + cm_q) * thd + cm_d * delta + k * cm_dd * delta_d);
  EXPECT_NEAR(Q[0], -lift, 1e-9 * std::abs(lift));
  EXPECT_NEAR(Q[1], moment, 1e-9 * std::abs(moment));

  // The added-mass port times q'' gives the alpha' part from h'' and theta''.
  const double accel_alpha = (hdd + l * thdd) / V;
  const double lift_added = qdyn * S * k * cl_ad * accel_alpha;
  const double moment_added = qdyn * S * c * k * cm_ad * accel_alpha;
  EXPECT_NEAR(Ma[0] * hdd + Ma[1] * thdd, -lift_added, 1e-9 * std::abs(lift_added));
  EXPECT_NEAR(Ma[2] * hdd + Ma[3] * thdd, moment_added, 1e-9 * std::abs(moment_added));
}

TEST(QuasiSteadyAero, BactAddedMassIsZeroAndAirspeedTakesAnExpression) {
  BlockHarness h("aeroservo.quasi_steady_aero", {{"reference", "bact"}, {"V", "1.05*V_F"}}, {}, std::nullopt,
                 {{"V_F", 108.66}});
  for (double v : h.output("Ma")) EXPECT_EQ(v, 0.0);  // CL_alphadot = CM_alphadot = 0 in bact.json
  // Pure pitch: Q_theta = q_dyn S c CM_alpha theta at V = 1.05 V_F.
  h.set_input("q", {0.0, 0.01});
  const double V = 1.05 * 108.66;
  const double expected = 0.5 * bact("/flow/rho/value") * V * V * bact("/geometry/S/value") *
                          bact("/geometry/c/value") * bact("/aero_derivatives/CM_alpha/value") * 0.01;
  EXPECT_NEAR(h.output("Q")[1], expected, 1e-12 * expected);
}

}  // namespace
}  // namespace aeroblocks
