// discrete.delay: y_k = u_(k-N) (z^-N), a shift register of N samples.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class DiscreteDelay final : public Block {
 public:
  explicit DiscreteDelay(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  int steps_;
  double x0_;
};

}  // namespace aeroblocks::blocks
