// math.min_max: the element-wise minimum or maximum of u1..un, or of the elements of u1
// when there is one input.
#pragma once

#include <string>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class MinMax final : public Block {
 public:
  explicit MinMax(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;

 private:
  bool max_ = false;
  std::string file_;
  std::string id_;
};

}  // namespace aeroblocks::blocks
