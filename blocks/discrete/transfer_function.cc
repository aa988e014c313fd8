#include "blocks/discrete/transfer_function.h"

#include <vector>

#include "blocks/discrete/discrete_sample_time.h"

namespace aeroblocks::blocks {

BlockSchema DiscreteTransferFunction::schema() {
  BlockSchema s;
  s.type = "discrete.transfer_function";
  s.summary = "Y(z)/U(z) = (b0 + b1 z^-1 + ...)/(a0 + a1 z^-1 + ...), coefficients in powers of z^-1";
  s.description =
      "A SISO digital filter: a0 y_k + a1 y_(k-1) + ... = b0 u_k + b1 u_(k-1) + ... . "
      "den[0] = a0 must not be 0 (causality). Realized in controllable canonical form with "
      "max(len num, len den) - 1 states starting at 0. Direct feedthrough only if b0 != 0.";
  s.params = {
      vector_param("num", "numerator coefficients b0, b1, ... of z^0, z^-1, ...", "-"),
      vector_param("den", "denominator coefficients a0, a1, ... of z^0, z^-1, ... (a0 != 0)", "-"),
  };
  s.inputs = {{"u", "width 1"}};
  s.outputs = {{"y", "width 1; direct feedthrough only if num[0] != 0"}};
  s.sample_time = "discrete: needs sample_time {period, offset}";
  s.example_params = {{"num", {0.5, 0.25}}, {"den", {1.0, -0.5, 0.06}}};
  return s;
}

DiscreteTransferFunction::DiscreteTransferFunction(const BlockConfig& config)
    : Block("discrete.transfer_function"), r_(read_discrete_transfer_function(config.params)) {
  declare_sample_time(require_discrete_sample_time(config, "discrete.transfer_function"));
  declare_input("u", 1);
  declare_output("y", 1, r_.d != 0.0 ? Feedthrough::kAll : Feedthrough::kNone);
  declare_discrete_state(std::vector<double>(r_.order(), 0.0));
}

void DiscreteTransferFunction::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  // Without feedthrough u may not be computed yet: do not read it.
  y[0][0] = r_.output(ctx.xd, r_.d != 0.0 ? ctx.u[0][0] : 0.0);
}

void DiscreteTransferFunction::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  r_.next(ctx.xd, ctx.u[0][0], xd_next.data());
}

AEROBLOCKS_REGISTER_BLOCK(DiscreteTransferFunction);

}  // namespace aeroblocks::blocks
