// sink.recorder: asks the simulator to record its input at every recorded instant.
#pragma once

#include <string>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Recorder final : public Block {
 public:
  explicit Recorder(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override {}
  // The column name: `name`, or the block id when no name is given.
  std::string recorded_name() const override { return name_; }

 private:
  std::string name_;
};

}  // namespace aeroblocks::blocks
