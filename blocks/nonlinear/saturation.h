// nonlinear.saturation: y = min(max(u, lower), upper) element-wise.
//
// Modes per element {lower = -1, linear = 0, upper = +1}, zero-crossing surfaces
// g = {u - lower, u - upper} per element. While integrating, the frozen mode decides the
// output (the limit, or u even slightly past the limit), so the right-hand side stays
// smooth and the switching instant is located exactly by the solver's root finding.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Saturation final : public Block {
 public:
  static constexpr int kLower = -1;
  static constexpr int kLinear = 0;
  static constexpr int kUpper = 1;

  explicit Saturation(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  // With modes frozen, y is a limit or u.
  bool is_linear_time_invariant() const override { return true; }

 private:
  double lower_;
  double upper_;
  bool locate_crossings_ = true;
};

}  // namespace aeroblocks::blocks
