// math.mux: concatenates u1..un into one vector y = [u1; u2; ...].
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Mux final : public Block {
 public:
  explicit Mux(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  bool is_linear_time_invariant() const override { return true; }
};

}  // namespace aeroblocks::blocks
