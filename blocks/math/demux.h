// math.demux: splits u into y1..yn of given widths (or n equal parts).
#pragma once

#include <string>
#include <vector>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Demux final : public Block {
 public:
  explicit Demux(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  int n_ = 0;
  bool equal_split_ = false;
  std::string file_;
  std::string id_;
};

}  // namespace aeroblocks::blocks
