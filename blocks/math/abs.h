// math.abs: y = |u| element-wise, with the sign of each element as a mode and u = 0 as its
// zero-crossing surface, so the kink is located exactly in a continuous diagram.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Abs final : public Block {
 public:
  explicit Abs(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  // With modes frozen, y = +u or -u.
  bool is_linear_time_invariant() const override { return true; }

 private:
  bool locate_crossings_ = true;
};

}  // namespace aeroblocks::blocks
