#include "blocks/aeroservo/anti_alias_filter.h"

#include <cmath>

namespace aeroblocks::blocks {

BlockSchema AntiAliasFilter::schema() {
  BlockSchema s;
  s.type = "aeroservo.anti_alias_filter";
  s.summary = "analog Butterworth low-pass of order n (1..8) and cutoff fc, per channel";
  s.description =
      "H(s) = 1 / prod_k (s^2/wc^2 + 2 sin((2k-1) pi / (2n)) s/wc + 1) [x 1/(s/wc + 1) for odd n], "
      "wc = 2 pi fc: |H(j wc)| = 1/sqrt(2) (-3.01 dB) for every n, unit DC gain. Realized as a "
      "cascade of second-order sections (states: each section's output and its rate) and one "
      "first-order section for odd n; every channel of the input is filtered by its own copy "
      "(n states per channel). y has no feedthrough.";
  const std::string ref = "/digital_controller/anti_alias_filter/";
  s.params = {
      integer_param("order", "filter order n") | with_default(2) | at_least(1) | at_most(8) |
          from_reference(ref + "order"),
      number_param("fc", "cutoff (-3 dB) frequency", "Hz") | with_default(100.0) | above(0.0) |
          from_reference(ref + "cutoff_hz"),
  };
  s.inputs = {{"u", "any width: the signals to filter"}};
  s.outputs = {{"y", "same width as u: the filtered signals (no feedthrough)"}};
  s.sample_time = "continuous (order x width states)";
  s.example_params = {{"order", 4}, {"fc", 50.0}};
  return s;
}

ChannelLti AntiAliasFilter::butterworth(int order, double wc) {
  ChannelLti f;
  f.a = Eigen::MatrixXd::Zero(order, order);
  f.b = Eigen::VectorXd::Zero(order);
  f.c = Eigen::MatrixXd::Zero(1, order);
  f.d = Eigen::VectorXd::Zero(1);
  // Sections in cascade: the input of each is the output (first state) of the previous one.
  int state = 0;
  int previous_output = -1;  // -1: the block's input
  auto connect_input = [&](int row, double gain) {
    if (previous_output < 0) f.b[row] += gain;
    else f.a(row, previous_output) += gain;
  };
  for (int k = 1; k <= order / 2; ++k) {
    const double zeta = std::sin((2.0 * k - 1.0) * M_PI / (2.0 * order));
    // y'' = wc^2 (u - y) - 2 zeta wc y'
    f.a(state, state + 1) = 1.0;
    f.a(state + 1, state) = -wc * wc;
    f.a(state + 1, state + 1) = -2.0 * zeta * wc;
    connect_input(state + 1, wc * wc);
    previous_output = state;
    state += 2;
  }
  if (order % 2 == 1) {
    // y' = wc (u - y)
    f.a(state, state) = -wc;
    connect_input(state, wc);
    previous_output = state;
    state += 1;
  }
  f.c(0, previous_output) = 1.0;
  return f;
}

AntiAliasFilter::AntiAliasFilter(const BlockConfig& config) : Block("aeroservo.anti_alias_filter") {
  const auto& p = config.params;
  filter_ = butterworth(p.integer("order"), 2.0 * M_PI * p.number("fc"));
  if (config.sample_time && config.sample_time->kind == SampleKind::kDiscrete) {
    p.fail("sample_time", "the anti-alias filter is analog (continuous); remove its sample_time");
  }
  declare_input("u");
  declare_output("y", kInheritWidth, Feedthrough::kNone);
  declare_sample_time(SampleTime::continuous());
}

void AntiAliasFilter::on_input_widths(std::span<const int> widths) {
  channels_ = widths[0];
  set_output_width(0, channels_);
  declare_continuous_state(std::vector<double>(static_cast<std::size_t>(channels_ * filter_.order()), 0.0));
}

void AntiAliasFilter::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto out = y[0];
  const int n = filter_.order();
  for (int ch = 0; ch < channels_; ++ch) out[ch] = filter_.output(0, ctx.x + ch * n, 0.0);
}

void AntiAliasFilter::derivatives(const BlockContext& ctx, std::span<double> xdot) const {
  const int n = filter_.order();
  const double* u = ctx.u[0];
  for (int ch = 0; ch < channels_; ++ch) {
    filter_.state_update(ctx.x + ch * n, u[ch], xdot.data() + ch * n);
  }
}

AEROBLOCKS_REGISTER_BLOCK(AntiAliasFilter);

}  // namespace aeroblocks::blocks
