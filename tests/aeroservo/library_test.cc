// The aeroservo block schemas: every number declares a unit, a default or a reference path;
// every example parameter set builds; bact.json holds every reference path.
#include <gtest/gtest.h>

#include <set>

#include "runtime/core/registry.h"
#include "tests/aeroservo/bact_model.h"
#include "tests/support/block_harness.h"

namespace aeroblocks {
namespace {

const std::vector<std::string> kTypes = {
    "aeroservo.structure_2dof",   "aeroservo.quasi_steady_aero", "aeroservo.accelerometer",
    "aeroservo.pseudo_integrator", "aeroservo.anti_alias_filter", "aeroservo.hydraulic_actuator",
    "control.pi"};

TEST(AeroservoLibrary, SchemasAreComplete) {
  // Parameters that are required on purpose (no meaningful default, not in bact.json).
  const std::set<std::string> required = {"V", "x", "kp", "ki"};
  for (const auto& type : kTypes) {
    const auto* entry = BlockRegistry::global().find(type);
    ASSERT_NE(entry, nullptr) << type;
    const auto& s = entry->schema;
    EXPECT_FALSE(s.summary.empty()) << type;
    EXPECT_FALSE(s.description.empty()) << type;
    EXPECT_FALSE(s.sample_time.empty()) << type;
    EXPECT_FALSE(s.inputs.empty()) << type;
    EXPECT_FALSE(s.outputs.empty()) << type;
    for (const auto& p : s.params) {
      EXPECT_FALSE(p.doc.empty()) << type << "." << p.name;
      if (p.kind == ParamKind::kNumber) {
        EXPECT_FALSE(p.unit.empty()) << type << "." << p.name;
      }
      if (!required.count(p.name)) {
        EXPECT_TRUE(p.default_value || !p.reference_path.empty()) << type << "." << p.name;
      }
      if (!p.reference_path.empty()) {
        EXPECT_TRUE(testing::bact_json().contains(nlohmann::json::json_pointer(p.reference_path)))
            << type << "." << p.name << " -> " << p.reference_path;
      }
    }
    EXPECT_NO_THROW(testing::BlockHarness(type, s.example_params, {2})) << type;
  }
}

}  // namespace
}  // namespace aeroblocks
