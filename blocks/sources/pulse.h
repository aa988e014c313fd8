// source.pulse: a periodic rectangular pulse, high (amplitude) on
// [delay + k period, delay + k period + width), 0 otherwise.
//
// Modes {cycle k, high}: the pulse is in cycle k and either waiting for its rising edge
// (high = 0, next edge delay + k period) or high (next edge delay + k period + width).
// The single zero-crossing surface g = t - next_edge(modes) is smooth between events; each
// located crossing advances the modes to the next edge.
#pragma once

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class PulseSource final : public Block {
 public:
  explicit PulseSource(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void zero_crossings(const BlockContext& ctx, std::span<double> g) const override;
  void on_zero_crossing(const BlockContext& ctx, std::span<const int> directions,
                        std::span<int> modes) const override;
  // With its modes frozen the output is a constant.
  bool is_linear_time_invariant() const override { return true; }

  // The edge the pulse waits for in cycle k, high or not.
  double next_edge(int cycle, bool high) const;

 private:
  void set_modes_from_time(double t, int* modes) const;

  std::string id_;
  double period_;
  double width_;
  double amplitude_;
  double delay_;
};

}  // namespace aeroblocks::blocks
