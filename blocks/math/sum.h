// math.sum: y = s1 u1 + s2 u2 + ... element-wise, with signs s_i from a string such as "+-+".
#pragma once

#include <string>
#include <vector>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Sum final : public Block {
 public:
  explicit Sum(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  bool is_linear_time_invariant() const override { return true; }

 private:
  std::vector<double> signs_;  // +1 or -1 per input
  std::string file_;
  std::string id_;
};

}  // namespace aeroblocks::blocks
