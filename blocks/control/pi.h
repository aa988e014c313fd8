// control.pi: u = (D_P + D_I / s) q for a vector q (gain rows kp, ki), continuous or
// discrete (Tustin, forward or backward Euler), with clamping anti-windup against an
// actuator limit u_max.
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class PiController final : public Block {
 public:
  explicit PiController(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  bool is_linear_time_invariant() const override { return !limit_output_; }

  // Mode 0 of the continuous form with clamping.
  static constexpr int kFrozenLow = -1, kIntegrating = 0, kFrozenHigh = 1;

 private:
  // kp.q + ki.I with the integral estimate I = z + beta T q (discrete) or z (continuous).
  double unsaturated(const double* q, const double* z) const;
  double integral_rate(const double* q) const;  // ki.q: d(ki.z)/dt
  bool freeze(double u, double rate) const;     // the clamping condition

  Eigen::VectorXd kp_, ki_;
  int n_ = 1;
  bool discrete_ = false;
  double period_ = 0.0;
  double beta_ = 0.5;  // 0 forward Euler, 1/2 Tustin, 1 backward Euler
  bool clamping_ = true;
  bool limit_output_ = false;
  double u_max_ = 0.0;
};

}  // namespace aeroblocks::blocks
