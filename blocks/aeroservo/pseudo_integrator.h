// aeroservo.pseudo_integrator: position from acceleration through the washed-out double
// integrator s^2/(s+wc)^2 * 1/s^2 = 1/(s+wc)^2 (bact.json), per channel or reconstructing
// {h, theta} from two accelerometers; continuous, or discretized with Tustin when the diagram
// gives a sample_time.
#pragma once

#include "blocks/aeroservo/channel_lti.h"
#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class PseudoIntegrator final : public Block {
 public:
  explicit PseudoIntegrator(const BlockConfig& config);
  static BlockSchema schema();

  void on_input_widths(std::span<const int> widths) override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  bool is_linear_time_invariant() const override { return true; }

  // One channel: states [position, rate]; outputs [position, rate]. Continuous or Tustin.
  const ChannelLti& channel() const { return channel_; }

 private:
  // The acceleration filtered by channel ch (after the reconstruction in pitch_plunge mode).
  double channel_input(const BlockContext& ctx, int ch) const;

  ChannelLti channel_;
  bool discrete_ = false;
  bool pitch_plunge_ = false;
  int channels_ = 1;
  // pitch_plunge: [h''; theta''] = reconstruction_ [a_le; a_te]
  double reconstruction_[2][2] = {{0, 0}, {0, 0}};
};

}  // namespace aeroblocks::blocks
