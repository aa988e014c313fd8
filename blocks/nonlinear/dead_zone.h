// nonlinear.dead_zone: y = 0 inside [start, end], u - end above, u - start below.
// Modes and zero crossings as in nonlinear.saturation, so the edges are located exactly.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class DeadZone final : public Block {
 public:
  static constexpr int kBelow = -1;
  static constexpr int kDead = 0;
  static constexpr int kAbove = 1;

  explicit DeadZone(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  double start_;
  double end_;
  bool locate_crossings_ = true;
};

}  // namespace aeroblocks::blocks
