// discrete.transfer_function: Y(z)/U(z) = (b0 + b1 z^-1 + ...)/(a0 + a1 z^-1 + ...),
// realized in controllable canonical form (see blocks/continuous/lti_realization.h).
#pragma once

#include "blocks/continuous/lti_realization.h"
#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class DiscreteTransferFunction final : public Block {
 public:
  explicit DiscreteTransferFunction(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  bool is_linear_time_invariant() const override { return true; }

  const CompanionRealization& realization() const { return r_; }

 private:
  CompanionRealization r_;
};

}  // namespace aeroblocks::blocks
