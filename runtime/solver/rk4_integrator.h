// Classical fixed-step Runge-Kutta 4, for comparison runs and real-time style execution.
// Zero crossings are detected at step ends and located by bisection on re-taken RK4 steps.
#pragma once

#include <vector>

#include "runtime/solver/integrator.h"

namespace aeroblocks {

class Rk4Integrator final : public ContinuousIntegrator {
 public:
  Rk4Integrator(OdeSystem& system, const IntegratorSettings& settings);

  void reset(double t, const double* x) override;
  Status advance(double target, double hard_stop, bool one_step, double* x, double* t) override;
  void root_directions(int* directions) const override;
  IntegratorStats stats() const override { return stats_; }

 private:
  // One RK4 step of size h from (t, x0) into x1.
  void step(double t, const double* x0, double h, double* x1);
  void evaluate(double t, const double* x, double* out);
  void roots_at(double t, const double* x, double* g);

  OdeSystem& system_;
  double h_;
  int n_, nroots_;
  double t_ = 0.0;
  std::vector<double> x_, x_next_, k1_, k2_, k3_, k4_, tmp_;
  std::vector<double> g_now_, g_next_, g_mid_, x_mid_;
  std::vector<int> directions_;
  IntegratorStats stats_;
};

}  // namespace aeroblocks
