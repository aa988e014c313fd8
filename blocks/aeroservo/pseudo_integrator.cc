#include "blocks/aeroservo/pseudo_integrator.h"

#include <cmath>

namespace aeroblocks::blocks {

BlockSchema PseudoIntegrator::schema() {
  BlockSchema s;
  s.type = "aeroservo.pseudo_integrator";
  s.summary =
      "position and rate from acceleration: s^n/(s+wc)^n (washout of order n) * 1/s^2; n = 2 "
      "(default) gives 1/(s+wc)^2, n = 3 also rejects a constant accelerometer bias";
  s.description =
      "Double integration of acceleration with the washout s^2/(s+wc)^2 that removes the drift "
      "(bias, initial offsets): position = a / (s+wc)^2 and rate = s a / (s+wc)^2 per channel "
      "(states [position, rate]: p' = r, r' = a - 2 wc r - wc^2 p). Above the washout (w >> wc) "
      "the amplitude error is wc^2/w^2 and the phase lead 2 atan(wc/w). "
      "mode \"channels\": input a (any width), outputs y (positions) and ydot (rates) of the same "
      "sign as a (an upward acceleration gives an upward position). mode \"pitch_plunge\": inputs "
      "a_le, a_te (accelerometers at x_le, x_te, positive up, a = -(h'' + x theta'')) are first "
      "turned into theta'' = (a_le - a_te)/(x_te - x_le) and h'' = (x_le a_te - x_te a_le)/(x_te - "
      "x_le); outputs q = {h (positive down), theta} and qdot. washout_order n: position = "
      "s^(n-2) a / (s+wc)^n and rate = s^(n-1) a / (s+wc)^n, n states per channel (controllable "
      "form: z^(n) = a - sum binom(n,i) wc^(n-i) z^(i), position z^(n-2), rate z^(n-1)). With n = "
      "2 a constant bias b gives a constant position offset b/wc^2 (bact: 0.05 m/s^2 -> 12.5 mm "
      "and, through the reconstruction, 2.4 deg of theta); n = 3 has zero DC gain, so the "
      "offset decays as e^{-wc t}, at the price of a phase lead 3 atan(wc/w) instead of "
      "2 atan(wc/w) (at the BACT flutter frequency, 26.6 rad/s: 12.9 deg instead of 8.6). "
      "Continuous without sample_time (no "
      "feedthrough); with a sample_time, the Tustin (bilinear, trapezoidal) discretization of the "
      "same filter, which has feedthrough: y_k depends on u_k.";
  s.params = {
      string_param("mode", "\"channels\" or \"pitch_plunge\"") | with_default("pitch_plunge") |
          one_of({"channels", "pitch_plunge"}),
      number_param("wc", "washout corner frequency", "rad/s") | with_default(2.0) | above(0.0) |
          from_reference("/digital_controller/pseudo_integrator/wc/value"),
      integer_param("washout_order",
                    "order n of the washout s^n/(s+wc)^n: 2 (bias passes as b/wc^2) or 3 (bias "
                    "rejected)") |
          with_default(2) | at_least(2) | at_most(4),
      vector_param("a0",
                   "steady acceleration each input read before t = 0: one value for every "
                   "input, or one per input ([a_le, a_te] in pitch_plunge mode, one per channel "
                   "otherwise); the filter starts in its steady state for it, as a filter that "
                   "has been running would (gravity: 9.80665). 0: at rest",
                   "m/s^2") |
          with_default(nlohmann::json::array({0.0})),
      number_param("x_le", "station of the leading-edge accelerometer (pitch_plunge)", "m") |
          with_default(-0.15) | from_reference("/sensors/x_leading_edge_accel/value"),
      number_param("x_te", "station of the trailing-edge accelerometer (pitch_plunge)", "m") |
          with_default(0.15) | from_reference("/sensors/x_trailing_edge_accel/value"),
  };
  s.inputs = {
      {"a", "channels mode: any width, accelerations (m/s^2)"},
      {"a_le", "pitch_plunge mode: 1, leading-edge acceleration, positive up (m/s^2)"},
      {"a_te", "pitch_plunge mode: 1, trailing-edge acceleration, positive up (m/s^2)"},
  };
  s.outputs = {
      {"y", "channels mode: same width as a, positions (m)"},
      {"ydot", "channels mode: same width as a, rates (m/s)"},
      {"q", "pitch_plunge mode: 2, h (m, positive down), theta (rad)"},
      {"qdot", "pitch_plunge mode: 2, h' (m/s), theta' (rad/s)"},
  };
  s.sample_time =
      "continuous (washout_order states per channel); discrete (Tustin, washout_order discrete "
      "states per channel) when "
      "the diagram gives a sample_time";
  s.example_params = {{"reference", "bact"}, {"mode", "pitch_plunge"}};
  return s;
}

PseudoIntegrator::PseudoIntegrator(const BlockConfig& config) : Block("aeroservo.pseudo_integrator") {
  const auto& p = config.params;
  const double wc = p.number("wc");
  pitch_plunge_ = p.string("mode") == "pitch_plunge";

  order_ = static_cast<int>(p.integer("washout_order"));

  // Controllable form of 1/(s+wc)^n: z^(n) = a - sum_i binom(n,i) wc^(n-i) z^(i); the numerators
  // s^(n-2) and s^(n-1) pick the derivatives z^(n-2) (position) and z^(n-1) (rate).
  const int n = order_;
  ChannelLti continuous;
  continuous.a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) continuous.a(i, i + 1) = 1.0;
  double binom = 1.0;  // binom(n, i)
  for (int i = 0; i < n; ++i) {
    continuous.a(n - 1, i) = -binom * std::pow(wc, n - i);
    binom = binom * (n - i) / (i + 1);
  }
  continuous.b = Eigen::VectorXd::Zero(n);
  continuous.b[n - 1] = 1.0;
  continuous.c = Eigen::MatrixXd::Zero(2, n);
  continuous.c(0, n - 2) = 1.0;
  continuous.c(1, n - 1) = 1.0;
  continuous.d = Eigen::VectorXd::Zero(2);

  discrete_ = config.sample_time && config.sample_time->kind == SampleKind::kDiscrete;
  if (config.sample_time && !discrete_) {
    p.fail("sample_time", "expected a discrete {period, offset} or none (continuous)");
  }
  channel_ = discrete_ ? tustin(continuous, config.sample_time->period) : continuous;
  a0_ = p.vector("a0");
  if (pitch_plunge_ && a0_.size() != 1 && a0_.size() != 2) {
    p.fail("a0", "expected one value or two [a_le, a_te] in pitch_plunge mode, got " +
                     std::to_string(a0_.size()));
  }

  if (pitch_plunge_) {
    const double x_le = p.number("x_le"), x_te = p.number("x_te");
    if (!(std::abs(x_te - x_le) > 1e-9)) {
      p.fail("x_te", "the two accelerometers must be at different stations (x_te != x_le)");
    }
    const double span = x_te - x_le;
    reconstruction_[0][0] = -x_te / span;  // h''     = (x_le a_te - x_te a_le) / span
    reconstruction_[0][1] = x_le / span;
    reconstruction_[1][0] = 1.0 / span;    // theta'' = (a_le - a_te) / span
    reconstruction_[1][1] = -1.0 / span;
    channels_ = 2;
    declare_input("a_le", 1);
    declare_input("a_te", 1);
  } else {
    declare_input("a");
  }
  const std::vector<int> ft = discrete_ ? (pitch_plunge_ ? std::vector<int>{0, 1} : std::vector<int>{0})
                                        : std::vector<int>{};
  const int width = pitch_plunge_ ? 2 : kInheritWidth;
  declare_output(pitch_plunge_ ? "q" : "y", width, ft);
  declare_output(pitch_plunge_ ? "qdot" : "ydot", width, ft);
  set_output_units(0, pitch_plunge_ ? std::vector<std::string>{"m", "rad"} : std::vector<std::string>{"m"});
  set_output_units(1, pitch_plunge_ ? std::vector<std::string>{"m/s", "rad/s"} : std::vector<std::string>{"m/s"});
  if (pitch_plunge_) on_input_widths(std::vector<int>{1, 1});
  declare_sample_time(discrete_ ? *config.sample_time : SampleTime::continuous());
}

void PseudoIntegrator::on_input_widths(std::span<const int> widths) {
  if (!pitch_plunge_) {
    channels_ = widths[0];
    set_output_width(0, channels_);
    set_output_width(1, channels_);
    if (a0_.size() > 1 && a0_.size() != channels_) {
      throw InputError(ErrorLocation{"", "", "a0"},
                       "expected one value or one per channel (" + std::to_string(channels_) +
                           "), got " + std::to_string(a0_.size()));
    }
  }
  // The steady state of each channel for its constant input u0: A x + B u0 = 0 (continuous)
  // or x = Ad x + Bd u0 (discrete), so x* = -A^-1 B u0 or (I - Ad)^-1 Bd u0.
  std::vector<double> x0(static_cast<std::size_t>(order_ * channels_), 0.0);
  if ((a0_.array() != 0.0).any()) {
    const int n = order_;
    const Eigen::MatrixXd lhs = discrete_ ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n) - channel_.a)
                                          : Eigen::MatrixXd(-channel_.a);
    const Eigen::VectorXd per_unit = lhs.fullPivLu().solve(channel_.b);
    for (int ch = 0; ch < channels_; ++ch) {
      double u0;
      const auto input_a0 = [&](int i) { return a0_.size() == 1 ? a0_[0] : a0_[i]; };
      if (pitch_plunge_) u0 = reconstruction_[ch][0] * input_a0(0) + reconstruction_[ch][1] * input_a0(1);
      else u0 = input_a0(ch);
      for (int i = 0; i < n; ++i) x0[static_cast<std::size_t>(n * ch + i)] = per_unit[i] * u0;
    }
  }
  if (discrete_) declare_discrete_state(x0);
  else declare_continuous_state(x0);
}

double PseudoIntegrator::channel_input(const BlockContext& ctx, int ch) const {
  if (!pitch_plunge_) return ctx.u[0][ch];
  return reconstruction_[ch][0] * ctx.u[0][0] + reconstruction_[ch][1] * ctx.u[1][0];
}

void PseudoIntegrator::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const double* state = discrete_ ? ctx.xd : ctx.x;
  const auto position = y[0];
  const auto rate = y[1];
  for (int ch = 0; ch < channels_; ++ch) {
    const double u = discrete_ ? channel_input(ctx, ch) : 0.0;  // continuous: no feedthrough
    position[ch] = channel_.output(0, state + order_ * ch, u);
    rate[ch] = channel_.output(1, state + order_ * ch, u);
  }
}

void PseudoIntegrator::derivatives(const BlockContext& ctx, std::span<double> xdot) const {
  if (discrete_) return;
  for (int ch = 0; ch < channels_; ++ch) {
    channel_.state_update(ctx.x + order_ * ch, channel_input(ctx, ch), xdot.data() + order_ * ch);
  }
}

void PseudoIntegrator::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  if (!discrete_) return;
  for (int ch = 0; ch < channels_; ++ch) {
    channel_.state_update(ctx.xd + order_ * ch, channel_input(ctx, ch), xd_next.data() + order_ * ch);
  }
}

AEROBLOCKS_REGISTER_BLOCK(PseudoIntegrator);

}  // namespace aeroblocks::blocks
