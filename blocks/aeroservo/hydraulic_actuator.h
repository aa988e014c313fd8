// aeroservo.hydraulic_actuator: third-order flap servo
//   delta / delta_cmd = wa^2 p / ((s + p)(s^2 + 2 za wa s + wa^2))
// with inelastic hard stops at +/- delta_max (located by zero crossing; the piston rests on a
// stop while the valve stage pushes it there) and an optional rate limit of its first-order
// (valve) stage. Outputs flap = (delta, delta', delta'').
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class HydraulicActuator final : public Block {
 public:
  explicit HydraulicActuator(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  void jump_continuous_state(const BlockContext& ctx, std::span<const int> directions,
                             std::span<double> x) const override;
  bool is_linear_time_invariant() const override { return true; }

  // Mode values of mode 0 (position) and mode 1 (rate, when rate_max > 0).
  static constexpr int kLower = -1, kLinear = 0, kUpper = 1;

 private:
  double valve_rate(const BlockContext& ctx) const;  // p (delta_cmd - x1), before the rate limit
  void update_modes_from_state(const BlockContext& ctx) const;

  double wa_ = 0.0, za_ = 0.0, p_ = 0.0;
  double delta_max_ = 0.0;
  double rate_max_ = 0.0;  // 0: no rate limit
  double tolerance_ = 0.0; // hysteresis when modes are re-derived from the state at hits
};

}  // namespace aeroblocks::blocks
