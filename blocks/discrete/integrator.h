// discrete.integrator: y_k approximates K * integral of u, by forward Euler, backward
// Euler or the trapezoidal rule; state z_k = the integral before sample k.
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class DiscreteIntegrator final : public Block {
 public:
  enum class Method { kForwardEuler, kBackwardEuler, kTrapezoidal };

  explicit DiscreteIntegrator(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  Method method_;
  double k_times_period_;      // K T: the increment per sample for a unit input
  double output_weight_;       // y_k = z_k + output_weight_ * u_k
  Eigen::VectorXd x0_;
};

}  // namespace aeroblocks::blocks
