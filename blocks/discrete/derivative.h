// discrete.derivative: backward difference y_k = K (u_k - u_(k-1)) / T.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class DiscreteDerivative final : public Block {
 public:
  explicit DiscreteDerivative(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  double k_over_period_;
  double u0_;
};

}  // namespace aeroblocks::blocks
