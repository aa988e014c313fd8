// Every registered block type against its own schema: the example parameters instantiate
// it, the documented ports are the declared ports, and the documented sample time is the
// declared one.
#include <gtest/gtest.h>

#include <cctype>
#include <set>

#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using testing::example_harness;

// A port doc name matches a declared port: exactly, or "u*" matches u1, u2, ...
bool doc_matches(const std::string& doc, const std::string& port) {
  if (doc.empty() || doc.back() != '*') return doc == port;
  const std::string stem = doc.substr(0, doc.size() - 1);
  if (port.size() <= stem.size() || port.compare(0, stem.size(), stem) != 0) return false;
  for (std::size_t i = stem.size(); i < port.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(port[i]))) return false;
  return true;
}

// Every declared port must be documented. With `every_doc_used`, every doc must also match a
// declared port (primitive blocks have no parameter-dependent ports; other families may
// document ports that only some parameter sets declare).
void expect_ports_documented(const std::vector<PortDoc>& docs, const std::vector<std::string>& ports,
                             const std::string& what, bool every_doc_used) {
  std::set<std::size_t> used;
  for (const auto& port : ports) {
    bool found = false;
    for (std::size_t d = 0; d < docs.size(); ++d) {
      if (doc_matches(docs[d].name, port)) {
        found = true;
        used.insert(d);
      }
    }
    EXPECT_TRUE(found) << what << " port '" << port << "' is not in the schema";
  }
  for (std::size_t d = 0; d < docs.size(); ++d) {
    if (every_doc_used) {
      EXPECT_TRUE(used.count(d)) << what << " port doc '" << docs[d].name << "' matches no declared port";
    }
    EXPECT_FALSE(docs[d].doc.empty()) << what << " port '" << docs[d].name << "' has no doc";
  }
}

const std::set<std::string> kPrimitiveFamilies = {"source", "math", "continuous", "nonlinear", "discrete", "sink"};

std::string family(const std::string& type) { return type.substr(0, type.find('.')); }

TEST(BlockSchemas, PrimitiveLibraryIsRegistered) {
  const auto types = BlockRegistry::global().types();
  const std::set<std::string> have(types.begin(), types.end());
  for (const char* t :
       {"source.constant", "source.step", "source.sine", "source.pulse", "source.ramp", "source.clock",
        "math.gain", "math.sum", "math.product", "math.mux", "math.demux", "math.abs", "math.min_max",
        "continuous.integrator", "continuous.state_space", "continuous.transfer_function",
        "nonlinear.saturation", "nonlinear.dead_zone", "nonlinear.relay", "discrete.zoh",
        "discrete.unit_delay", "discrete.state_space", "discrete.transfer_function",
        "discrete.integrator", "discrete.derivative", "discrete.delay", "sink.recorder"}) {
    EXPECT_TRUE(have.count(t)) << t << " is not registered";
  }
}

TEST(BlockSchemas, EveryTypeInstantiatesFromItsExampleAndMatchesItsSchema) {
  for (const auto& type : BlockRegistry::global().types()) {
    SCOPED_TRACE(type);
    const auto& schema = BlockRegistry::global().find(type)->schema;
    EXPECT_EQ(schema.type, type);
    EXPECT_FALSE(schema.summary.empty());
    EXPECT_FALSE(schema.description.empty());
    EXPECT_FALSE(schema.sample_time.empty());
    for (const auto& p : schema.params) {
      EXPECT_FALSE(p.doc.empty()) << "parameter " << p.name << " has no doc";
      const bool physical = p.kind == ParamKind::kNumber || p.kind == ParamKind::kVector ||
                            p.kind == ParamKind::kMatrix;
      if (physical && kPrimitiveFamilies.count(family(type)) > 0) {
        EXPECT_FALSE(p.unit.empty()) << "parameter " << p.name << " has no unit";
      }
    }
    std::optional<SampleTime> given;
    std::unique_ptr<testing::BlockHarness> h;
    try {
      h = example_harness(type, &given);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "example_params do not instantiate: " << e.what();
      continue;
    }
    const Block& b = h->block();
    std::vector<std::string> ins, outs;
    for (const auto& p : b.inputs()) ins.push_back(p.name);
    for (const auto& p : b.outputs_decl()) outs.push_back(p.name);
    const bool primitive = kPrimitiveFamilies.count(family(type)) > 0;
    expect_ports_documented(schema.inputs, ins, "input", primitive);
    expect_ports_documented(schema.outputs, outs, "output", primitive);
    for (std::size_t o = 0; o < b.outputs_decl().size(); ++o) {
      for (int i : b.outputs_decl()[o].feedthrough) {
        EXPECT_TRUE(i >= 0 && i < static_cast<int>(b.inputs().size())) << "bad feedthrough index";
      }
    }
    // The documented sample time names the declared kind. (Other families may document
    // parameter-dependent rates in other words.)
    if (!primitive) continue;
    const std::string words = schema.sample_time;
    const SampleKind kind = b.sample_time().kind;
    if (given) {
      EXPECT_EQ(words.rfind("discrete", 0), 0u) << "asks for a sample_time but documents: " << words;
      EXPECT_EQ(kind, SampleKind::kDiscrete);
    } else if (words.rfind("continuous", 0) == 0) {
      EXPECT_EQ(kind, SampleKind::kContinuous);
    } else if (words.rfind("inherited", 0) == 0) {
      EXPECT_EQ(kind, SampleKind::kInherited);
    } else if (words.rfind("constant", 0) == 0) {
      EXPECT_EQ(kind, SampleKind::kConstant);
    }
  }
}

}  // namespace
}  // namespace aeroblocks
