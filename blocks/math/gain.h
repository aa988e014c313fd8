// math.gain: y = K u, with K a scalar (any width) or a matrix (rows x cols).
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Gain final : public Block {
 public:
  explicit Gain(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  Eigen::MatrixXd k_;
  bool scalar_ = true;
  std::string id_;
};

}  // namespace aeroblocks::blocks
