// The simulation loop allocates nothing after initialization: a global operator new that
// counts calls, around advance_to() of a hybrid diagram (continuous plant, discrete
// controller, zero crossings, recording at a fixed period).
#include <gtest/gtest.h>

#include "tests/support/allocation_counter.h"

#include "tests/runtime/diagram_fixtures.h"


namespace aeroblocks {
namespace {

using nlohmann::ordered_json;

TEST(Allocation, SimulationLoopAllocatesNothingAfterInitialization) {
  // Plant x'' = -x - 0.1 x' + u; a sampled PI-like discrete state space on x; a saturation
  // with zero crossings between them; a step source; a sine disturbance.
  auto doc = testing::diagram(
      {{{"id", "plant"}, {"type", "continuous.state_space"},
        {"params", {{"A", {{0.0, 1.0}, {-1.0, -0.1}}}, {"B", {{0.0, 0.0}, {1.0, 1.0}}}, {"C", {{1.0, 0.0}}}, {"x0", {1.0, 0.0}}}}},
       {{"id", "sampler"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.01}}}},
       {{"id", "ctl"}, {"type", "discrete.state_space"}, {"sample_time", {{"period", 0.01}}},
        {"params", {{"A", {{1.0}}}, {"B", {{0.01}}}, {"C", {{-0.5}}}, {"D", {{-2.0}}}}}},
       {{"id", "sat"}, {"type", "nonlinear.saturation"}, {"params", {{"lower", -0.5}, {"upper", 0.5}}}},
       {{"id", "lag"}, {"type", "continuous.transfer_function"}, {"params", {{"num", {1.0}}, {"den", {0.05, 1.0}}}}},
       {{"id", "dist"}, {"type", "source.sine"}, {"params", {{"amplitude", 0.3}, {"frequency", 0.5}}}},
       {{"id", "kick"}, {"type", "source.step"}, {"params", {{"time", 2.0}, {"after", 0.2}}}},
       {{"id", "sum"}, {"type", "math.sum"}, {"params", {{"signs", "++"}}}},
       {{"id", "mux"}, {"type", "math.mux"}}},
      {{{"from", "plant.y"}, {"to", "sampler.u"}}, {{"from", "sampler.y"}, {"to", "ctl.u"}},
       {{"from", "ctl.y"}, {"to", "lag.u"}}, {{"from", "lag.y"}, {"to", "sat.u"}},
       {{"from", "dist.y"}, {"to", "sum.u1"}}, {{"from", "kick.y"}, {"to", "sum.u2"}},
       {{"from", "sat.y"}, {"to", "mux.u1"}}, {{"from", "sum.y"}, {"to", "mux.u2"}}, {{"from", "mux.y"}, {"to", "plant.u"}}},
      {{{"signal", "plant.y"}, {"name", "x"}}, {{"signal", "sat.y"}, {"name", "u"}}}, 10.0);
  doc["output"] = {{"period", 0.001}};
  auto d = testing::compile_json(doc);
  Simulator sim(*d);
  sim.initialize();
  sim.advance_to(d->to_ticks(0.5, "", ""));  // let every lazy path run once
  testing::start_counting_allocations();
  sim.advance_to(d->stop_tick);
  const long allocations = testing::stop_counting_allocations();
  EXPECT_EQ(allocations, 0);
  sim.finish();
  const auto r = sim.take_result();
  EXPECT_EQ(r.rows(), 10001u);
  EXPECT_GT(sim.stats().events, 0);        // the saturation switched
  EXPECT_GT(sim.stats().sample_hits, 900);
}

}  // namespace
}  // namespace aeroblocks
