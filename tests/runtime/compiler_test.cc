// Compile-time checks: each class of bad input is rejected with a message that names the
// file, the block, the field or port, and what was expected.
#include <gtest/gtest.h>

#include "tests/runtime/diagram_fixtures.h"

namespace aeroblocks {
namespace {

using nlohmann::ordered_json;
using testing::compile_error;
using testing::compile_json;
using testing::diagram;

ordered_json gain(const std::string& id, double k = 2.0) {
  return {{"id", id}, {"type", "math.gain"}, {"params", {{"k", k}}}};
}
ordered_json constant(const std::string& id, ordered_json value = 1.0) {
  return {{"id", id}, {"type", "source.constant"}, {"params", {{"value", value}}}};
}
ordered_json link(const std::string& from, const std::string& to) { return {{"from", from}, {"to", to}}; }

void expect_error(const ordered_json& doc, const std::string& block, const std::string& field_part,
                  const std::string& message_part) {
  const InputError e = compile_error(doc);
  EXPECT_EQ(e.where().file, "test.json") << e.what();
  EXPECT_EQ(e.where().block, block) << e.what();
  EXPECT_NE(e.where().field.find(field_part), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find(message_part), std::string::npos) << e.what();
}

TEST(Compiler, UnknownTypeSuggestsTheClosestNames) {
  expect_error(diagram({{{"id", "g"}, {"type", "math.gian"}}}, ordered_json::array(), ordered_json::array()), "g", "type",
               "did you mean 'math.gain'");
}

TEST(Compiler, UnknownParameterIsNamed) {
  auto doc = diagram({constant("c"), {{"id", "g"}, {"type", "math.gain"}, {"params", {{"gain", 2}}}}},
                     {link("c.y", "g.u")}, ordered_json::array());
  expect_error(doc, "g", "gain", "unknown parameter");
}

TEST(Compiler, MissingRequiredParameterIsNamed) {
  auto doc = diagram({{{"id", "ss"}, {"type", "continuous.state_space"}, {"params", {{"A", {{1.0}}}}}}},
                     ordered_json::array(), ordered_json::array());
  expect_error(doc, "ss", "B", "missing required parameter");
}

TEST(Compiler, WrongParameterTypeIsNamed) {
  auto doc = diagram({constant("c"), {{"id", "g"}, {"type", "math.gain"}, {"params", {{"k", true}}}}},
                     {link("c.y", "g.u")}, ordered_json::array());
  expect_error(doc, "g", "k", "expected");
}

TEST(Compiler, ParameterOutOfRangeIsNamed) {
  auto doc = diagram({{{"id", "s"}, {"type", "source.sine"}, {"params", {{"frequency", -1.0}}}}},
                     ordered_json::array(), ordered_json::array());
  expect_error(doc, "s", "frequency", "out of range");
}

TEST(Compiler, ExpressionParametersUseTheDiagramParameters) {
  auto doc = diagram({constant("c"), {{"id", "g"}, {"type", "math.gain"}, {"params", {{"k", "2*w+1"}}}}},
                     {link("c.y", "g.u")}, {{{"signal", "g.y"}}});
  doc["parameters"] = {{"w", 3.0}};
  auto d = compile_json(doc);
  Simulator sim(*d);
  auto r = sim.run();
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.at(0, 1), 7.0);
  // A bad expression names the field.
  doc["blocks"][1]["params"]["k"] = "2*nope";
  expect_error(doc, "g", "k", "nope");
}

TEST(Compiler, InputWithoutDriverIsAnError) {
  expect_error(diagram({gain("g")}, ordered_json::array(), ordered_json::array()), "g", "u", "has no driver");
}

TEST(Compiler, InputWithTwoDriversIsAnError) {
  auto doc = diagram({constant("a"), constant("b"), gain("g")}, {link("a.y", "g.u"), link("b.y", "g.u")},
                     ordered_json::array());
  expect_error(doc, "g", "links/1", "two drivers");
}

TEST(Compiler, UnknownPortsAreNamedWithTheBlocksPorts) {
  auto doc = diagram({constant("a"), gain("g")}, {link("a.out", "g.u")}, ordered_json::array());
  expect_error(doc, "a", "links/0/from", "no output port 'out'");
  doc["links"][0] = link("a.y", "g.x");
  expect_error(doc, "g", "links/0/to", "inputs: u");
  doc["links"][0] = link("nobody.y", "g.u");
  expect_error(doc, "", "links/0/from", "no block with id 'nobody'");
}

TEST(Compiler, WidthMismatchIsAnError) {
  auto doc = diagram({constant("a", {1.0, 2.0, 3.0}),
                      {{"id", "g"}, {"type", "math.gain"}, {"params", {{"k", {{1.0, 2.0}}}}}}},
                     {link("a.y", "g.u")}, ordered_json::array());
  expect_error(doc, "g", "u", "width mismatch: a.y has width 3 but input 'u' expects 2");
}

TEST(Compiler, InheritedWidthsPropagate) {
  auto doc = diagram({constant("a", {1.0, 2.0, 3.0}), gain("g"), gain("h")}, {link("a.y", "g.u"), link("g.y", "h.u")},
                     {{{"signal", "h.y"}, {"name", "v"}}});
  auto d = compile_json(doc);
  EXPECT_EQ(d->records[0].width, 3);
  EXPECT_EQ(d->records[0].names, (std::vector<std::string>{"v_1", "v_2", "v_3"}));
}

TEST(Compiler, SampleTimeNotAWholeNumberOfTicksIsAnError) {
  auto doc = diagram({constant("c"), {{"id", "z"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.00015}}}}},
                     {link("c.y", "z.u")}, ordered_json::array());
  doc["time"]["tick"] = 1e-4;
  expect_error(doc, "z", "sample_time/period", "not a whole number of ticks");
}

TEST(Compiler, ContinuousStateBlockRefusesASampleTime) {
  auto doc = diagram({constant("c"), {{"id", "i"}, {"type", "continuous.integrator"}, {"sample_time", {{"period", 0.1}}}}},
                     {link("c.y", "i.u")}, ordered_json::array());
  expect_error(doc, "i", "sample_time", "continuous state");
}

TEST(Compiler, AlgebraicLoopIsRejectedWithItsPath) {
  // c -> sum -> g1 -> g2 -> sum: a loop through direct-feedthrough ports only.
  auto doc = diagram({constant("c"), {{"id", "sum"}, {"type", "math.sum"}, {"params", {{"signs", "+-"}}}}, gain("g1"), gain("g2")},
                     {link("c.y", "sum.u1"), link("sum.y", "g1.u"), link("g1.y", "g2.u"), link("g2.y", "sum.u2")},
                     ordered_json::array());
  const InputError e = compile_error(doc);
  const std::string msg = e.what();
  EXPECT_NE(msg.find("algebraic loop"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sum.y -> g1.u -> g1.y -> g2.u -> g2.y -> sum.u2 -> sum.y"), std::string::npos) << msg;
}

TEST(Compiler, LoopThroughAStateIsNotAlgebraic) {
  // The same loop with an integrator instead of a gain: the integrator output is its state.
  auto doc = diagram({constant("c"), {{"id", "sum"}, {"type", "math.sum"}, {"params", {{"signs", "+-"}}}}, gain("g1"),
                      {{"id", "int"}, {"type", "continuous.integrator"}}},
                     {link("c.y", "sum.u1"), link("sum.y", "g1.u"), link("g1.y", "int.u"), link("int.y", "sum.u2")},
                     {{{"signal", "int.y"}, {"name", "x"}}});
  auto d = compile_json(doc);
  // x' = 2 (1 - x), x(0) = 0: x = 1 - exp(-2 t).
  Simulator sim(*d);
  auto r = sim.run();
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.at(r.rows() - 1, 1), 1 - std::exp(-2.0), 1e-7);
}

TEST(Compiler, InheritedBlocksTakeTheRateOfTheirDrivers) {
  auto doc = diagram({constant("c"), {{"id", "z"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.01}}}},
                      gain("g"), gain("k"), {{"id", "s"}, {"type", "source.sine"}}, gain("m")},
                     {link("c.y", "z.u"), link("z.y", "g.u"), link("c.y", "k.u"), link("s.y", "m.u")}, ordered_json::array());
  auto d = compile_json(doc);
  EXPECT_EQ(d->blocks[d->find_block("g")].kind, RateKind::kDiscrete);
  EXPECT_EQ(d->blocks[d->find_block("k")].kind, RateKind::kConstant);
  EXPECT_EQ(d->blocks[d->find_block("m")].kind, RateKind::kContinuous);
}

// A discrete signal read at another rate is usually a mistake (warned), unless the reader is a
// rate transition: a zero-order hold at an offset is how a computation delay is modelled.
TEST(Compiler, RateChangeWarnsUnlessTheReaderIsAHold) {
  const ordered_json z1 = {{"id", "z1"}, {"type", "discrete.zoh"}, {"sample_time", {{"period", 0.01}}}};
  const ordered_json late_gain = {{"id", "late"}, {"type", "math.gain"}, {"params", {{"k", 2.0}}},
                                  {"sample_time", {{"period", 0.01}, {"offset", 0.002}}}};
  const ordered_json late_hold = {{"id", "late"}, {"type", "discrete.zoh"},
                                  {"sample_time", {{"period", 0.01}, {"offset", 0.002}}}};
  auto warned = compile_json(diagram({constant("c"), z1, late_gain}, {link("c.y", "z1.u"), link("z1.y", "late.u")},
                                     ordered_json::array()));
  auto rate_warnings = [](const CompiledDiagram& d) {
    int n = 0;
    for (const auto& w : d.warnings) n += w.find("rate change without a hold: z1") != std::string::npos;
    return n;
  };
  EXPECT_EQ(rate_warnings(*warned), 1);
  auto held = compile_json(diagram({constant("c"), z1, late_hold}, {link("c.y", "z1.u"), link("z1.y", "late.u")},
                                   ordered_json::array()));
  EXPECT_EQ(rate_warnings(*held), 0);
}

// An output left unread is legal (the structure's accelerations and energy often are); a block
// none of whose outputs is read or recorded is warned about, once, naming its outputs.
TEST(Compiler, WarnsOfABlockWhoseOutputsAreAllUnread) {
  const ordered_json mux = {{"id", "m"}, {"type", "math.mux"}, {"params", {{"n", 2}}}};
  const ordered_json demux = {{"id", "d"}, {"type", "math.demux"}, {"params", {{"widths", {1, 1}}}}};
  auto warnings_about = [](const CompiledDiagram& d, const std::string& id) {
    int n = 0;
    for (const auto& w : d.warnings) n += w.find("block '" + id + "'") != std::string::npos;
    return n;
  };
  // d.y1 read, d.y2 not: no warning.
  auto partly = compile_json(diagram({constant("c"), constant("c2"), mux, demux, gain("g")},
                                     {link("c.y", "m.u1"), link("c2.y", "m.u2"), link("m.y", "d.u"), link("d.y1", "g.u")},
                                     ordered_json::array({{{"signal", "g.y"}}})));
  EXPECT_EQ(warnings_about(*partly, "d"), 0);
  // Neither output of d read: one warning naming both.
  auto none = compile_json(diagram({constant("c"), constant("c2"), mux, demux},
                                   {link("c.y", "m.u1"), link("c2.y", "m.u2"), link("m.y", "d.u")},
                                   ordered_json::array()));
  ASSERT_EQ(warnings_about(*none, "d"), 1);
  for (const auto& w : none->warnings) {
    if (w.find("block 'd'") != std::string::npos) {
      EXPECT_NE(w.find("(y1, y2)"), std::string::npos) << w;
    }
  }
}

TEST(Compiler, BlockWithMixedFeedthroughIsEvaluatedAgainAfterItsLaterInputs) {
  // A state-space block with D = 0 reads nothing directly: a loop through it is fine, and
  // its position in the schedule does not depend on the file order.
  auto doc = diagram({gain("g"), {{"id", "p"}, {"type", "continuous.state_space"},
                                  {"params", {{"A", {{-1.0}}}, {"B", {{1.0}}}, {"C", {{1.0}}}}}}},
                     {link("p.y", "g.u"), link("g.y", "p.u")}, ordered_json::array());
  auto d = compile_json(doc);
  ASSERT_EQ(d->schedule.size(), 2u);
  EXPECT_EQ(d->blocks[d->schedule[0]].id, "p");
  EXPECT_EQ(d->blocks[d->schedule[1]].id, "g");
}

TEST(Compiler, DuplicateBlockIdIsAnError) {
  const auto doc = diagram({constant("c"), constant("c")}, ordered_json::array(), ordered_json::array());
  try {
    parse_diagram(doc, "test.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().block, "c");
    EXPECT_NE(std::string(e.what()).find("duplicate block id"), std::string::npos);
  }
}

TEST(Compiler, UnconnectedInputsAreAllowedWhileEditing) {
  auto doc = diagram({gain("g")}, ordered_json::array(), ordered_json::array());
  CompileOptions editing;
  editing.allow_unconnected_inputs = true;
  EXPECT_NO_THROW(compile_json(doc, editing));
}

}  // namespace
}  // namespace aeroblocks
