// source.clock: y = t, the simulation time.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class ClockSource final : public Block {
 public:
  explicit ClockSource(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
};

}  // namespace aeroblocks::blocks
