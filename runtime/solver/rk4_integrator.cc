#include "runtime/solver/rk4_integrator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "runtime/core/errors.h"

namespace aeroblocks {

Rk4Integrator::Rk4Integrator(OdeSystem& system, const IntegratorSettings& settings)
    : system_(system), h_(settings.fixed_step), n_(system.size()), nroots_(system.num_roots()) {
  if (!(h_ > 0)) throw std::invalid_argument("rk4 needs a positive fixed step");
  for (auto* v : {&x_, &x_next_, &k1_, &k2_, &k3_, &k4_, &tmp_, &x_mid_}) v->assign(n_, 0.0);
  for (auto* v : {&g_now_, &g_next_, &g_mid_}) v->assign(nroots_, 0.0);
  directions_.assign(nroots_, 0);
}

void Rk4Integrator::evaluate(double t, const double* x, double* out) {
  ++stats_.rhs_evaluations;
  if (system_.rhs(t, x, out) != 0) throw RunError("a block failed while computing derivatives at t = " + std::to_string(t));
}

void Rk4Integrator::roots_at(double t, const double* x, double* g) {
  if (nroots_ && system_.roots(t, x, g) != 0) throw RunError("a block failed while computing zero crossings");
}

void Rk4Integrator::step(double t, const double* x0, double h, double* x1) {
  evaluate(t, x0, k1_.data());
  for (int i = 0; i < n_; ++i) tmp_[i] = x0[i] + 0.5 * h * k1_[i];
  evaluate(t + 0.5 * h, tmp_.data(), k2_.data());
  for (int i = 0; i < n_; ++i) tmp_[i] = x0[i] + 0.5 * h * k2_[i];
  evaluate(t + 0.5 * h, tmp_.data(), k3_.data());
  for (int i = 0; i < n_; ++i) tmp_[i] = x0[i] + h * k3_[i];
  evaluate(t + h, tmp_.data(), k4_.data());
  for (int i = 0; i < n_; ++i) x1[i] = x0[i] + h / 6.0 * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
}

void Rk4Integrator::reset(double t, const double* x) {
  t_ = t;
  std::copy(x, x + n_, x_.begin());
  roots_at(t_, x_.data(), g_now_.data());
  ++stats_.resets;
}

ContinuousIntegrator::Status Rk4Integrator::advance(double target, double hard_stop, bool one_step,
                                                    double* x, double* t) {
  target = std::min(target, hard_stop);
  while (t_ < target) {
    // The last step to a target shrinks to land on it (targets are hits and record times).
    double h = std::min(h_, target - t_);
    if (target - (t_ + h) < 1e-12 * std::max(1.0, std::abs(target))) h = target - t_;
    step(t_, x_.data(), h, x_next_.data());
    ++stats_.steps;
    roots_at(t_ + h, x_next_.data(), g_next_.data());
    bool crossed = false;
    for (int i = 0; i < nroots_; ++i) crossed = crossed || (g_now_[i] != 0 && (g_now_[i] < 0) != (g_next_[i] < 0));
    if (crossed) {
      // Bisection on the step fraction: a re-taken RK4 step is as accurate as the step itself.
      double lo = 0.0, hi = h;
      for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(t_)); ++it) {
        const double mid = 0.5 * (lo + hi);
        step(t_, x_.data(), mid, x_mid_.data());
        roots_at(t_ + mid, x_mid_.data(), g_mid_.data());
        bool early = false;
        for (int i = 0; i < nroots_; ++i) early = early || (g_now_[i] != 0 && (g_now_[i] < 0) != (g_mid_[i] < 0));
        (early ? hi : lo) = mid;
      }
      step(t_, x_.data(), hi, x_next_.data());
      roots_at(t_ + hi, x_next_.data(), g_next_.data());
      for (int i = 0; i < nroots_; ++i) {
        directions_[i] = (g_now_[i] != 0 && (g_now_[i] < 0) != (g_next_[i] < 0)) ? (g_next_[i] > g_now_[i] ? 1 : -1) : 0;
      }
      t_ += hi;
      x_.swap(x_next_);
      std::copy(x_.begin(), x_.end(), x);
      *t = t_;
      return Status::kRoot;
    }
    t_ = (h == target - t_) ? target : t_ + h;
    x_.swap(x_next_);
    g_now_.swap(g_next_);
    if (one_step && t_ < target) {
      std::copy(x_.begin(), x_.end(), x);
      *t = t_;
      return Status::kStep;
    }
  }
  std::copy(x_.begin(), x_.end(), x);
  *t = t_;
  return Status::kReachedTarget;
}

void Rk4Integrator::root_directions(int* directions) const {
  std::copy(directions_.begin(), directions_.end(), directions);
}

}  // namespace aeroblocks
