// source.ramp: y = initial for t < start, initial + slope (t - start) from start on. The
// kink at t = start is a zero crossing g = t - start with a mode.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class RampSource final : public Block {
 public:
  explicit RampSource(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;

 private:
  double slope_;
  double start_;
  double initial_;
};

}  // namespace aeroblocks::blocks
