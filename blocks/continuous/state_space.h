// continuous.state_space: x' = A x + B u, y = C x + D u, x(0) = x0.
#pragma once

#include "blocks/continuous/lti_realization.h"
#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class ContinuousStateSpace final : public Block {
 public:
  explicit ContinuousStateSpace(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  bool is_linear_time_invariant() const override { return true; }

  const StateSpaceMatrices& matrices() const { return m_; }

 private:
  StateSpaceMatrices m_;
  bool feedthrough_ = false;
};

}  // namespace aeroblocks::blocks
