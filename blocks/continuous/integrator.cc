#include "blocks/continuous/integrator.h"

#include <vector>

namespace aeroblocks::blocks {

BlockSchema ContinuousIntegrator::schema() {
  BlockSchema s;
  s.type = "continuous.integrator";
  s.summary = "y = x0 + integral of u dt (x' = u, y = x)";
  s.description =
      "Integrates each element of u; the state is integrated by the diagram's continuous "
      "solver. A scalar x0 gives an input of inherited width with every element starting at "
      "x0; a vector x0 fixes the width. No direct feedthrough, so it breaks algebraic loops.";
  s.params = {vector_param("x0", "initial output: a number (any width) or one per element",
                           "units of u times s") |
              with_default(0.0)};
  s.inputs = {{"u", "the derivative; width of x0 if x0 is a vector, else inherited"}};
  s.outputs = {{"y", "the state; width of u (no direct feedthrough)"}};
  s.sample_time = "continuous (cannot be sampled: use discrete.integrator)";
  s.example_params = {{"x0", 0.5}};
  return s;
}

ContinuousIntegrator::ContinuousIntegrator(const BlockConfig& config)
    : Block("continuous.integrator"), x0_(config.params.vector("x0")) {
  if (config.sample_time) {
    config.params.fail("sample_time", "continuous.integrator has a continuous state and cannot "
                                      "be sampled; use discrete.integrator");
  }
  const bool fixed_width = x0_.size() > 1;
  const int width = fixed_width ? static_cast<int>(x0_.size()) : kInheritWidth;
  declare_input("u", width);
  declare_output("y", width, Feedthrough::kNone);
  if (fixed_width) declare_continuous_state(std::vector<double>(x0_.begin(), x0_.end()));
  declare_sample_time(SampleTime::continuous());
}

void ContinuousIntegrator::on_input_widths(std::span<const int> widths) {
  if (x0_.size() > 1) return;
  set_output_width(0, widths[0]);
  declare_continuous_state(std::vector<double>(widths[0], x0_[0]));
}

void ContinuousIntegrator::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ctx.x[i];
}

void ContinuousIntegrator::derivatives(const BlockContext& ctx, std::span<double> xdot) const {
  for (std::size_t i = 0; i < xdot.size(); ++i) xdot[i] = ctx.u[0][i];
}

AEROBLOCKS_REGISTER_BLOCK(ContinuousIntegrator);

}  // namespace aeroblocks::blocks
