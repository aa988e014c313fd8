// source.step: y = before for t < time, after for t >= time. The edge is a zero crossing
// g = t - time with a mode, so a continuous solver stops exactly at it.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class StepSource final : public Block {
 public:
  explicit StepSource(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  // With its mode frozen the output is a constant.
  bool is_linear_time_invariant() const override { return true; }

 private:
  double time_;
  double before_;
  double after_;
};

}  // namespace aeroblocks::blocks
