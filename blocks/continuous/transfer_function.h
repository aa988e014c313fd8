// continuous.transfer_function: Y(s)/U(s) = num(s)/den(s), realized in controllable
// canonical form (see lti_realization.h).
#pragma once

#include "blocks/continuous/lti_realization.h"
#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class ContinuousTransferFunction final : public Block {
 public:
  explicit ContinuousTransferFunction(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  bool is_linear_time_invariant() const override { return true; }

  const CompanionRealization& realization() const { return r_; }

 private:
  CompanionRealization r_;
};

}  // namespace aeroblocks::blocks
