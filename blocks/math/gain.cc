#include "blocks/math/gain.h"

#include "runtime/core/errors.h"

namespace aeroblocks::blocks {

BlockSchema Gain::schema() {
  BlockSchema s;
  s.type = "math.gain";
  s.summary = "y = K u (scalar K: any width; matrix K: u has cols(K) elements, y rows(K))";
  s.description =
      "A scalar gain multiplies every element of u, whatever its width; a matrix gain is a "
      "matrix-vector product, so u must have cols(K) elements and y has rows(K). Direct "
      "feedthrough; linear time-invariant.";
  s.params = {matrix_param("k", "gain: a number or a matrix [[...], ...]", "units of y per units of u") | with_default(1.0)};
  s.inputs = {{"u", "input; width cols(K), or any width for a scalar K"}};
  s.outputs = {{"y", "K u; width rows(K), or the input's width for a scalar K (direct feedthrough)"}};
  s.sample_time = "inherited";
  s.example_params = {{"k", 2.0}};
  return s;
}

Gain::Gain(const BlockConfig& config) : Block("math.gain"), id_(config.id) {
  k_ = config.params.matrix("k");
  scalar_ = k_.rows() == 1 && k_.cols() == 1;
  if (k_.size() == 0) config.params.fail("k", "expected a non-empty gain");
  declare_input("u", scalar_ ? kInheritWidth : static_cast<int>(k_.cols()));
  declare_output("y", scalar_ ? kInheritWidth : static_cast<int>(k_.rows()), Feedthrough::kAll);
  declare_sample_time(config.sample_time.value_or(SampleTime::inherited()));
}

void Gain::on_input_widths(std::span<const int> widths) {
  if (scalar_) set_output_width(0, widths[0]);
}

void Gain::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto u = ctx.input(0);
  const auto out = y[0];
  if (scalar_) {
    const double k = k_(0, 0);
    for (std::size_t i = 0; i < u.size(); ++i) out[i] = k * u[i];
    return;
  }
  Eigen::Map<Eigen::VectorXd>(out.data(), out.size()).noalias() =
      k_ * Eigen::Map<const Eigen::VectorXd>(u.data(), u.size());
}

AEROBLOCKS_REGISTER_BLOCK(Gain);

}  // namespace aeroblocks::blocks
