#include "blocks/discrete/state_space.h"

#include <vector>

#include "blocks/discrete/discrete_sample_time.h"

namespace aeroblocks::blocks {

BlockSchema DiscreteStateSpace::schema() {
  BlockSchema s;
  s.type = "discrete.state_space";
  s.summary = "y_k = C z_k + D u_k, z_(k+1) = A z_k + B u_k";
  s.description =
      "A discrete linear time-invariant system with n states, m inputs and p outputs, "
      "updated at its hits. Outputs use the state before the update; the next state is "
      "applied after every due block has computed its outputs. y depends directly on u only "
      "when D has a non-zero element.";
  s.params = state_space_param_decls("-");
  s.inputs = {{"u", "width m = columns of B"}};
  s.outputs = {{"y", "width p = rows of C; direct feedthrough only if D != 0"}};
  s.sample_time = "discrete: needs sample_time {period, offset}";
  s.example_params = {{"A", {{0.9, 0.1}, {0.0, 0.8}}},
                      {"B", {{0.0}, {1.0}}},
                      {"C", {{1.0, 0.0}}},
                      {"D", 0.5},
                      {"x0", 0.0}};
  return s;
}

DiscreteStateSpace::DiscreteStateSpace(const BlockConfig& config)
    : Block("discrete.state_space"), m_(read_state_space(config.params)) {
  declare_sample_time(require_discrete_sample_time(config, "discrete.state_space"));
  feedthrough_ = m_.has_feedthrough();
  declare_input("u", static_cast<int>(m_.b.cols()));
  declare_output("y", static_cast<int>(m_.c.rows()),
                 feedthrough_ ? Feedthrough::kAll : Feedthrough::kNone);
  declare_discrete_state(std::vector<double>(m_.x0.begin(), m_.x0.end()));
}

void DiscreteStateSpace::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  Eigen::Map<Eigen::VectorXd> yv(out.data(), static_cast<Eigen::Index>(out.size()));
  const Eigen::Map<const Eigen::VectorXd> z(ctx.xd, ctx.nxd);
  yv.noalias() = m_.c * z;
  // Without feedthrough u may not be computed yet: do not read it.
  if (feedthrough_) yv.noalias() += m_.d * Eigen::Map<const Eigen::VectorXd>(ctx.u[0], m_.d.cols());
}

void DiscreteStateSpace::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  Eigen::Map<Eigen::VectorXd> next(xd_next.data(), static_cast<Eigen::Index>(xd_next.size()));
  const Eigen::Map<const Eigen::VectorXd> z(ctx.xd, ctx.nxd);
  next.noalias() = m_.a * z;
  next.noalias() += m_.b * Eigen::Map<const Eigen::VectorXd>(ctx.u[0], m_.b.cols());
}

AEROBLOCKS_REGISTER_BLOCK(DiscreteStateSpace);

}  // namespace aeroblocks::blocks
