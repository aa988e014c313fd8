// nonlinear.relay: an on/off switch with hysteresis. It switches on when u rises to
// on_threshold and off when u falls to off_threshold (<= on_threshold).
//
// One mode per element (0: off, 1: on) and one zero-crossing surface per element whose
// threshold depends on the mode (off: u - on_threshold, on: u - off_threshold).
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Relay final : public Block {
 public:
  explicit Relay(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  double on_threshold_;
  double off_threshold_;
  double on_value_;
  double off_value_;
  bool initially_on_;
  bool locate_crossings_ = true;
};

}  // namespace aeroblocks::blocks
