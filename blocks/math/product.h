// math.product: element-wise products and quotients, y = u1 * u2 / u3 ... from ops "**/".
#pragma once

#include <string>
#include <vector>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Product final : public Block {
 public:
  explicit Product(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;

 private:
  std::vector<bool> divide_;  // per input: divide by it (true) or multiply (false)
  std::string file_;
  std::string id_;
};

}  // namespace aeroblocks::blocks
