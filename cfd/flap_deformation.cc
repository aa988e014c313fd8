#include "cfd/flap_deformation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aeroblocks::cfd {
namespace {

double smooth_step(double t) {
  if (t <= 0.0) return 0.0;
  if (t >= 1.0) return 1.0;
  return t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
}

}  // namespace

void check_flap_deformation_spec(const FlapDeformationSpec& s) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("flap deformation: " + what); };
  if (!(std::isfinite(s.fairing) && s.fairing > 0.0))
    fail("fairing is " + std::to_string(s.fairing) + " (expected a positive half-width in chords, 0.02 by default)");
  if (!(std::isfinite(s.rigid_radius) && s.rigid_radius >= 0.0))
    fail("rigid_radius is " + std::to_string(s.rigid_radius) + " (expected a non-negative distance in chords)");
  if (!(std::isfinite(s.decay_radius) && s.decay_radius > s.rigid_radius))
    fail("decay_radius is " + std::to_string(s.decay_radius) + " (expected more than rigid_radius, " +
         std::to_string(s.rigid_radius) + ")");
}

FlapDeformation::FlapDeformation(const OGrid& base, const FlapDeformationSpec& spec)
    : ni_(base.ni), nj_(base.nj), x_hinge_(spec.x_hinge), base_x_(base.node_x), base_y_(base.node_y) {
  check_flap_deformation_spec(spec);
  weight_.assign(base_x_.size(), 0.0);
  for (int j = 0; j <= nj_; ++j)
    for (int i = 0; i <= ni_; ++i) {
      const double xw = base.node_xi(i, 0), yw = base.node_yi(i, 0);
      const double d = std::hypot(base.node_xi(i, j) - xw, base.node_yi(i, j) - yw);
      const double b = spec.fairing + 0.5 * d;
      const double chordwise = smooth_step((xw - spec.x_hinge + b) / (2.0 * b));
      const double outward = 1.0 - smooth_step((d - spec.rigid_radius) / (spec.decay_radius - spec.rigid_radius));
      weight_[j * (ni_ + 1) + i] = chordwise * outward;
    }
}

void FlapDeformation::nodes(double delta, double* x, double* y) const {
  const std::size_t n = base_x_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double w = weight_[k];
    if (w == 0.0 || delta == 0.0) {
      x[k] = base_x_[k];
      y[k] = base_y_[k];
      continue;
    }
    const double c = std::cos(w * delta), s = std::sin(w * delta);
    const double rx = base_x_[k] - x_hinge_, ry = base_y_[k];
    x[k] = x_hinge_ + c * rx + s * ry;  // clockwise by w delta
    y[k] = -s * rx + c * ry;
  }
}

void FlapDeformation::node_velocity(int k, double delta, double deltadot, double& vx, double& vy) const {
  const double w = weight_[k];
  const double c = std::cos(w * delta), s = std::sin(w * delta);
  const double rx = base_x_[k] - x_hinge_, ry = base_y_[k];
  const double px = c * rx + s * ry, py = -s * rx + c * ry;  // the deformed node about the hinge
  // d/dt of R(-w delta) r: a clockwise rotation at rate w deltadot.
  vx = w * deltadot * py;
  vy = -w * deltadot * px;
}

}  // namespace aeroblocks::cfd
