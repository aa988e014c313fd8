// source.constant: y = value (a vector), evaluated once.
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class ConstantSource final : public Block {
 public:
  explicit ConstantSource(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  Eigen::VectorXd value_;
};

}  // namespace aeroblocks::blocks
