#include "analysis/parametric.h"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace aeroblocks::analysis {

namespace {

double relative_mismatch(const Eigen::MatrixXd& model, const Eigen::MatrixXd& exact) {
  if (model.rows() != exact.rows() || model.cols() != exact.cols()) return INFINITY;
  if (exact.size() == 0) return 0.0;
  const double scale = std::max(exact.cwiseAbs().maxCoeff(), 1e-300);
  const double d = (model - exact).cwiseAbs().maxCoeff();
  return std::isfinite(d) ? d / scale : INFINITY;
}

}  // namespace

ParametricStateMatrix::ParametricStateMatrix(StateMatrixFunction direct, double lo, double hi, StructureOptions options)
    : direct_(std::move(direct)), options_(std::move(options)), lo_(lo), hi_(hi) {
  if (!(hi > lo)) throw std::invalid_argument("ParametricStateMatrix: empty parameter range");
  const int ng = num_gains();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(ng);
  std::map<double, Eigen::MatrixXd> at_zero;  // direct A(p, 0), cached by p
  auto exact = [&](double p) -> const Eigen::MatrixXd& {
    auto it = at_zero.find(p);
    if (it == at_zero.end()) {
      it = at_zero.emplace(p, direct_(p, zero)).first;
      ++direct_evaluations_;
    }
    return it->second;
  };
  const std::vector<double> checks = {lo, hi, lo + 0.381966 * (hi - lo)};
  n_ = static_cast<int>(exact(checks[0]).rows());

  std::vector<double> w;
  for (int d = 1; d <= options_.max_degree && !structured_; ++d) {
    nodes_.clear();
    node_terms_.clear();
    for (int i = 0; i <= d; ++i) {
      const double c = std::cos(M_PI * (2.0 * i + 1.0) / (2.0 * (d + 1)));
      nodes_.push_back(0.5 * (lo + hi) + 0.5 * (hi - lo) * c);
      node_terms_.push_back({exact(nodes_.back())});
    }
    double worst = 0.0;
    for (double p : checks) {
      lagrange_weights(p, w);
      Eigen::MatrixXd fit = Eigen::MatrixXd::Zero(n_, n_);
      for (std::size_t i = 0; i < nodes_.size(); ++i) fit += w[i] * node_terms_[i][0];
      worst = std::max(worst, relative_mismatch(fit, exact(p)));
    }
    if (worst <= options_.tolerance) {
      structured_ = true;
      degree_ = d;
      error_ = worst;
    }
  }
  if (!structured_) {
    std::ostringstream msg;
    msg << "A is not a polynomial of degree <= " << options_.max_degree << " in the parameter on [" << lo << ", " << hi
        << "]";
    failure_ = msg.str();
    nodes_.clear();
    node_terms_.clear();
    return;
  }
  if (ng == 0) return;

  // Gains: one difference per gain and node, then a joint check with mixed gains.
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    for (int j = 0; j < ng; ++j) {
      Eigen::VectorXd g = zero;
      g[j] = options_.gain_scale[j];
      node_terms_[i].push_back((direct_(nodes_[i], g) - node_terms_[i][0]) / g[j]);
      ++direct_evaluations_;
    }
  }
  double worst = error_;
  for (std::size_t c = 0; c < checks.size(); ++c) {
    Eigen::VectorXd g(ng);
    for (int j = 0; j < ng; ++j) g[j] = options_.gain_scale[j] * std::sin(1.7 * (j + 1) + 2.3 * static_cast<double>(c));
    worst = std::max(worst, relative_mismatch(evaluate(checks[c], g), direct_(checks[c], g)));
    ++direct_evaluations_;
  }
  error_ = worst;
  if (worst > options_.tolerance) {
    structured_ = false;
    std::ostringstream msg;
    msg << "A is not affine in the gains (relative mismatch " << worst << ")";
    failure_ = msg.str();
    nodes_.clear();
    node_terms_.clear();
  }
}

void ParametricStateMatrix::lagrange_weights(double p, std::vector<double>& w) const {
  const std::size_t m = nodes_.size();
  w.assign(m, 1.0);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j)
      if (j != i) w[i] *= (p - nodes_[j]) / (nodes_[i] - nodes_[j]);
}

void ParametricStateMatrix::terms(double p, std::vector<Eigen::MatrixXd>& out) const {
  if (!structured_) throw std::logic_error("ParametricStateMatrix::terms: no verified structure");
  std::vector<double> w;
  lagrange_weights(p, w);
  const std::size_t nt = node_terms_.front().size();
  out.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    out[t].setZero(n_, n_);
    for (std::size_t i = 0; i < nodes_.size(); ++i) out[t] += w[i] * node_terms_[i][t];
  }
}

Eigen::MatrixXd ParametricStateMatrix::evaluate(double p, const Eigen::VectorXd& gains) const {
  const Eigen::VectorXd g = gains.size() == 0 ? Eigen::VectorXd::Zero(num_gains()) : gains;
  if (!structured_) return direct_(p, g);
  std::vector<Eigen::MatrixXd> t;
  terms(p, t);
  Eigen::MatrixXd A = t[0];
  for (int j = 0; j < num_gains(); ++j) A += g[j] * t[static_cast<std::size_t>(j) + 1];
  return A;
}

Eigen::MatrixXd ParametricStateMatrix::direct(double p, const Eigen::VectorXd& gains) const {
  const Eigen::VectorXd g = gains.size() == 0 ? Eigen::VectorXd::Zero(num_gains()) : gains;
  return direct_(p, g);
}

std::string ParametricStateMatrix::describe() const {
  std::ostringstream s;
  if (structured_) {
    s << "A is a polynomial of degree " << degree_ << " in the parameter";
    if (num_gains() > 0) s << " and affine in the " << num_gains() << " gains";
    s << " (verified against direct linearization to " << error_ << " relative; " << direct_evaluations_
      << " linearizations)";
  } else {
    s << failure_ << ": linearizing directly at every point";
  }
  return s.str();
}

}  // namespace aeroblocks::analysis
