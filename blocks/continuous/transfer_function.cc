#include "blocks/continuous/transfer_function.h"

#include <vector>

namespace aeroblocks::blocks {

BlockSchema ContinuousTransferFunction::schema() {
  BlockSchema s;
  s.type = "continuous.transfer_function";
  s.summary = "Y(s)/U(s) = num(s)/den(s), coefficients in descending powers of s";
  s.description =
      "A SISO rational transfer function, e.g. num [1], den [1, 2, 1] for 1/(s^2 + 2 s + 1). "
      "It must be proper (deg num <= deg den); den's leading coefficient must not be 0 "
      "(leading zeros of num are dropped). Realized in controllable canonical form with "
      "n = deg den states starting at 0 (x'[i] = x[i+1], x'[n-1] = u - a_n x[0] - ... - "
      "a_1 x[n-1]). Strictly proper: no direct feedthrough; biproper: y depends directly on u.";
  s.params = {
      vector_param("num", "numerator coefficients, highest power of s first", "-"),
      vector_param("den", "denominator coefficients, highest power of s first (den[0] != 0)", "-"),
  };
  s.inputs = {{"u", "width 1"}};
  s.outputs = {{"y", "width 1; direct feedthrough only if deg num = deg den"}};
  s.sample_time = "continuous (cannot be sampled: use discrete.transfer_function)";
  s.example_params = {{"num", {2.0, 3.0}}, {"den", {1.0, 3.0, 2.0}}};
  return s;
}

ContinuousTransferFunction::ContinuousTransferFunction(const BlockConfig& config)
    : Block("continuous.transfer_function"), r_(read_continuous_transfer_function(config.params)) {
  if (config.sample_time && r_.order() > 0) {
    config.params.fail("sample_time", "continuous.transfer_function has continuous states and "
                                      "cannot be sampled; use discrete.transfer_function");
  }
  declare_input("u", 1);
  declare_output("y", 1, r_.d != 0.0 ? Feedthrough::kAll : Feedthrough::kNone);
  declare_continuous_state(std::vector<double>(r_.order(), 0.0));
  // Order 0 is a static gain, with no state to integrate.
  declare_sample_time(r_.order() > 0 ? SampleTime::continuous()
                                     : config.sample_time.value_or(SampleTime::inherited()));
}

void ContinuousTransferFunction::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  // Without feedthrough u may not be computed yet: do not read it.
  y[0][0] = r_.output(ctx.x, r_.d != 0.0 ? ctx.u[0][0] : 0.0);
}

void ContinuousTransferFunction::derivatives(const BlockContext& ctx, std::span<double> xdot) const {
  r_.next(ctx.x, ctx.u[0][0], xdot.data());
}

AEROBLOCKS_REGISTER_BLOCK(ContinuousTransferFunction);

}  // namespace aeroblocks::blocks
