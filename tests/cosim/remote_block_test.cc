// A block behind RemoteBlock (served by a real Server over loopback TCP) against the same
// block in process: bit-identical outputs under the simulator's call sequences, one round
// trip per discrete hit, no allocation per step.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "runtime/core/errors.h"
#include "tests/cosim/cosim_test_support.h"
#include "tests/support/allocation_counter.h"  // counts every thread's allocations

namespace aeroblocks::cosim {
namespace {

using json = nlohmann::json;
using testing::bits;
using testing::make_local;
using testing::make_remote;
using testing::ServerThread;

RemoteBlock& as_remote(Block& b) { return dynamic_cast<RemoteBlock&>(b); }

// Inputs spanning the double range, with signed zeros and subnormals: any conversion on the
// way (text, float, rounding) would show in the bits.
std::vector<double> awkward_values(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0), exponent(-300.0, 300.0);
  std::vector<double> v(n);
  for (auto& x : v) x = mantissa(rng) * std::pow(10.0, exponent(rng));
  if (n > 0) v[0] = -0.0;
  if (n > 1) v[1] = std::numeric_limits<double>::denorm_min() * 3;
  return v;
}

TEST(CosimRemote, StatelessMatrixGainIsBitIdenticalToInProcess) {
  ServerThread server;
  const json params = {{"k", json::array({json::array({0.1, -1.0 / 3.0, 7.0}), json::array({1e-310, 2.0, -0.0})})}};
  auto local = make_local("math.gain", params, {3});
  auto remote = make_remote("math.gain", params, {3}, server.port());
  ASSERT_EQ(remote->outputs_decl()[0].width, 2);
  StandaloneBlock in_process(*local), proxied(*remote);
  local->initialize();
  remote->initialize();

  // A value by hand first: u = e1 picks the first column of K.
  const double e1[3] = {1.0, 0.0, 0.0};
  std::copy(e1, e1 + 3, proxied.packed_inputs().begin());
  proxied.evaluate_outputs(0.0, false);
  EXPECT_EQ(proxied.packed_outputs()[0], 0.1);
  EXPECT_EQ(proxied.packed_outputs()[1], 1e-310);

  std::mt19937_64 rng(7);
  for (int i = 0; i < 200; ++i) {
    const auto u = awkward_values(rng, 3);
    const double t = 1e-3 * i;
    std::copy(u.begin(), u.end(), in_process.packed_inputs().begin());
    std::copy(u.begin(), u.end(), proxied.packed_inputs().begin());
    in_process.evaluate_outputs(t, i % 2 == 0);
    proxied.evaluate_outputs(t, i % 2 == 0);
    ASSERT_EQ(bits(in_process.packed_outputs()), bits(proxied.packed_outputs())) << "evaluation " << i;
  }
  EXPECT_EQ(as_remote(*remote).requests_sent(), 201u);  // stateless: one exchange per evaluation
  remote->finish();
  EXPECT_NE(server.wait_for_log("ended cleanly after 201 requests"), "");
}

TEST(CosimRemote, InheritedWidthIsForwardedAndOutputWidthResynced) {
  ServerThread server;
  auto remote = make_remote("math.gain", {{"k", 2.5}}, {4}, server.port());
  ASSERT_EQ(remote->outputs_decl()[0].width, 4);  // the local declaration sized it from the input
  StandaloneBlock proxied(*remote);
  remote->initialize();
  const double u[4] = {1, -2, 0.5, 4};
  std::copy(u, u + 4, proxied.packed_inputs().begin());
  proxied.evaluate_outputs(0.0, false);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(proxied.packed_outputs()[i], 2.5 * u[i]);
  remote->finish();
}

// The simulator's sequence at a hit: outputs from the state before the update, then the
// update (whose inputs may have changed meanwhile: a delay in a loop), then commit.
void run_hits(StandaloneBlock& ex, int hits, double period, bool stale_inputs_at_outputs) {
  double previous_u = 0.0;
  for (int k = 0; k < hits; ++k) {
    const double t = k * period;
    const double u = k + 1.0;
    for (auto& x : ex.packed_inputs()) x = stale_inputs_at_outputs ? previous_u : u;
    ex.evaluate_outputs(t, false);
    for (auto& x : ex.packed_inputs()) x = u;
    ex.discrete_update(t);
    previous_u = u;
  }
}

TEST(CosimRemote, DiscreteBlockExchangesOncePerHitAndMatchesInProcess) {
  ServerThread server;
  const auto st = SampleTime::discrete(0.01);
  const json params = {{"z0", json::array({0.0, 0.5})}};
  auto local = make_local("cosimtest.accumulator", params, {2}, st);
  auto remote = make_remote("cosimtest.accumulator", params, {2}, server.port(), 5.0, st);
  EXPECT_EQ(remote->num_discrete_states(), 0);  // the server holds the state
  StandaloneBlock in_process(*local), proxied(*remote);
  local->initialize();
  remote->initialize();

  const int hits = 50;
  std::vector<std::vector<std::uint64_t>> expected, got;
  for (int k = 0; k < hits; ++k) {
    const double t = k * 0.01, u = k + 1.0;
    for (auto* ex : {&in_process, &proxied}) {
      for (auto& x : ex->packed_inputs()) x = u;
      ex->evaluate_outputs(t, false);
    }
    ASSERT_EQ(bits(in_process.packed_outputs()), bits(proxied.packed_outputs())) << "hit " << k;
    // By hand: z_k = z0 + sum_{j<k} (j + 1) = z0 + k (k + 1) / 2; zu = z_k + u_k.
    EXPECT_EQ(proxied.packed_outputs()[0], k * (k + 1) / 2.0);
    EXPECT_EQ(proxied.packed_outputs()[1], 0.5 + k * (k + 1) / 2.0);
    EXPECT_EQ(proxied.packed_outputs()[2], k * (k + 1) / 2.0 + u);
    in_process.discrete_update(t);
    proxied.discrete_update(t);
  }
  EXPECT_EQ(as_remote(*remote).requests_sent(), static_cast<std::uint64_t>(hits));  // ONE round trip per hit
  remote->finish();
}

TEST(CosimRemote, UpdateUsesTheInputsSeenAtUpdateTimeNotAtOutputTime) {
  // A delay in a feedback loop: its outputs are computed before its input is refreshed.
  ServerThread server;
  const auto st = SampleTime::discrete(0.01);
  auto local = make_local("cosimtest.accumulator", {}, {1}, st);
  auto remote = make_remote("cosimtest.accumulator", {}, {1}, server.port(), 5.0, st);
  StandaloneBlock in_process(*local), proxied(*remote);
  local->initialize();
  remote->initialize();
  run_hits(in_process, 20, 0.01, true);
  run_hits(proxied, 20, 0.01, true);
  in_process.evaluate_outputs(0.2, false);
  proxied.evaluate_outputs(0.2, false);
  EXPECT_EQ(bits(in_process.packed_outputs()), bits(proxied.packed_outputs()));
  EXPECT_EQ(proxied.packed_outputs()[0], 20 * 21 / 2.0);  // sum of the fresh inputs 1..20
  remote->finish();
}

TEST(CosimRemote, InternalCommittedStateAndUpdateTimesTravel) {
  // Like the CFD block: no state vector, state swapped in at commit, the update time matters.
  ServerThread server;
  const auto st = SampleTime::discrete(0.01);
  auto local = make_local("cosimtest.internal_sum", {}, {1}, st);
  auto remote = make_remote("cosimtest.internal_sum", {}, {1}, server.port(), 5.0, st);
  StandaloneBlock in_process(*local), proxied(*remote);
  local->initialize();
  remote->initialize();
  run_hits(in_process, 30, 0.01, false);
  run_hits(proxied, 30, 0.01, false);
  in_process.evaluate_outputs(0.3, false);
  proxied.evaluate_outputs(0.3, false);
  EXPECT_EQ(bits(in_process.packed_outputs()), bits(proxied.packed_outputs()));
  double s = 0.0;  // by hand: s += u_k (1 + t_k)
  for (int k = 0; k < 30; ++k) s += (k + 1.0) * (1.0 + k * 0.01);
  EXPECT_EQ(proxied.packed_outputs()[0], s);
  EXPECT_EQ(as_remote(*remote).requests_sent(), 31u);
  remote->finish();
}

TEST(CosimRemote, RepeatedEvaluationAtAHitIsCachedAndPostUpdateEvaluationSeesTheNewState) {
  ServerThread server;
  const auto st = SampleTime::discrete(0.5);
  auto remote = make_remote("cosimtest.accumulator", {}, {1}, server.port(), 5.0, st);
  StandaloneBlock proxied(*remote);
  remote->initialize();
  auto& r = as_remote(*remote);
  proxied.packed_inputs()[0] = 3.0;
  proxied.evaluate_outputs(0.0, false);
  proxied.evaluate_outputs(0.0, false);  // same time and inputs: no new exchange
  EXPECT_EQ(r.requests_sent(), 1u);
  proxied.packed_inputs()[0] = 4.0;  // changed inputs: a new exchange, same state
  proxied.evaluate_outputs(0.0, false);
  EXPECT_EQ(r.requests_sent(), 2u);
  EXPECT_EQ(proxied.packed_outputs()[0], 0.0);
  EXPECT_EQ(proxied.packed_outputs()[1], 4.0);
  proxied.discrete_update(0.0);          // z1 = 0 + 4
  proxied.evaluate_outputs(0.0, false);  // after the update, at the same instant
  EXPECT_EQ(r.requests_sent(), 3u);
  EXPECT_EQ(proxied.packed_outputs()[0], 4.0);
  // Two updates with no evaluation between: the first travels alone.
  proxied.discrete_update(0.5);  // z2 = 8
  proxied.discrete_update(1.0);  // z3 = 12
  EXPECT_EQ(r.requests_sent(), 4u);
  proxied.evaluate_outputs(1.5, false);
  EXPECT_EQ(proxied.packed_outputs()[0], 12.0);
  remote->finish();
}

TEST(CosimRemote, ModesAreSetOnlyOutsideIntegrationOnTheServer) {
  ServerThread server;
  auto remote = make_remote("cosimtest.sign_hold", {}, {1}, server.port());
  StandaloneBlock proxied(*remote);
  remote->initialize();
  proxied.packed_inputs()[0] = 2.0;
  proxied.evaluate_outputs(0.0, false);  // mode := +1
  EXPECT_EQ(proxied.packed_outputs()[0], 2.0);
  proxied.packed_inputs()[0] = -1.0;
  proxied.evaluate_outputs(0.1, true);  // frozen: y = (+1)(-1)
  EXPECT_EQ(proxied.packed_outputs()[0], -1.0);
  proxied.evaluate_outputs(0.1, false);  // free again: mode := -1, y = 1
  EXPECT_EQ(proxied.packed_outputs()[0], 1.0);
  remote->finish();
}

TEST(CosimRemote, ARunCanBeRepeatedWithFreshServerState) {
  ServerThread server;
  const auto st = SampleTime::discrete(0.1);
  auto remote = make_remote("cosimtest.accumulator", {}, {1}, server.port(), 5.0, st);
  for (int run = 0; run < 2; ++run) {
    StandaloneBlock proxied(*remote);
    remote->initialize();
    run_hits(proxied, 4, 0.1, false);
    proxied.evaluate_outputs(0.4, false);
    EXPECT_EQ(proxied.packed_outputs()[0], 10.0);  // 1 + 2 + 3 + 4, from z0 = 0 each run
    remote->finish();
  }
  EXPECT_NE(server.wait_for_log("session 2 "), "");
}

TEST(CosimRemote, BlocksWithContinuousStatesAreRefusedNamingTheBlock) {
  try {
    make_remote("cosimtest.integrator", {}, {1}, 5555, 1.0, std::nullopt, "wing");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().block, "wing");
    EXPECT_EQ(e.where().field, "remote");
    EXPECT_NE(std::string(e.what()).find("cannot run remotely: it has continuous states"), std::string::npos);
  }
}

TEST(CosimRemote, InvalidRemoteObjectsAreInputErrors) {
  ParamEnvironment env;
  auto declaration = [&] { return instantiate_block("math.gain", {}, env, "g"); };
  auto request = [](json remote) {
    RemoteBlockRequest r;
    r.id = "g";
    r.type = "math.gain";
    r.params = testing::resolved_params("math.gain", {});
    r.remote = std::move(remote);
    r.file = "d.json";
    return r;
  };
  auto field_of = [&](json remote) {
    try {
      RemoteBlock block(declaration(), request(std::move(remote)));
    } catch (const InputError& e) {
      return e.where().field + " | " + e.bare_message();
    }
    return std::string("no error");
  };
  EXPECT_NE(field_of({{"host", "h"}}).find("remote.port | missing"), std::string::npos);
  EXPECT_NE(field_of({{"port", 70000}}).find("remote.port | expected a whole number in [1, 65535]"), std::string::npos);
  EXPECT_NE(field_of({{"port", 1}, {"timeout_s", -1}}).find("remote.timeout_s"), std::string::npos);
  EXPECT_NE(field_of({{"port", 1}, {"timout_s", 1}}).find("did you mean 'timeout_s'"), std::string::npos);
  EXPECT_NE(field_of(json::array()).find("remote | expected an object"), std::string::npos);
}

TEST(CosimRemote, StepsAreAllocationFree) {
  ServerThread server;
  const auto st = SampleTime::discrete(0.01);
  auto remote = make_remote("cosimtest.accumulator", {{"z0", json::array({0, 0, 0})}}, {3}, server.port(), 5.0, st);
  StandaloneBlock proxied(*remote);
  remote->initialize();
  run_hits(proxied, 5, 0.01, false);  // warm up (Asio caches its handler memory)
  aeroblocks::testing::start_counting_allocations();
  for (int k = 5; k < 505; ++k) {
    proxied.evaluate_outputs(k * 0.01, false);
    proxied.discrete_update(k * 0.01);
  }
  EXPECT_EQ(aeroblocks::testing::stop_counting_allocations(), 0);  // neither the client nor the server thread allocated
  remote->finish();
}

TEST(CosimRemote, TwoServersAtOnce) {
  ServerThread aero, controller;
  const auto st = SampleTime::discrete(0.005);
  auto gain = make_remote("math.gain", {{"k", -3.0}}, {1}, aero.port());
  auto sum = make_remote("cosimtest.accumulator", {}, {1}, controller.port(), 5.0, st);
  auto gain_local = make_local("math.gain", {{"k", -3.0}}, {1});
  auto sum_local = make_local("cosimtest.accumulator", {}, {1}, st);
  StandaloneBlock g(*gain), s(*sum), gl(*gain_local), sl(*sum_local);
  gain->initialize();
  sum->initialize();
  // A loop: the accumulator integrates the gained copy of its own delayed output plus 1.
  for (int k = 0; k < 100; ++k) {
    const double t = k * 0.005;
    for (auto [sx, gx] : {std::pair{&s, &g}, std::pair{&sl, &gl}}) {
      sx->packed_inputs()[0] = 0.0;
      sx->evaluate_outputs(t, false);
      gx->packed_inputs()[0] = sx->packed_outputs()[0];
      gx->evaluate_outputs(t, false);
      sx->packed_inputs()[0] = 1.0 + 1e-3 * gx->packed_outputs()[0];
      sx->discrete_update(t);
    }
    ASSERT_EQ(bits(s.packed_outputs()), bits(sl.packed_outputs())) << "hit " << k;
    ASSERT_EQ(bits(g.packed_outputs()), bits(gl.packed_outputs())) << "hit " << k;
  }
  // By hand: z_{k+1} = z_k + 1 - 0.003 z_k from z_0 = 0, so z_99 = (1 - 0.997^99) / 0.003.
  EXPECT_NEAR(s.packed_outputs()[0], (1.0 - std::pow(0.997, 99)) / 0.003, 1e-9);
  gain->finish();
  sum->finish();
}

}  // namespace
}  // namespace aeroblocks::cosim
