// continuous.integrator: x' = u, y = x, x(0) = x0.
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class ContinuousIntegrator final : public Block {
 public:
  explicit ContinuousIntegrator(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  Eigen::VectorXd x0_;
};

}  // namespace aeroblocks::blocks
