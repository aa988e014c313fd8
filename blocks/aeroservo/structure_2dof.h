// aeroservo.structure_2dof: the pitch-and-plunge structure of the BACT wing,
//   M q'' + C q' + K q = Q + Ma_added q'' + Mc delta'',   q = {h, theta},
// solved for q'' with (M - Ma_added), so that the aerodynamic added mass (an input from the
// aerodynamic block that does not depend on q'') causes no algebraic loop.
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class Structure2Dof final : public Block {
 public:
  // Output port indices (inputs: Q, [Ma], flap; see in_flap_).
  static constexpr int kOutQ = 0, kOutQdot = 1, kOutQddot = 2, kOutEnergy = 3;

  explicit Structure2Dof(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override;
  // Affine in (x, u) only without the added-mass port: (M - Ma)^-1 is not affine in Ma.
  bool is_linear_time_invariant() const override { return !has_added_mass_port_; }
  // With a constant added-mass matrix (the quasi-steady block's Ma) it is LTI again.
  std::vector<int> lti_when_constant() const override {
    return has_added_mass_port_ ? std::vector<int>{1} : std::vector<int>{};
  }

  const Eigen::Matrix2d& mass() const { return mass_; }
  const Eigen::Matrix2d& damping() const { return damping_; }
  const Eigen::Matrix2d& stiffness() const { return stiffness_; }
  const Eigen::Vector2d& flap_inertia() const { return flap_inertia_; }  // Mc

 private:
  // q'' from the state and the inputs (no allocation: fixed-size 2x2 algebra).
  Eigen::Vector2d acceleration(const BlockContext& ctx) const;

  Eigen::Matrix2d mass_, damping_, stiffness_;
  Eigen::Vector2d flap_inertia_;  // Mc = -[S_hdelta; S_thetadelta]
  bool has_added_mass_port_ = true;
  int in_flap_ = 2;  // 1 without the Ma port
  std::string file_, id_;
};

}  // namespace aeroblocks::blocks
