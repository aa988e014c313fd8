// discrete.state_space: y_k = C z_k + D u_k, z_(k+1) = A z_k + B u_k, z_0 = x0.
#pragma once

#include "blocks/continuous/lti_realization.h"
#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class DiscreteStateSpace final : public Block {
 public:
  explicit DiscreteStateSpace(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  bool is_linear_time_invariant() const override { return true; }

  const StateSpaceMatrices& matrices() const { return m_; }

 private:
  StateSpaceMatrices m_;
  bool feedthrough_ = false;
};

}  // namespace aeroblocks::blocks
