// `dot`: the DOT text names every block, port and link, colours blocks by rate, and renders.
#include "editor-cli/dot.h"

#include <gtest/gtest.h>

#include "editor-cli/diagram_edit.h"
#include "edit_support.h"

using namespace aeroblocks;
using namespace aeroblocks::cli;
using aeroblocks::edit::Document;

namespace {
// A continuous integrator, two discrete rates (10 ms and 2 ms), a constant, and an
// inherited gain between the constant and the 10 ms delay.
Document multirate() {
  return Document::parse(R"({"format": "aeroblocks/1", "name": "multi",
    "blocks": [
      {"id": "c", "type": "source.constant", "params": {"value": 1}},
      {"id": "g", "type": "math.gain", "params": {"k": 2}},
      {"id": "slow", "type": "discrete.unit_delay", "params": {}, "sample_time": {"period": 0.01}},
      {"id": "fast", "type": "discrete.unit_delay", "params": {}, "sample_time": {"period": 0.002}},
      {"id": "i", "type": "continuous.integrator", "params": {}}],
    "links": [{"from": "c.y", "to": "g.u"}, {"from": "g.y", "to": "slow.u"},
              {"from": "slow.y", "to": "fast.u"}, {"from": "fast.y", "to": "i.u"}],
    "record": [{"signal": "i.y"}]})");
}
}  // namespace

TEST(Dot, DeclaredRatesColourEachRate) {
  const Document d = multirate();
  const RateMap rates = declared_rates(d, "multi.json");
  EXPECT_EQ(rates.at("i").kind, RateClass::kContinuous);
  EXPECT_EQ(rates.at("c").kind, RateClass::kConstant);
  EXPECT_EQ(rates.at("g").kind, RateClass::kInherited);
  EXPECT_EQ(rates.at("slow").kind, RateClass::kDiscrete);
  EXPECT_DOUBLE_EQ(rates.at("fast").period, 0.002);
  const auto colors = rate_colors(rates);
  EXPECT_NE(colors.at("slow"), colors.at("fast"));
  EXPECT_NE(colors.at("slow"), colors.at("i"));
  EXPECT_NE(colors.at("c"), colors.at("i"));

  const std::string dot = diagram_to_dot(d, "multi.json", rates);
  EXPECT_NE(dot.find("digraph \"multi\""), std::string::npos);
  EXPECT_NE(dot.find("\"c\":\"o_y\":e -> \"g\":\"i_u\":w;"), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"fast\":\"o_y\":e -> \"i\":\"i_u\":w;"), std::string::npos);
  EXPECT_NE(dot.find("{{<i_u> u}|{g|math.gain}|{<o_y> y}}"), std::string::npos) << dot;
  EXPECT_NE(dot.find("<o_y> y (rec)"), std::string::npos);  // recorded signals are marked
  EXPECT_NE(dot.find("fillcolor=\"" + colors.at("fast") + "\""), std::string::npos);
  EXPECT_NE(dot.find("discrete 0.002 s"), std::string::npos);
  EXPECT_NE(dot.find("sample rates"), std::string::npos);
  // The rate goes on a second line of the title field (a record line break, not a literal).
  EXPECT_NE(dot.find("{fast|discrete.unit_delay\\ndiscrete 0.002 s}"), std::string::npos) << dot;
}

TEST(Dot, ColouringTakesAResolvedRateMap) {
  // As the compiler resolves it, the gain inherits the constant's rate.
  RateMap rates = declared_rates(multirate(), "multi.json");
  rates["g"] = rates["c"];
  const auto colors = rate_colors(rates);
  EXPECT_EQ(colors.at("g"), colors.at("c"));
  // The fastest discrete rate takes the first discrete colour whatever the block order.
  RateMap swapped = rates;
  std::swap(swapped["slow"], swapped["fast"]);
  EXPECT_EQ(rate_colors(swapped).at("slow"), colors.at("fast"));
}

TEST(Dot, ResolvedRatesFollowTheDrivers) {
  const RateMap rates = resolved_rates(multirate(), "multi.json");
  // The gain is driven by the constant: constant (the compiler's lattice bottom), never
  // left as inherited once resolved.
  EXPECT_NE(rates.at("g").kind, RateClass::kInherited);
  EXPECT_EQ(rates.at("i").kind, RateClass::kContinuous);
  EXPECT_DOUBLE_EQ(rates.at("slow").period, 0.01);
}

class DotCommand : public test::TempDir {};

TEST_F(DotCommand, WritesTextAndPng) {
  const std::string f = path("multi.json");
  test::spit(f, edit::format_document(multirate()));
  const auto r = test::run_cli({"dot", f});
  EXPECT_NE(r.out.find("digraph"), std::string::npos);
  if (find_dot_program().empty()) {
    EXPECT_THROW(test::run_cli({"dot", f, "--png", path("multi.png")}), RunError);
    return;
  }
  test::run_cli({"dot", f, "--png", path("multi.png"), "-o", path("multi.dot")});
  const std::string png = test::slurp(path("multi.png"));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(test::slurp(path("multi.dot")), r.out);
}
