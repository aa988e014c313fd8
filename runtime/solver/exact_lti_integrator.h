// Exact stepping of a continuous part that is linear and time invariant between events:
// x' = A_m x + b, with A_m fixed by the modes and b by the held inputs. Over an interval
// tau, x(t + tau) = Phi(tau) x(t) + Gamma(tau) b, with Phi = exp(A tau) and
// Gamma = integral_0^tau exp(A s) ds, both read off one matrix exponential of
// [[A, I], [0, 0]] tau (Eigen's Pade scaling and squaring). This is the common digital-control
// case (a plant and analog filters driven through holds): exact to round-off and a few
// matrix-vector products per sample hit.
//
// A_m comes from the diagram's own right-hand side (A e_i = f(e_i) - f(0), exact for an
// affine f), so no block needs to publish matrices; it is cached per mode vector, and
// Phi, Gamma per (modes, interval in ticks). b = f(0) is re-read at every reset, i.e. after
// every hit that changed a held input. Zero crossings are found by sign change at interval
// ends (and at sub-interval ends when max_step is set) and located by bisection on the
// exact solution.
#pragma once

#include <Eigen/Dense>

#include <cstdint>
#include <map>
#include <vector>

#include "runtime/solver/integrator.h"

namespace aeroblocks {

class ExactLtiIntegrator final : public ContinuousIntegrator {
 public:
  // tick: the time quantum, so that intervals of equal tick count share one exponential.
  ExactLtiIntegrator(OdeSystem& system, const IntegratorSettings& settings, double tick);

  void reset(double t, const double* x) override;
  Status advance(double target, double hard_stop, bool one_step, double* x, double* t) override;
  void root_directions(int* directions) const override;
  IntegratorStats stats() const override { return stats_; }

 private:
  struct Propagator {
    Eigen::MatrixXd phi;
    Eigen::MatrixXd gamma;
  };
  const Eigen::MatrixXd& system_matrix();
  const Propagator& propagator(double tau);
  Propagator compute_propagator(const Eigen::MatrixXd& a, double tau) const;
  void propagate(const Propagator& p, const Eigen::VectorXd& from, Eigen::VectorXd& to) const;
  void evaluate_rhs(const Eigen::VectorXd& x, Eigen::VectorXd& xdot);
  void evaluate_roots(const Eigen::VectorXd& x, double t, Eigen::VectorXd& g);

  OdeSystem& system_;
  double tick_;
  double max_step_;
  int n_, nroots_;
  double t_ = 0.0;
  Eigen::VectorXd x_, x_next_, b_, probe_, f_probe_, f_zero_, g_now_, g_next_, g_mid_, x_mid_;
  std::uint64_t modes_ = 0;
  std::map<std::uint64_t, Eigen::MatrixXd> matrices_;
  std::map<std::pair<std::uint64_t, std::int64_t>, Propagator> propagators_;
  Propagator uncached_;
  std::vector<int> directions_;
  IntegratorStats stats_;
};

}  // namespace aeroblocks
