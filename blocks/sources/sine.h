// source.sine: y = amplitude sin(2 pi frequency t + phase) + bias.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class SineSource final : public Block {
 public:
  explicit SineSource(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;

 private:
  double amplitude_;
  double omega_;  // rad/s
  double phase_;
  double bias_;
};

}  // namespace aeroblocks::blocks
