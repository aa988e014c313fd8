#include "blocks/continuous/state_space.h"

#include <vector>

namespace aeroblocks::blocks {

BlockSchema ContinuousStateSpace::schema() {
  BlockSchema s;
  s.type = "continuous.state_space";
  s.summary = "x' = A x + B u, y = C x + D u";
  s.description =
      "A linear time-invariant system in state-space form with n states, m inputs (the width "
      "of u) and p outputs (the width of y). Matrices are row-major lists of rows; a flat "
      "list is one row. y depends directly on u only when D has a non-zero element.";
  s.params = state_space_param_decls("1/s");
  s.inputs = {{"u", "width m = columns of B"}};
  s.outputs = {{"y", "width p = rows of C; direct feedthrough only if D != 0"}};
  s.sample_time = "continuous (cannot be sampled: use discrete.state_space)";
  s.example_params = {{"A", {{0.0, 1.0}, {-4.0, -0.4}}},
                      {"B", {{0.0}, {1.0}}},
                      {"C", {{1.0, 0.0}}},
                      {"D", 0.0},
                      {"x0", {0.1, 0.0}}};
  return s;
}

ContinuousStateSpace::ContinuousStateSpace(const BlockConfig& config)
    : Block("continuous.state_space"), m_(read_state_space(config.params)) {
  if (config.sample_time) {
    config.params.fail("sample_time", "continuous.state_space has continuous states and cannot "
                                      "be sampled; use discrete.state_space");
  }
  feedthrough_ = m_.has_feedthrough();
  declare_input("u", static_cast<int>(m_.b.cols()));
  declare_output("y", static_cast<int>(m_.c.rows()),
                 feedthrough_ ? Feedthrough::kAll : Feedthrough::kNone);
  declare_continuous_state(std::vector<double>(m_.x0.begin(), m_.x0.end()));
  declare_sample_time(SampleTime::continuous());
}

void ContinuousStateSpace::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  Eigen::Map<Eigen::VectorXd> yv(out.data(), static_cast<Eigen::Index>(out.size()));
  const Eigen::Map<const Eigen::VectorXd> x(ctx.x, ctx.nx);
  yv.noalias() = m_.c * x;
  // Without feedthrough u may not be computed yet: do not read it.
  if (feedthrough_) yv.noalias() += m_.d * Eigen::Map<const Eigen::VectorXd>(ctx.u[0], m_.d.cols());
}

void ContinuousStateSpace::derivatives(const BlockContext& ctx, std::span<double> xdot) const {
  Eigen::Map<Eigen::VectorXd> dx(xdot.data(), static_cast<Eigen::Index>(xdot.size()));
  const Eigen::Map<const Eigen::VectorXd> x(ctx.x, ctx.nx);
  dx.noalias() = m_.a * x;
  dx.noalias() += m_.b * Eigen::Map<const Eigen::VectorXd>(ctx.u[0], m_.b.cols());
}

AEROBLOCKS_REGISTER_BLOCK(ContinuousStateSpace);

}  // namespace aeroblocks::blocks
