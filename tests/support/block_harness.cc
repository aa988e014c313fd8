#include "tests/support/block_harness.h"

#include <stdexcept>

namespace aeroblocks::testing {

BlockHarness::BlockHarness(const std::string& type, const nlohmann::json& params,
                           std::vector<int> input_widths, std::optional<SampleTime> sample_time,
                           std::map<std::string, double> diagram_parameters) {
  ParamEnvironment env;
  env.expressions = ExpressionEvaluator(std::move(diagram_parameters));
  env.data_dirs = {AEROBLOCKS_DATA_DIR};
  env.file = "<test>";
  block_ = instantiate_block(type, params, env, "under_test", sample_time);

  const auto& ins = block_->inputs();
  std::vector<int> widths(ins.size());
  for (std::size_t i = 0; i < ins.size(); ++i) {
    int w = ins[i].width;
    if (w == kInheritWidth) {
      w = i < input_widths.size() ? input_widths[i] : 1;
      block_->resolve_input_width(static_cast<int>(i), w);
    }
    widths[i] = w;
  }
  block_->on_input_widths(widths);

  u_.resize(ins.size());
  for (std::size_t i = 0; i < ins.size(); ++i) u_[i].assign(widths[i], 0.0);
  for (auto& v : u_) u_ptr_.push_back(v.data());
  u_width_ = widths;
  for (const auto& o : block_->outputs_decl()) {
    if (o.width < 0) throw std::logic_error(type + ": output " + o.name + " has no width");
    y_.emplace_back(o.width, 0.0);
    y_width_.push_back(o.width);
  }
  for (auto& v : y_) y_ptr_.push_back(v.data());
  x_.assign(block_->num_continuous_states(), 0.0);
  xd_.assign(block_->num_discrete_states(), 0.0);
  modes_.assign(block_->num_modes(), 0);
  block_->initial_state(x_, xd_, modes_);
  block_->initialize();
}

void BlockHarness::set_input(int port, std::vector<double> value) {
  if (value.size() != u_[port].size()) throw std::invalid_argument("input width mismatch");
  u_[port] = std::move(value);
  u_ptr_[port] = u_[port].data();
}

void BlockHarness::set_input(const std::string& port, std::vector<double> value) {
  const int i = block_->input_index(port);
  if (i < 0) throw std::invalid_argument("no input port " + port);
  set_input(i, std::move(value));
}

BlockContext BlockHarness::context(bool integrating) {
  BlockContext c;
  c.t = t_;
  c.u = u_ptr_.data();
  c.u_width = u_width_.data();
  c.x = x_.data();
  c.nx = static_cast<int>(x_.size());
  c.xd = xd_.data();
  c.nxd = static_cast<int>(xd_.size());
  c.mode = modes_.data();
  c.nmode = static_cast<int>(modes_.size());
  c.integrating = integrating;
  return c;
}

void BlockHarness::evaluate_outputs(bool integrating) {
  BlockOutputs out{y_ptr_.data(), y_width_.data()};
  block_->outputs(context(integrating), out);
}

std::vector<double> BlockHarness::output(int port, bool integrating) {
  evaluate_outputs(integrating);
  return y_.at(port);
}

std::vector<double> BlockHarness::output(const std::string& port, bool integrating) {
  const int i = block_->output_index(port);
  if (i < 0) throw std::invalid_argument("no output port " + port);
  return output(i, integrating);
}

std::vector<double> BlockHarness::derivatives() {
  std::vector<double> xdot(x_.size(), 0.0);
  block_->derivatives(context(true), xdot);
  return xdot;
}

std::vector<double> BlockHarness::zero_crossings() {
  std::vector<double> g(block_->num_zero_crossings(), 0.0);
  block_->zero_crossings(context(true), g);
  return g;
}

void BlockHarness::on_zero_crossing(const std::vector<int>& directions) {
  block_->on_zero_crossing(context(false), directions, modes_);
}

void BlockHarness::step_discrete() {
  evaluate_outputs(false);
  std::vector<double> next(xd_.size(), 0.0);
  block_->discrete_update(context(false), next);
  xd_ = next;
  block_->commit_discrete_update();
}

void BlockHarness::integrate(double duration, int steps) {
  const double h = duration / steps;
  const std::size_t n = x_.size();
  std::vector<double> x0, k1, k2, k3, k4;
  for (int s = 0; s < steps; ++s) {
    x0 = x_;
    const double t0 = t_;
    auto f = [&](double t, const std::vector<double>& x) {
      x_ = x;
      t_ = t;
      evaluate_outputs(true);
      return derivatives();
    };
    k1 = f(t0, x0);
    std::vector<double> xt(n);
    for (std::size_t i = 0; i < n; ++i) xt[i] = x0[i] + 0.5 * h * k1[i];
    k2 = f(t0 + 0.5 * h, xt);
    for (std::size_t i = 0; i < n; ++i) xt[i] = x0[i] + 0.5 * h * k2[i];
    k3 = f(t0 + 0.5 * h, xt);
    for (std::size_t i = 0; i < n; ++i) xt[i] = x0[i] + h * k3[i];
    k4 = f(t0 + h, xt);
    for (std::size_t i = 0; i < n; ++i) x0[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    x_ = x0;
    t_ = t0 + h;
  }
}

}  // namespace aeroblocks::testing
