// discrete.unit_delay: y_k = z_k, z_(k+1) = u_k, z_0 = x0.
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class UnitDelay final : public Block {
 public:
  explicit UnitDelay(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  Eigen::VectorXd x0_;
};

}  // namespace aeroblocks::blocks
