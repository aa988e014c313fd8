// aeroservo.anti_alias_filter: analog Butterworth low-pass of order n and cutoff fc, applied
// to each channel of its input, realized as a cascade of unit-DC-gain sections.
#pragma once

#include "blocks/aeroservo/channel_lti.h"
#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class AntiAliasFilter final : public Block {
 public:
  explicit AntiAliasFilter(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  bool is_linear_time_invariant() const override { return true; }

  // The per-channel realization (states: the sections' outputs and their rates).
  const ChannelLti& realization() const { return filter_; }

  // Butterworth cascade of order n, cutoff wc (rad/s): sections s^2 + 2 sin((2k-1) pi/(2n))
  // wc s + wc^2 (k = 1..n/2), and s + wc for odd n, each with unit DC gain.
  static ChannelLti butterworth(int order, double wc);

 private:
  ChannelLti filter_;
  int channels_ = 1;
};

}  // namespace aeroblocks::blocks
