// The flap as a moved surface: the grid's nodes turn about the hinge by a fraction of the
// deflection, so the wall aft of the hinge is the deflected flap and the cells next to it turn
// with it (the boundary layer is carried rigidly), while the fraction falls smoothly to zero
// ahead of the hinge and away from the wall.
//
// Node (i, j) with undeformed position X0 turns by w(i, j) delta clockwise (trailing edge
// down for delta > 0) about the hinge H = (x_hinge, 0):
//   X = H + R(-w delta) (X0 - H),
//   w = S((x_wall(i) - x_hinge + b) / (2 b)) * (1 - S((d - r_rigid) / (r_decay - r_rigid))),
// with x_wall(i) the chord station of the column's wall node, d = |X0(i, j) - X0(i, 0)| the
// node's distance from it along the grid line, b = fairing + d / 2 (the fairing along the wall,
// widening outwards so that neighbouring grid lines shear less), and S the C2 smooth step
// 6t^5 - 15t^4 + 10t^3 on [0, 1]. On the wall the flap is rigid aft of x_hinge + fairing and
// the section unchanged ahead of x_hinge - fairing; between them the surface is faired
// smoothly (a single-block grid has no hinge gap). A node's weight depends only on its own
// undeformed position and its column's wall node, so every multigrid level (every other node
// line of the one below) deforms to exactly the nodes of the finer level it shares.
#pragma once

#include <vector>

#include "cfd/grid.h"

namespace aeroblocks::cfd {

struct FlapDeformationSpec {
  double x_hinge = 0.75;
  double fairing = 0.02;       // half-width of the hinge fairing on the wall (chords)
  double rigid_radius = 0.05;  // nodes this close to their wall node turn with the flap
  double decay_radius = 1.0;   // nodes this far stay where they are
};

// Throws std::invalid_argument naming the field for a spec outside fairing > 0,
// 0 <= rigid_radius < decay_radius.
void check_flap_deformation_spec(const FlapDeformationSpec& spec);

class FlapDeformation {
 public:
  // The weights of the undeformed grid's nodes (node_x, node_y of `base`).
  FlapDeformation(const OGrid& base, const FlapDeformationSpec& spec);

  // The nodes at deflection delta (rad) into x and y, each (ni + 1) (nj + 1) long (the grid's
  // node layout). Allocates nothing.
  void nodes(double delta, double* x, double* y) const;
  // The velocity of node k (index j * (ni + 1) + i) for the rate deltadot at deflection delta.
  void node_velocity(int k, double delta, double deltadot, double& vx, double& vy) const;
  double weight(int i, int j) const { return weight_[j * (ni_ + 1) + i]; }
  int ni() const { return ni_; }
  int nj() const { return nj_; }

 private:
  int ni_ = 0, nj_ = 0;
  double x_hinge_ = 0.75;
  std::vector<double> base_x_, base_y_, weight_;
};

// The area swept by the straight face from a to b while its ends move linearly from (a0, b0)
// to (a1, b1), positive towards the left of a -> b. Exact for that motion: the four faces of a
// quadrilateral cell sum to the change of its area (the discrete geometric conservation law).
inline double swept_area_left(double ax0, double ay0, double bx0, double by0, double ax1, double ay1, double bx1,
                              double by1) {
  // The bilinear patch (a0, b0, b1, a1): half the cross product of its diagonals.
  return 0.5 * ((bx1 - ax0) * (ay1 - by0) - (by1 - ay0) * (ax1 - bx0));
}

}  // namespace aeroblocks::cfd
