#include <gtest/gtest.h>

#include "tests/blocks/block_test_util.h"

namespace aeroblocks {
namespace {

using testing::BlockHarness;

TEST(Recorder, RecordsUnderItsNameOrItsBlockId) {
  BlockHarness named("sink.recorder", {{"name", "theta"}}, {3});
  EXPECT_EQ(named.block().recorded_name(), "theta");
  ASSERT_EQ(named.block().inputs().size(), 1u);
  EXPECT_EQ(named.block().inputs()[0].width, 3);
  EXPECT_TRUE(named.block().outputs_decl().empty());
  EXPECT_EQ(named.block().sample_time().kind, SampleKind::kInherited);
  BlockHarness unnamed("sink.recorder", nlohmann::json::object());
  EXPECT_EQ(unnamed.block().recorded_name(), "under_test");
  // Other blocks are not recording sinks.
  BlockHarness gain("math.gain", {{"k", 1.0}});
  EXPECT_EQ(gain.block().recorded_name(), "");
}

}  // namespace
}  // namespace aeroblocks
