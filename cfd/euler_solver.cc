#include "cfd/euler_solver.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "cfd/boundary.h"
#include "cfd/flux.h"
#include "cfd/spalart_allmaras.h"
#include "cfd/viscous.h"

namespace aeroblocks::cfd {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kRowsPerTask = 4;
constexpr int kFaceGeo = 6;  // per-face viscous geometry: t (2), 1 / d, normal distance, offset (2)
constexpr int kWallGroup = 8;  // wall segments per bounding box of the wall-distance search

inline Prim load(const double* w) { return {w[0], w[1], w[2], w[3]}; }
inline void store(double* w, const Prim& p) {
  w[0] = p.rho;
  w[1] = p.u;
  w[2] = p.v;
  w[3] = p.p;
}

template <double (*face_value)(double, double, double)>
inline void reconstruct_with(const double* aa, const double* a, const double* b, const double* bb, double nx,
                             double ny, Prim& L, Prim& R) {
  auto qn = [&](const double* w) { return w[1] * nx + w[2] * ny; };
  auto qt = [&](const double* w) { return w[2] * nx - w[1] * ny; };
  const double rl = face_value(aa[0], a[0], b[0]), rr = face_value(bb[0], b[0], a[0]);
  const double pl = face_value(aa[3], a[3], b[3]), pr = face_value(bb[3], b[3], a[3]);
  const double nl = face_value(qn(aa), qn(a), qn(b)), nr = face_value(qn(bb), qn(b), qn(a));
  const double tl = face_value(qt(aa), qt(a), qt(b)), tr = face_value(qt(bb), qt(b), qt(a));
  L = {rl, nl * nx - tl * ny, nl * ny + tl * nx, pl};
  R = {rr, nr * nx - tr * ny, nr * ny + tr * nx, pr};
  if (!(L.rho > 0.0 && L.p > 0.0)) L = load(a);  // keep positivity: first order at this face
  if (!(R.rho > 0.0 && R.p > 0.0)) R = load(b);
}

// MUSCL left/right states at the face between cells a and b, with a's backward neighbour aa
// and b's forward neighbour bb (pointers to primitive quadruples). Velocity is limited in
// its face-normal and tangential components, so the scheme does not depend on the
// orientation of the axes (a pitched grid in a rotated stream gives the same solution).
// order 1: first order; 2: MUSCL, van Albada limited unless `limited` is false.
inline void reconstruct(const double* aa, const double* a, const double* b, const double* bb, double nx,
                        double ny, int order, bool limited, Prim& L, Prim& R) {
  if (order == 1) {
    L = load(a);
    R = load(b);
  } else if (limited) {
    reconstruct_with<muscl_face_value>(aa, a, b, bb, nx, ny, L, R);
  } else {
    reconstruct_with<unlimited_face_value>(aa, a, b, bb, nx, ny, L, R);
  }
}

}  // namespace

FlowModel parse_flow_model(const std::string& name) {
  if (name == "euler") return FlowModel::euler;
  if (name == "rans-sa") return FlowModel::rans_sa;
  if (name == "laminar") return FlowModel::laminar;
  throw std::invalid_argument("unknown flow model '" + name + "' (expected euler, rans-sa or laminar)");
}

FlapModel parse_flap_model(const std::string& name) {
  if (name == "transpiration") return FlapModel::transpiration;
  if (name == "moved-surface") return FlapModel::moved_surface;
  throw std::invalid_argument("unknown flap model '" + name + "' (expected transpiration or moved-surface)");
}

const char* flap_model_name(FlapModel model) {
  switch (model) {
    case FlapModel::transpiration: return "transpiration";
    case FlapModel::moved_surface: return "moved-surface";
    default: return "by model";
  }
}

std::string flap_model_problem(FlowModel model, FlapModel flap) {
  if (model == FlowModel::euler || flap != FlapModel::transpiration) return {};
  return std::string("flow model ") + flow_model_name(model) +
         ": the flap cannot be a transpiration condition on a viscous wall (it has no steady effect under no-slip, "
         "docs/rans.md); expected moved-surface";
}

const char* flow_model_name(FlowModel model) {
  switch (model) {
    case FlowModel::rans_sa: return "rans-sa";
    case FlowModel::laminar: return "laminar";
    default: return "euler";
  }
}

EulerSolver::EulerSolver(OGrid grid, const FlowConditions& flow, const SolverOptions& options)
    : grid_(std::move(grid)), flow_(flow), options_(options) {
  if (!(flow_.gamma > 1.0)) throw std::invalid_argument("gamma must be above 1");
  if (!(flow_.mach > 0.0 && flow_.mach < 5.0)) throw std::invalid_argument("Mach number must be in (0, 5)");
  if (!(options_.lusgs_omega >= 1.0)) throw std::invalid_argument("lusgs_omega must be at least 1");
  if (options_.order != 1 && options_.order != 2) throw std::invalid_argument("order must be 1 or 2");
  viscous_ = flow_.model != FlowModel::euler;
  turbulent_ = flow_.model == FlowModel::rans_sa;
  if (viscous_) {
    const std::string model = std::string("flow model ") + flow_model_name(flow_.model) + ": ";
    auto positive = [&](double v, const char* what, const char* expected) {
      if (!(std::isfinite(v) && v > 0.0))
        throw std::invalid_argument(model + what + " is " + std::to_string(v) + " (expected " + expected + ")");
    };
    if (flow_.reynolds == 0.0)
      throw std::invalid_argument(model + "the Reynolds number is missing (expected a positive Reynolds number per chord)");
    positive(flow_.reynolds, "the Reynolds number", "a positive, finite Reynolds number per chord");
    positive(flow_.temperature, "the free-stream temperature", "a positive temperature in kelvin");
    positive(flow_.prandtl, "the Prandtl number", "a positive number, 0.72 for air");
    positive(flow_.prandtl_turbulent, "the turbulent Prandtl number", "a positive number, 0.9 by default");
    if (turbulent_ && !(std::isfinite(flow_.nu_tilde_farfield) && flow_.nu_tilde_farfield >= 0.0))
      throw std::invalid_argument(model + "the far-field nu_tilde / nu_inf is " + std::to_string(flow_.nu_tilde_farfield) +
                                  " (expected a non-negative number, 3 by TMR)");
    mu_inf_ = freestream_viscosity(flow_);
    nu_tilde_inf_ = flow_.nu_tilde_farfield * mu_inf_;  // rho_inf = 1
  }
  // The flap: transpiration turns the flow at the wall, which under no-slip has no speed to
  // turn (2 deg at M 0.3: C_L 0.00001 with rans-sa against 0.147 with Euler; docs/rans.md).
  if (const std::string problem = flap_model_problem(flow_.model, options_.flap); !problem.empty())
    throw std::invalid_argument(problem);
  moved_flap_ = options_.flap == FlapModel::moved_surface || (options_.flap == FlapModel::by_model && viscous_);
  pool_ = std::make_unique<ThreadPool>(options_.threads);
  make_level(grid_, options_.order);
  while (static_cast<int>(levels_.size()) < options_.multigrid_levels) {
    const OGrid& g = levels_.back()->grid;
    if (g.ni % 4 != 0 || g.nj % 2 != 0 || g.ni / 2 < 16 || g.nj / 2 < 4) break;
    make_level(coarsen(g), 1);
  }
  const int n = grid_.num_cells();
  for (auto* s : {&cur_, &next_}) {
    *s = std::make_unique<FlowState>();
    (*s)->U.assign(4 * n, 0.0);
    (*s)->Un.assign(4 * n, 0.0);
    (*s)->Unm1.assign(4 * n, 0.0);
    (*s)->wall_p.assign(grid_.ni, 0.0);
    if (turbulent_)
      for (auto* v : {&(*s)->N, &(*s)->Nn, &(*s)->Nnm1}) v->assign(n, 0.0);
    if (viscous_)
      for (auto* v : {&(*s)->wall_cf, &(*s)->wall_yplus}) v->assign(grid_.ni, 0.0);
  }
  if (viscous_) {
    compute_wall_distance();
    nu_lam_.assign(n, 0.0);
  }
  if (turbulent_) {
    sa_coef_.assign(4 * n, 0.0);
    sa_dN_.assign(n, 0.0);
    sa_diag_.assign(n, 0.0);
    sa_chunk_max_.assign(levels_[0]->chunks, 0.0);
  }
  reset_to_freestream();
}

EulerSolver::~EulerSolver() = default;

void EulerSolver::make_level(OGrid grid, int order) {
  auto L = std::make_unique<Level>();
  const int ni = grid.ni, nj = grid.nj, n = grid.num_cells();
  L->order = order;
  L->chunks = std::clamp(options_.chunks, 1, ni / 4);
  L->sx = ni + 4;
  L->W.assign(static_cast<std::size_t>(4 * L->sx * (nj + 4)), 0.0);
  L->Fi.assign(4 * (ni + 1) * nj, 0.0);
  L->Fj.assign(4 * ni * (nj + 1), 0.0);
  L->lam_i.assign((ni + 1) * nj, 0.0);
  L->lam_j.assign(ni * (nj + 1), 0.0);
  L->dU.assign(4 * n, 0.0);
  L->R.assign(4 * n, 0.0);
  L->diag.assign(n, 0.0);
  L->chunk_norm.assign(L->chunks, 0.0);
  for (auto* v : {&L->nxi, &L->nyi, &L->vgi}) v->assign((ni + 1) * nj, 0.0);
  for (auto* v : {&L->nxj, &L->nyj, &L->vgj}) v->assign(ni * (nj + 1), 0.0);
  for (auto* v : {&L->wall_nx, &L->wall_ny, &L->wall_vbn, &L->wall_x, &L->wall_y, &L->vortex_x, &L->vortex_y})
    v->assign(ni, 0.0);
  L->on_flap.resize(ni);
  for (int i = 0; i < ni; ++i) L->on_flap[i] = grid.fj_x[i] > options_.x_hinge ? 1 : 0;
  if (!levels_.empty())
    for (auto* v : {&L->U, &L->U0, &L->Un, &L->Unm1, &L->forcing}) v->assign(4 * n, 0.0);
  if (moved_flap_) {
    L->deform = std::make_unique<FlapDeformation>(grid, flap_spec());
    const std::size_t nodes = grid.node_x.size();
    for (auto* v : {&L->xn, &L->yn, &L->xnm1, &L->ynm1}) v->assign(nodes, 0.0);
    for (auto* v : {&L->area_n, &L->area_nm1}) v->assign(n, 0.0);
    L->vdef_i.assign((ni + 1) * nj, 0.0);
    L->vdef_j.assign(ni * (nj + 1), 0.0);
    for (auto* v : {&L->wall_dvx, &L->wall_dvy}) v->assign(ni, 0.0);
  }
  L->grid = std::move(grid);
  if (viscous_) make_viscous_geometry(*L);
  levels_.push_back(std::move(L));
}

void EulerSolver::freestream(double* u4) const {
  const double a = flow_.alpha_deg * kPi / 180.0;
  const double u = flow_.mach * std::cos(a), v = flow_.mach * std::sin(a);
  u4[0] = 1.0;
  u4[1] = u;
  u4[2] = v;
  u4[3] = 1.0 / (flow_.gamma * (flow_.gamma - 1.0)) + 0.5 * (u * u + v * v);
}

void EulerSolver::reset_to_freestream(const Motion& m) {
  double u4[4];
  freestream(u4);
  for (auto* s : {cur_.get(), next_.get()}) {
    for (int c = 0; c < num_cells(); ++c)
      for (int k = 0; k < 4; ++k) s->U[4 * c + k] = s->Un[4 * c + k] = s->Unm1[4 * c + k] = u4[k];
    s->motion = m;
    s->t = 0.0;
    s->dt_prev = 0.0;
    s->delta_nm1 = m.delta;
    s->circulation = 0.0;
    for (auto* v : {&s->N, &s->Nn, &s->Nnm1}) std::fill(v->begin(), v->end(), nu_tilde_inf_);
  }
  circulation_ = 0.0;
  set_motion(m);
  nut_ = cur_->N.data();
  evaluate_fluxes(*levels_[0], cur_->U.data());
  compute_coefficients(*cur_);
}

void EulerSolver::set_state(const std::vector<double>& U, const Motion& m) {
  if (U.size() != cur_->U.size())
    throw std::invalid_argument("set_state: " + std::to_string(U.size()) + " values for " + std::to_string(num_cells()) +
                                " cells (expected 4 per cell)");
  reset_to_freestream(m);
  cur_->U = U;
  cur_->Un = U;
  cur_->Unm1 = U;
  nut_ = cur_->N.data();
  evaluate_fluxes(*levels_[0], cur_->U.data());
  compute_coefficients(*cur_);
}

FlapDeformationSpec EulerSolver::flap_spec() const {
  FlapDeformationSpec spec;
  spec.x_hinge = options_.x_hinge;
  spec.fairing = options_.flap_fairing;
  spec.rigid_radius = options_.flap_rigid_radius;
  spec.decay_radius = options_.flap_decay_radius;
  return spec;
}

void EulerSolver::set_motion(const Motion& m, const FlapStep* step) {
  if (moved_flap_) {
    bool changed = false;
    for (auto& L : levels_) changed = update_flap_geometry(*L, m, step) || changed;
    if (changed && viscous_) compute_wall_distance();
  }
  for (auto& L : levels_) set_level_motion(*L, m);
}

namespace {
// Shoelace area of cell (i, j) from nodes in the grid's layout (clockwise, so negated).
inline double cell_area(const double* x, const double* y, int ni, int i, int j) {
  const int a = j * (ni + 1) + i, b = a + 1, c = b + ni + 1, d = a + ni + 1;
  return -0.5 * ((x[a] * y[b] - x[b] * y[a]) + (x[b] * y[c] - x[c] * y[b]) + (x[c] * y[d] - x[d] * y[c]) +
                 (x[d] * y[a] - x[a] * y[d]));
}
}  // namespace

bool EulerSolver::update_flap_geometry(Level& L, const Motion& m, const FlapStep* step) {
  OGrid& g = L.grid;
  const int ni = g.ni, nj = g.nj;
  bool changed = false;
  if (m.delta != L.geometry_delta) {
    L.deform->nodes(m.delta, g.node_x.data(), g.node_y.data());
    try {
      compute_metrics(g);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("a flap deflection of " + std::to_string(m.delta * 180.0 / kPi) +
                                  " deg folds the deformed grid (" + e.what() +
                                  "): lower the deflection or widen the deformation (flap_decay_radius)");
    }
    if (viscous_) make_viscous_geometry(L);
    L.geometry_delta = m.delta;
    changed = true;
  }
  L.moving_volumes = step != nullptr;
  if (!step) {
    // Held at m: no volume changes; the wall moves at the flap's rate (as transpiration's rate
    // term does on a fixed wall).
    std::fill(L.vdef_i.begin(), L.vdef_i.end(), 0.0);
    std::fill(L.vdef_j.begin(), L.vdef_j.end(), 0.0);
    for (int i = 0; i < ni; ++i) {
      double ax = 0.0, ay = 0.0, bx = 0.0, by = 0.0;
      if (m.deltadot != 0.0) {
        L.deform->node_velocity(i, m.delta, m.deltadot, ax, ay);
        L.deform->node_velocity(i + 1, m.delta, m.deltadot, bx, by);
      }
      L.wall_dvx[i] = 0.5 * (ax + bx);
      L.wall_dvy[i] = 0.5 * (ay + by);
    }
    return changed;
  }
  // A physical step from the time levels n - 1 and n to n + 1 (the grid's nodes now).
  double* xa = L.xn.data();
  double* ya = L.yn.data();
  double* xb = L.xnm1.data();
  double* yb = L.ynm1.data();
  L.deform->nodes(step->delta_n, xa, ya);
  L.deform->nodes(step->delta_nm1, xb, yb);
  const double* x1 = g.node_x.data();
  const double* y1 = g.node_y.data();
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      L.area_n[j * ni + i] = cell_area(xa, ya, ni, i, j);
      L.area_nm1[j * ni + i] = cell_area(xb, yb, ni, i, j);
    }
  // The grid's normal speed times length on each face is its swept area in the time
  // derivative's own form, (3 dA^{n+1} - dA^n) / (2 dt) for BDF2 and dA^{n+1} / dt for BDF1:
  // summed over a cell's faces that is the time term's (3 V^{n+1} - 4 V^n + V^{n-1}) / (2 dt),
  // so a uniform flow stays uniform on the deforming grid.
  const double dt = step->dt;
  auto speed = [&](int a, int b, double sign, double len) {
    const double now = sign * swept_area_left(xa[a], ya[a], xa[b], ya[b], x1[a], y1[a], x1[b], y1[b]);
    if (!step->bdf2) return now / (dt * len);
    const double before = sign * swept_area_left(xb[a], yb[a], xb[b], yb[b], xa[a], ya[a], xa[b], ya[b]);
    return (3.0 * now - before) / (2.0 * dt * len);
  };
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i <= ni; ++i) {  // along (i, j) -> (i, j + 1), normal to its left
      const int f = j * (ni + 1) + i, a = j * (ni + 1) + i;
      L.vdef_i[f] = speed(a, a + ni + 1, 1.0, g.fi_len[f]);
    }
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i < ni; ++i) {  // along (i, j) -> (i + 1, j), normal to its right
      const int f = j * ni + i, a = j * (ni + 1) + i;
      L.vdef_j[f] = speed(a, a + 1, -1.0, g.fj_len[f]);
    }
  // The wall's velocity: its midpoint's motion in the same time derivative.
  for (int i = 0; i < ni; ++i) {
    const double m1x = 0.5 * (x1[i] + x1[i + 1]), m1y = 0.5 * (y1[i] + y1[i + 1]);
    const double m0x = 0.5 * (xa[i] + xa[i + 1]), m0y = 0.5 * (ya[i] + ya[i + 1]);
    if (step->bdf2) {
      const double mmx = 0.5 * (xb[i] + xb[i + 1]), mmy = 0.5 * (yb[i] + yb[i + 1]);
      L.wall_dvx[i] = (3.0 * m1x - 4.0 * m0x + mmx) / (2.0 * dt);
      L.wall_dvy[i] = (3.0 * m1y - 4.0 * m0y + mmy) / (2.0 * dt);
    } else {
      L.wall_dvx[i] = (m1x - m0x) / dt;
      L.wall_dvy[i] = (m1y - m0y) / dt;
    }
  }
  return changed;
}

void EulerSolver::set_level_motion(Level& L, const Motion& m) {
  const OGrid& g = L.grid;
  const int ni = g.ni, nj = g.nj;
  const double c = std::cos(m.theta), s = std::sin(m.theta);
  const double xp = options_.x_pivot;
  L.cos_t = c;
  L.sin_t = s;
  // Body vectors rotate by -theta (nose up is clockwise with x aft, y up).
  auto rotate = [&](double x, double y, double& X, double& Y) {
    X = c * x + s * y;
    Y = -s * x + c * y;
  };
  // Rigid grid velocity at the position r relative to the pivot: (0, -hdot) + omega x r with
  // omega_z = -thetadot. Linear in r, so the face-midpoint values sum to zero around every
  // cell (geometric conservation with constant areas).
  auto grid_velocity = [&](double rx, double ry, double& vx, double& vy) {
    vx = m.thetadot * ry;
    vy = -m.hdot - m.thetadot * rx;
  };
  for (int f = 0; f < (ni + 1) * nj; ++f) {
    double nx, ny, rx, ry, vx, vy;
    rotate(g.fi_nx[f], g.fi_ny[f], nx, ny);
    rotate(g.fi_x[f] - xp, g.fi_y[f], rx, ry);
    grid_velocity(rx, ry, vx, vy);
    L.nxi[f] = nx;
    L.nyi[f] = ny;
    L.vgi[f] = vx * nx + vy * ny;
    if (L.moving_volumes) L.vgi[f] += L.vdef_i[f];
  }
  double hx, hy;
  rotate(options_.x_hinge - xp, 0.0, hx, hy);
  const double cd = std::cos(m.delta), sd = std::sin(m.delta);
  for (int f = 0; f < ni * (nj + 1); ++f) {
    double nx, ny, rx, ry, vx, vy;
    rotate(g.fj_nx[f], g.fj_ny[f], nx, ny);
    rotate(g.fj_x[f] - xp, g.fj_y[f], rx, ry);
    grid_velocity(rx, ry, vx, vy);
    L.nxj[f] = nx;
    L.nyj[f] = ny;
    L.vgj[f] = vx * nx + vy * ny;
    if (L.moving_volumes) L.vgj[f] += L.vdef_j[f];
    if (f < ni) {
      L.wall_x[f] = xp + rx;
      L.wall_y[f] = -m.h + ry;
    }
    if (f < ni && moved_flap_) {  // wall face of the deformed grid: it moves, no transpiration
      double dx, dy;
      rotate(L.wall_dvx[f], L.wall_dvy[f], dx, dy);
      double bx = vx + dx, by = vy + dy;
      if (L.moving_volumes) {  // the normal part is the face's own speed (no mass through it)
        const double excess = L.vgj[f] - (bx * nx + by * ny);
        bx += excess * nx;
        by += excess * ny;
      }
      L.wall_nx[f] = nx;
      L.wall_ny[f] = ny;
      L.wall_vbn[f] = bx * nx + by * ny;
      if (viscous_) {
        L.wall_ux[f] = bx;
        L.wall_uy[f] = by;
      }
    } else if (f < ni) {  // wall face: transpiration about the flap hinge
      double ex = nx, ey = ny, bx = vx, by = vy;
      if (L.on_flap[f]) {
        ex = cd * nx + sd * ny;  // the deflected flap's normal (rotated by -delta)
        ey = -sd * nx + cd * ny;
        bx += m.deltadot * (ry - hy);  // flap rotation (clockwise for deltadot > 0) about the hinge
        by += -m.deltadot * (rx - hx);
      }
      L.wall_nx[f] = ex;
      L.wall_ny[f] = ey;
      L.wall_vbn[f] = bx * ex + by * ey;
      if (viscous_) {  // no-slip: the grid's velocity, with the flap's transpiration normal to it
        const double excess = L.wall_vbn[f] - (vx * ex + vy * ey);
        L.wall_ux[f] = vx + excess * ex;
        L.wall_uy[f] = vy + excess * ey;
      }
    }
  }
  // Far-field point vortex at the quarter chord (Prandtl-Glauert form): the velocity per
  // unit circulation (clockwise positive) at each far-field face.
  const double alpha = flow_.alpha_deg * kPi / 180.0, m2 = flow_.mach * flow_.mach;
  const double beta = std::sqrt(std::max(1.0 - m2, 1e-6));
  double vx0, vy0;
  rotate(0.25 - xp, 0.0, vx0, vy0);
  for (int i = 0; i < ni; ++i) {
    const int f = nj * ni + i;
    double rx, ry;
    rotate(g.fj_x[f] - xp, g.fj_y[f], rx, ry);
    const double dx = rx - vx0, dy = ry - vy0, r = std::hypot(dx, dy), th = std::atan2(dy, dx);
    const double sa = std::sin(th - alpha);
    const double k = beta / (2.0 * kPi * r * (1.0 - m2 * sa * sa));
    L.vortex_x[i] = k * std::sin(th);
    L.vortex_y[i] = -k * std::cos(th);
  }
}

void EulerSolver::evaluate_fluxes(Level& Lv, const double* Ustate) {
  const OGrid& g = Lv.grid;
  const int ni = g.ni, nj = g.nj, sx = Lv.sx;
  const double gamma = flow_.gamma, gm1 = gamma - 1.0;
  const int order = Lv.order;
  const double efix = options_.entropy_fix;
  // The fine level only: the low-Mach dissipation on the first-order coarse levels made the
  // V cycle diverge (Euler and RANS, M 0.15; docs/rans.md), and the coarse levels only
  // accelerate the fine one (the converged state is the fine residual's zero). The wall and
  // far-field faces (ghost states) keep the standard Roe flux.
  const bool fine = &Lv == levels_[0].get();
  const bool low_mach = options_.low_mach_roe && fine;
  const bool limited = options_.limiter || !fine;
  double* W = Lv.W.data();
  auto widx = [sx](int i, int j) { return 4 * ((j + 2) * sx + (i + 2)); };
  const int row_tasks = (nj + kRowsPerTask - 1) / kRowsPerTask;

  // Primitives and periodic copies.
  pool_->run(row_tasks, [&](int task) {
    const int j0 = task * kRowsPerTask, j1 = std::min(nj, j0 + kRowsPerTask);
    for (int j = j0; j < j1; ++j) {
      const double* U = Ustate + 4 * j * ni;
      double* w = W + widx(0, j);
      for (int i = 0; i < ni; ++i, U += 4, w += 4) {
        const double rho = U[0], inv = 1.0 / rho, u = U[1] * inv, v = U[2] * inv;
        w[0] = rho;
        w[1] = u;
        w[2] = v;
        w[3] = gm1 * (U[3] - 0.5 * rho * (u * u + v * v));
      }
      for (int k = 0; k < 4; ++k) {
        W[widx(-1, j) + k] = W[widx(ni - 1, j) + k];
        W[widx(-2, j) + k] = W[widx(ni - 2, j) + k];
        W[widx(ni, j) + k] = W[widx(0, j) + k];
        W[widx(ni + 1, j) + k] = W[widx(1, j) + k];
      }
    }
  });

  // Boundary ghost layers.
  double uinf[4];
  freestream(uinf);
  const Prim inf{1.0, uinf[1], uinf[2], 1.0 / gamma};
  const double h_inf = 1.0 / gm1 + 0.5 * (uinf[1] * uinf[1] + uinf[2] * uinf[2]);
  const double gamma_v = options_.farfield_vortex && !options_.wall_is_farfield ? circulation_ : 0.0;
  for (int i = 0; i < ni; ++i) {
    const int ff = nj * ni + i;  // far-field face
    Prim outer = inf;
    if (gamma_v != 0.0) {  // vortex-corrected free stream: same total enthalpy and entropy
      outer.u += gamma_v * Lv.vortex_x[i];
      outer.v += gamma_v * Lv.vortex_y[i];
      const double a2 = gm1 * (h_inf - 0.5 * (outer.u * outer.u + outer.v * outer.v));
      outer.rho = std::pow(a2, 1.0 / gm1);
      outer.p = outer.rho * a2 / gamma;
    }
    const Prim b = farfield_state(load(W + widx(i, nj - 1)), outer, Lv.nxj[ff], Lv.nyj[ff], Lv.vgj[ff], gamma);
    store(W + widx(i, nj), b);
    store(W + widx(i, nj + 1), b);
    if (options_.wall_is_farfield) {
      const Prim w = farfield_state(load(W + widx(i, 0)), inf, -Lv.nxj[i], -Lv.nyj[i], -Lv.vgj[i], gamma);
      store(W + widx(i, -1), w);
      store(W + widx(i, -2), w);
    } else if (viscous_) {
      store(W + widx(i, -1), no_slip_wall_ghost(load(W + widx(i, 0)), Lv.wall_ux[i], Lv.wall_uy[i]));
      store(W + widx(i, -2), no_slip_wall_ghost(load(W + widx(i, 1)), Lv.wall_ux[i], Lv.wall_uy[i]));
    } else {
      store(W + widx(i, -1), slip_wall_ghost(load(W + widx(i, 0)), Lv.wall_nx[i], Lv.wall_ny[i], Lv.wall_vbn[i]));
      store(W + widx(i, -2), slip_wall_ghost(load(W + widx(i, 1)), Lv.wall_nx[i], Lv.wall_ny[i], Lv.wall_vbn[i]));
    }
  }

  // Face fluxes: i-faces of each row, and the j-faces below each row (plus the far field).
  pool_->run(row_tasks, [&](int task) {
    const int j0 = task * kRowsPerTask, j1 = std::min(nj, j0 + kRowsPerTask);
    Prim L, R;
    for (int j = j0; j < j1; ++j) {
      const double* w = W + widx(-2, j);  // cell i-2 for face i = 0
      for (int i = 0; i <= ni; ++i, w += 4) {
        const int f = j * (ni + 1) + i;
        reconstruct(w, w + 4, w + 8, w + 12, Lv.nxi[f], Lv.nyi[f], order, limited, L, R);
        const double len = g.fi_len[f];
        double* F = &Lv.Fi[4 * f];
        Lv.lam_i[f] = len * roe_flux(L, R, Lv.nxi[f], Lv.nyi[f], Lv.vgi[f], gamma, efix, F, low_mach);
        for (int k = 0; k < 4; ++k) F[k] *= len;
      }
      const int jlast = j == nj - 1 ? nj : j;
      const int stride = 4 * sx;
      for (int jf = j; jf <= jlast; ++jf) {
        const double* b = W + widx(0, jf);  // cell (i, jf), above the face
        for (int i = 0; i < ni; ++i, b += 4) {
          const int f = jf * ni + i;
          const bool interior = jf > 0 && jf < nj;
          reconstruct(b - 2 * stride, b - stride, b, b + stride, Lv.nxj[f], Lv.nyj[f], order, limited, L, R);
          const double len = g.fj_len[f];
          double* F = &Lv.Fj[4 * f];
          Lv.lam_j[f] = len * roe_flux(L, R, Lv.nxj[f], Lv.nyj[f], Lv.vgj[f], gamma, efix, F,
                                              low_mach && interior);
          for (int k = 0; k < 4; ++k) F[k] *= len;
        }
      }
    }
  });

  if (viscous_) viscous_fluxes(Lv);

  if (&Lv == levels_[0].get()) {  // the lift of this state sets the far-field vortex
    const double alpha = flow_.alpha_deg * kPi / 180.0;
    double lift = 0.0;
    for (int i = 0; i < ni; ++i) lift += Lv.Fj[4 * i + 1] * std::sin(alpha) - Lv.Fj[4 * i + 2] * std::cos(alpha);
    circulation_ = lift / flow_.mach;  // Gamma = V c C_L / 2 = L / V (rho = 1)
  }
}

// Residual of cell c from the face fluxes, plus the physical-time term and the FAS forcing.
#define AEROBLOCKS_CELL_RESIDUAL(Lv, c, i, j, U, tt, forcing, r)                                    \
  do {                                                                                               \
    const int fw_ = (j) * (ni + 1) + (i), fe_ = fw_ + 1, fs_ = (c), fn_ = (c) + ni;                  \
    for (int k = 0; k < 4; ++k)                                                                      \
      r[k] = Lv.Fi[4 * fe_ + k] - Lv.Fi[4 * fw_ + k] + Lv.Fj[4 * fn_ + k] - Lv.Fj[4 * fs_ + k];      \
    if (tt.dt > 0.0) {                                                                               \
      const double* u_ = U + 4 * (c);                                                                \
      const double* un_ = tt.Un + 4 * (c);                                                           \
      const double* um_ = tt.Unm1 + 4 * (c);                                                         \
      const double area_ = Lv.grid.area[c];                                                          \
      if (Lv.moving_volumes) { /* the deforming grid: each time level at its own area */          \
        const double an_ = Lv.area_n[c], am_ = Lv.area_nm1[c];                                       \
        if (tt.bdf2) {                                                                               \
          for (int k = 0; k < 4; ++k)                                                                \
            r[k] += (3.0 * area_ * u_[k] - 4.0 * an_ * un_[k] + am_ * um_[k]) / (2.0 * tt.dt);       \
        } else {                                                                                     \
          for (int k = 0; k < 4; ++k) r[k] += (area_ * u_[k] - an_ * un_[k]) / tt.dt;               \
        }                                                                                            \
      } else if (tt.bdf2) {                                                                          \
        const double f_ = area_ / (2.0 * tt.dt);                                                     \
        for (int k = 0; k < 4; ++k) r[k] += f_ * (3.0 * u_[k] - 4.0 * un_[k] + um_[k]);              \
      } else {                                                                                       \
        const double f_ = area_ / tt.dt;                                                             \
        for (int k = 0; k < 4; ++k) r[k] += f_ * (u_[k] - un_[k]);                                   \
      }                                                                                              \
    }                                                                                                \
    if (forcing)                                                                                     \
      for (int k = 0; k < 4; ++k) r[k] += forcing[4 * (c) + k];                                      \
  } while (0)

void EulerSolver::assemble_residual(const Level& Lv, const double* U, const TimeTerm& tt, const double* forcing,
                                    double* R) {
  const int ni = Lv.grid.ni, nj = Lv.grid.nj;
  const int row_tasks = (nj + kRowsPerTask - 1) / kRowsPerTask;
  pool_->run(row_tasks, [&](int task) {
    const int j0 = task * kRowsPerTask, j1 = std::min(nj, j0 + kRowsPerTask);
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < ni; ++i) {
        const int c = j * ni + i;
        double* r = R + 4 * c;
        AEROBLOCKS_CELL_RESIDUAL(Lv, c, i, j, U, tt, forcing, r);
      }
  });
}

double EulerSolver::implicit_iteration(Level& Lv, double* Ustate, const TimeTerm& tt, const double* forcing,
                                       double cfl) {
  const OGrid& g = Lv.grid;
  const int ni = g.ni, nj = g.nj, sx = Lv.sx;
  const double gamma = flow_.gamma, gm1 = gamma - 1.0;
  const double omega = options_.lusgs_omega;
  const int chunks = Lv.chunks;
  const double* W = Lv.W.data();
  double* dU = Lv.dU.data();
  auto widx = [sx](int i, int j) { return 4 * ((j + 2) * sx + (i + 2)); };
  const double time_diag = tt.dt > 0.0 ? (tt.bdf2 ? 1.5 : 1.0) / tt.dt : 0.0;

  pool_->run(chunks, [&](int chunk) {
    const int i0 = chunk * ni / chunks, i1 = (chunk + 1) * ni / chunks;
    double norm = 0.0;
    // Residual, diagonal, right-hand side -R.
    for (int j = 0; j < nj; ++j)
      for (int i = i0; i < i1; ++i) {
        const int c = j * ni + i;
        const int fw = j * (ni + 1) + i, fe = fw + 1, fs = c, fn = c + ni;
        double r[4];
        AEROBLOCKS_CELL_RESIDUAL(Lv, c, i, j, Ustate, tt, forcing, r);
        norm += r[0] * r[0];
        Lv.diag[c] = 0.5 * (Lv.lam_i[fw] + Lv.lam_i[fe] + Lv.lam_j[fs] + Lv.lam_j[fn]) * (1.0 / cfl + omega) +
                     time_diag * g.area[c];
        for (int k = 0; k < 4; ++k) dU[4 * c + k] = -r[k];
      }
    // Forward sweep: (D + L) dU* = -R, neighbours outside the strip taken as dU = 0.
    double jd[4];
    for (int j = 0; j < nj; ++j)
      for (int i = i0; i < i1; ++i) {
        const int c = j * ni + i;
        double* d = dU + 4 * c;
        if (i > i0) {  // west neighbour across face (j, i), normal pointing into c
          const int f = j * (ni + 1) + i, nb = c - 1;
          flux_jacobian_product(load(W + widx(i - 1, j)), dU + 4 * nb, Lv.nxi[f], Lv.nyi[f], Lv.vgi[f], gamma, jd);
          const double len = g.fi_len[f], lam = omega * Lv.lam_i[f];
          for (int k = 0; k < 4; ++k) d[k] += 0.5 * (jd[k] * len + lam * dU[4 * nb + k]);
        }
        if (j > 0) {  // south neighbour across face (j, i)
          const int f = c, nb = c - ni;
          flux_jacobian_product(load(W + widx(i, j - 1)), dU + 4 * nb, Lv.nxj[f], Lv.nyj[f], Lv.vgj[f], gamma, jd);
          const double len = g.fj_len[f], lam = omega * Lv.lam_j[f];
          for (int k = 0; k < 4; ++k) d[k] += 0.5 * (jd[k] * len + lam * dU[4 * nb + k]);
        }
        const double inv = 1.0 / Lv.diag[c];
        for (int k = 0; k < 4; ++k) d[k] *= inv;
      }
    // Backward sweep: (D + U) dU = D dU*.
    for (int j = nj - 1; j >= 0; --j)
      for (int i = i1 - 1; i >= i0; --i) {
        const int c = j * ni + i;
        double* d = dU + 4 * c;
        double acc[4] = {0.0, 0.0, 0.0, 0.0};
        if (i + 1 < i1) {  // east neighbour across face (j, i+1), normal pointing out of c
          const int f = j * (ni + 1) + i + 1, nb = c + 1;
          flux_jacobian_product(load(W + widx(i + 1, j)), dU + 4 * nb, Lv.nxi[f], Lv.nyi[f], Lv.vgi[f], gamma, jd);
          const double len = g.fi_len[f], lam = omega * Lv.lam_i[f];
          for (int k = 0; k < 4; ++k) acc[k] += 0.5 * (jd[k] * len - lam * dU[4 * nb + k]);
        }
        if (j + 1 < nj) {  // north neighbour across face (j+1, i)
          const int f = c + ni, nb = c + ni;
          flux_jacobian_product(load(W + widx(i, j + 1)), dU + 4 * nb, Lv.nxj[f], Lv.nyj[f], Lv.vgj[f], gamma, jd);
          const double len = g.fj_len[f], lam = omega * Lv.lam_j[f];
          for (int k = 0; k < 4; ++k) acc[k] += 0.5 * (jd[k] * len - lam * dU[4 * nb + k]);
        }
        const double inv = 1.0 / Lv.diag[c];
        for (int k = 0; k < 4; ++k) d[k] -= acc[k] * inv;
      }
    // Update, with the step shortened where it would make density or pressure non-positive.
    for (int j = 0; j < nj; ++j)
      for (int i = i0; i < i1; ++i) {
        const int c = j * ni + i;
        double* U = Ustate + 4 * c;
        const double* d = dU + 4 * c;
        double scale = 1.0;
        for (int attempt = 0; attempt < 4; ++attempt) {
          const double rho = U[0] + scale * d[0];
          const double mx = U[1] + scale * d[1], my = U[2] + scale * d[2], e = U[3] + scale * d[3];
          const double p = gm1 * (e - 0.5 * (mx * mx + my * my) / rho);
          if (rho > 0.05 * U[0] && p > 0.0) break;
          scale *= 0.3;
        }
        for (int k = 0; k < 4; ++k) U[k] += scale * d[k];
      }
    Lv.chunk_norm[chunk] = norm;
  });
  double total = 0.0;
  for (int k = 0; k < chunks; ++k) total += Lv.chunk_norm[k];
  return std::sqrt(total);
}

void EulerSolver::restrict_average(const Level& fine, const double* Uf, Level& coarse, double* Uc) const {
  const int nic = coarse.grid.ni, njc = coarse.grid.nj, nif = fine.grid.ni;
  for (int J = 0; J < njc; ++J)
    for (int I = 0; I < nic; ++I) {
      double sum[4] = {0.0, 0.0, 0.0, 0.0}, area = 0.0;
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          const int cf = (2 * J + dj) * nif + 2 * I + di;
          const double a = fine.grid.area[cf];
          area += a;
          for (int k = 0; k < 4; ++k) sum[k] += a * Uf[4 * cf + k];
        }
      for (int k = 0; k < 4; ++k) Uc[4 * (J * nic + I) + k] = sum[k] / area;
    }
}

void EulerSolver::restrict_history(const FlowState& s) {
  for (std::size_t l = 1; l < levels_.size(); ++l) {
    const Level& F = *levels_[l - 1];
    Level& C = *levels_[l];
    restrict_average(F, l == 1 ? s.Un.data() : F.Un.data(), C, C.Un.data());
    restrict_average(F, l == 1 ? s.Unm1.data() : F.Unm1.data(), C, C.Unm1.data());
  }
}

double EulerSolver::cycle(int l, double* U, const TimeTerm& tt, const double* forcing, double cfl) {
  Level& F = *levels_[l];
  evaluate_fluxes(F, U);
  const double norm = implicit_iteration(F, U, tt, forcing, cfl);
  // SA loosely coupled: one scalar sweep with the velocities the mean flow just used.
  if (l == 0 && turbulent_) sa_worst_ = turbulence_iteration(nut_, tt, cfl);
  if (l + 1 == static_cast<int>(levels_.size())) {
    if (l > 0) {  // a second smoothing on the coarsest level
      evaluate_fluxes(F, U);
      implicit_iteration(F, U, tt, forcing, cfl);
    }
    return norm;
  }
  Level& C = *levels_[l + 1];
  // FAS: the coarse problem R_c(U_c) + P = 0 with P = I R_f(U_f) - R_c(I U_f).
  evaluate_fluxes(F, U);
  assemble_residual(F, U, tt, forcing, F.R.data());
  restrict_average(F, U, C, C.U.data());
  C.U0 = C.U;
  if (viscous_) {  // coarse levels: mu_t frozen at the area average of the fine value
    const int nic = C.grid.ni, njc = C.grid.nj, nif = F.grid.ni;
    for (int J = 0; J < njc; ++J)
      for (int I = 0; I < nic; ++I) {
        double sum = 0.0, area = 0.0;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di) {
            const int cf = (2 * J + dj) * nif + 2 * I + di;
            sum += F.grid.area[cf] * F.mut[cf];
            area += F.grid.area[cf];
          }
        C.mut[J * nic + I] = sum / area;
      }
  }
  const TimeTerm ttc{tt.dt, tt.bdf2, C.Un.data(), C.Unm1.data()};
  evaluate_fluxes(C, C.U.data());
  assemble_residual(C, C.U.data(), ttc, nullptr, C.R.data());
  const int nic = C.grid.ni, njc = C.grid.nj, nif = F.grid.ni;
  for (int J = 0; J < njc; ++J)
    for (int I = 0; I < nic; ++I) {
      const int cc = J * nic + I;
      for (int k = 0; k < 4; ++k) {
        double sum = 0.0;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di) sum += F.R[4 * ((2 * J + dj) * nif + 2 * I + di) + k];
        C.forcing[4 * cc + k] = sum - C.R[4 * cc + k];
      }
    }
  for (int rep = 0; rep < std::max(1, options_.multigrid_cycle); ++rep) cycle(l + 1, C.U.data(), ttc, C.forcing.data(), cfl);
  // Prolongation: inject the coarse correction, shortened where it would break positivity.
  const double gm1 = flow_.gamma - 1.0;
  for (int J = 0; J < njc; ++J)
    for (int I = 0; I < nic; ++I) {
      const int cc = J * nic + I;
      double d0[4], d[4];
      for (int k = 0; k < 4; ++k) d0[k] = d[k] = C.U[4 * cc + k] - C.U0[4 * cc + k];
      for (int dj = 0; dj < 2; ++dj) {
        if (viscous_) {
          // Linear in j (the wall-normal, stretched direction): an injected correction would
          // shear the first fine row against the no-slip wall. Below the first coarse row the
          // momentum correction is mirrored (it vanishes on the wall), the rest extrapolated.
          const int Jn = dj == 0 ? J - 1 : J + 1;
          for (int k = 0; k < 4; ++k) {
            double dn = d0[k];
            if (Jn >= 0 && Jn < njc) dn = C.U[4 * (Jn * nic + I) + k] - C.U0[4 * (Jn * nic + I) + k];
            else if (Jn < 0 && (k == 1 || k == 2) && !options_.wall_is_farfield) dn = -d0[k];
            d[k] = 0.75 * d0[k] + 0.25 * dn;
          }
        }
        for (int di = 0; di < 2; ++di) {
          double* u = U + 4 * ((2 * J + dj) * nif + 2 * I + di);
          double scale = 1.0;
          for (int attempt = 0; attempt < 4; ++attempt) {
            const double rho = u[0] + scale * d[0];
            const double mx = u[1] + scale * d[1], my = u[2] + scale * d[2], e = u[3] + scale * d[3];
            if (rho > 0.05 * u[0] && gm1 * (e - 0.5 * (mx * mx + my * my) / rho) > 0.0) break;
            scale *= 0.3;
          }
          for (int k = 0; k < 4; ++k) u[k] += scale * d[k];
        }
      }
    }
  return norm;
}

void EulerSolver::compute_coefficients(FlowState& s) const {
  const Level& L0 = *levels_[0];
  const OGrid& g = L0.grid;  // the deformed grid with a moved-surface flap
  const int ni = g.ni;
  const Motion& m = s.motion;
  const double q = 0.5 * flow_.mach * flow_.mach;  // rho_inf = 1
  const double a = flow_.alpha_deg * kPi / 180.0;
  const double c = std::cos(m.theta), sn = std::sin(m.theta);
  const double xp = options_.x_pivot;
  auto inertial = [&](double xb, double yb, double& X, double& Y) {
    X = xp + c * (xb - xp) + sn * yb;
    Y = -m.h - sn * (xb - xp) + c * yb;
  };
  double xm, ym, xh, yh, xpv, ypv;
  inertial(options_.x_moment, 0.0, xm, ym);
  inertial(options_.x_hinge, 0.0, xh, yh);
  inertial(xp, 0.0, xpv, ypv);
  double fx = 0.0, fy = 0.0, mz = 0.0, mz_pivot = 0.0, mz_hinge = 0.0, fvx = 0.0, fvy = 0.0;
  for (int i = 0; i < ni; ++i) {
    const double* F = &L0.Fj[4 * i];  // wall face flux, from the body into the fluid
    const double bx = -F[1], by = -F[2];  // force on the body
    fx += bx;
    fy += by;
    const double X = L0.wall_x[i], Y = L0.wall_y[i];
    mz += (X - xm) * by - (Y - ym) * bx;
    mz_pivot += (X - xpv) * by - (Y - ypv) * bx;
    if (L0.on_flap[i]) mz_hinge += (X - xh) * by - (Y - yh) * bx;
    double px = F[1], py = F[2];  // the inviscid (pressure) part of the wall flux
    if (viscous_) {
      const double* fv = &L0.wall_fv[2 * i];  // viscous force on the body (included in bx, by)
      fvx += fv[0];
      fvy += fv[1];
      px += fv[0];
      py += fv[1];
      // Skin friction along the direction of i, and y+ of the first cell centre.
      const double len = g.fj_len[i];
      const double tbx = (g.node_xi(i + 1, 0) - g.node_xi(i, 0)) / len;
      const double tby = (g.node_yi(i + 1, 0) - g.node_yi(i, 0)) / len;
      const double tx = c * tbx + sn * tby, ty = -sn * tbx + c * tby;
      const double tau_t = (fv[0] * tx + fv[1] * ty) / len;
      const double tau = std::hypot(fv[0], fv[1]) / len;
      const double* w = &L0.W[4 * (2 * L0.sx + i + 2)];  // cell (i, 0)
      const double mu = mu_inf_ * sutherland_ratio(flow_.gamma * w[3] / w[0], flow_.temperature);
      s.wall_cf[i] = tau_t / q;
      s.wall_yplus[i] = std::sqrt(w[0] * tau) * wall_distance_[i] / mu;
    }
    s.wall_p[i] = (px * L0.nxj[i] + py * L0.nyj[i]) / g.fj_len[i];
  }
  Coefficients& k = s.coef;
  k.fx = fx / q;
  k.fy = fy / q;
  k.cd = (fx * std::cos(a) + fy * std::sin(a)) / q;
  k.cd_friction = (fvx * std::cos(a) + fvy * std::sin(a)) / q;
  k.cd_pressure = k.cd - k.cd_friction;  // Euler: the inviscid wall flux is all pressure
  k.cl = (-fx * std::sin(a) + fy * std::cos(a)) / q;
  k.cm = -mz / q;  // nose up is clockwise
  k.cm_pivot = -mz_pivot / q;
  k.ch = -mz_hinge / q;
}

SteadyResult EulerSolver::solve_steady(const SteadyOptions& opts, const Motion& m) {
  FlowState& s = *cur_;
  s.motion = m;
  set_motion(m);
  circulation_ = s.circulation;
  nut_ = s.N.data();
  SteadyResult result;
  double norm0 = 0.0, peak = 0.0;
  for (int it = 0; it < opts.max_iterations; ++it) {
    const double cfl = std::min(options_.cfl_max, options_.cfl_start * std::pow(options_.cfl_growth, it));
    const double norm = cycle(0, s.U.data(), TimeTerm{}, nullptr, cfl);
    if (!std::isfinite(norm))
      throw std::runtime_error("steady solve diverged (residual not finite) at iteration " + std::to_string(it) +
                               (viscous_ ? ": lower the CFL (cfl_start, cfl_max) or refine the grid" : ""));
    check_turbulence("steady solve", it);
    if (it == 0) norm0 = norm > 0.0 ? norm : 1.0;
    result.iterations = it + 1;
    result.residual_drop = norm / norm0;
    peak = std::max(peak, norm);
    result.peak_drop = peak > 0.0 ? norm / peak : 1.0;
    if (opts.progress && opts.progress_every > 0 && it % opts.progress_every == 0) {
      compute_coefficients(s);
      opts.progress(it, result.residual_drop, s.coef.cl);
    }
    if (result.residual_drop < opts.residual_drop || norm == 0.0) {
      result.converged = true;
      break;
    }
  }
  evaluate_fluxes(*levels_[0], s.U.data());
  compute_coefficients(s);
  s.circulation = circulation_;
  s.Un = s.U;
  s.Unm1 = s.U;
  s.Nn = s.N;
  s.Nnm1 = s.N;
  s.dt_prev = 0.0;
  s.delta_nm1 = m.delta;
  return result;
}

StepResult EulerSolver::run_dual_time(FlowState& next, double dt, const Motion& m, const StepOptions& opts) {
  if (!(dt > 0.0)) throw std::invalid_argument("time step must be positive");
  const FlowState& cur = *cur_;
  const bool bdf2 = cur.dt_prev == 0.0 || std::abs(cur.dt_prev - dt) <= 1e-9 * dt;
  std::copy(cur.Un.begin(), cur.Un.end(), next.Unm1.begin());
  std::copy(cur.U.begin(), cur.U.end(), next.Un.begin());
  std::copy(cur.U.begin(), cur.U.end(), next.U.begin());
  std::copy(cur.Nn.begin(), cur.Nn.end(), next.Nnm1.begin());
  std::copy(cur.N.begin(), cur.N.end(), next.Nn.begin());
  std::copy(cur.N.begin(), cur.N.end(), next.N.begin());
  nut_ = next.N.data();
  next.motion = m;
  next.t = cur.t + dt;
  next.delta_nm1 = cur.motion.delta;
  const FlapStep step{dt, bdf2, cur.motion.delta, cur.delta_nm1};
  set_motion(m, moved_flap_ ? &step : nullptr);
  circulation_ = cur.circulation;  // the next state is a function of the current one only
  restrict_history(next);
  const TimeTerm tt{dt, bdf2, next.Un.data(), next.Unm1.data(), next.Nn.data(), next.Nnm1.data()};
  StepResult result;
  double norm0 = 0.0;
  for (int it = 0; it < opts.max_subiterations; ++it) {
    const double norm = cycle(0, next.U.data(), tt, nullptr, opts.cfl);
    if (!std::isfinite(norm))
      throw std::runtime_error("unsteady step diverged at t = " + std::to_string(next.t) +
                               (viscous_ ? ": lower the step or the CFL, or refine the grid" : ""));
    check_turbulence("unsteady step", it);
    if (it == 0) norm0 = norm > 0.0 ? norm : 1.0;
    result.subiterations = it + 1;
    result.residual_drop = norm / norm0;
    if (result.residual_drop < opts.subiteration_drop || norm == 0.0) break;
  }
  evaluate_fluxes(*levels_[0], next.U.data());
  compute_coefficients(next);
  next.circulation = circulation_;
  next.dt_prev = dt;
  return result;
}

StepResult EulerSolver::advance_into_next(double dt, const Motion& m, const StepOptions& opts) {
  return run_dual_time(*next_, dt, m, opts);
}

void EulerSolver::commit_next() { std::swap(cur_, next_); }

namespace {
// Element-wise copies between states of one grid: equal sizes, so nothing is allocated.
template <typename State>
void copy_state(const State& from, State& to) {
  std::copy(from.U.begin(), from.U.end(), to.U.begin());
  std::copy(from.Un.begin(), from.Un.end(), to.Un.begin());
  std::copy(from.Unm1.begin(), from.Unm1.end(), to.Unm1.begin());
  std::copy(from.wall_p.begin(), from.wall_p.end(), to.wall_p.begin());
  std::copy(from.N.begin(), from.N.end(), to.N.begin());
  std::copy(from.Nn.begin(), from.Nn.end(), to.Nn.begin());
  std::copy(from.Nnm1.begin(), from.Nnm1.end(), to.Nnm1.begin());
  std::copy(from.wall_cf.begin(), from.wall_cf.end(), to.wall_cf.begin());
  std::copy(from.wall_yplus.begin(), from.wall_yplus.end(), to.wall_yplus.begin());
  to.motion = from.motion;
  to.coef = from.coef;
  to.t = from.t;
  to.dt_prev = from.dt_prev;
  to.delta_nm1 = from.delta_nm1;
  to.circulation = from.circulation;
}
}  // namespace

void EulerSolver::prepare_checkpoint() {
  if (!checkpoint_) checkpoint_ = std::make_unique<FlowState>(*cur_);
}

void EulerSolver::save_checkpoint() {
  if (!checkpoint_) throw std::logic_error("EulerSolver::save_checkpoint before prepare_checkpoint");
  copy_state(*cur_, *checkpoint_);
}

void EulerSolver::restore_checkpoint() {
  if (!checkpoint_) throw std::logic_error("EulerSolver::restore_checkpoint before prepare_checkpoint");
  copy_state(*checkpoint_, *cur_);
}

StepResult EulerSolver::advance(double dt, const Motion& m, const StepOptions& opts) {
  const StepResult r = run_dual_time(*next_, dt, m, opts);
  commit_next();
  return r;
}

double EulerSolver::steady_cycle(double cfl) {
  nut_ = cur_->N.data();
  return cycle(0, cur_->U.data(), TimeTerm{}, nullptr, cfl);
}

double EulerSolver::residual_norm() {
  set_motion(cur_->motion);
  circulation_ = cur_->circulation;
  nut_ = cur_->N.data();
  const Level& L0 = *levels_[0];
  evaluate_fluxes(*levels_[0], cur_->U.data());
  const int ni = grid_.ni, nj = grid_.nj;
  double total = 0.0;
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const int c = j * ni + i, fw = j * (ni + 1) + i;
      const double r = L0.Fi[4 * (fw + 1)] - L0.Fi[4 * fw] + L0.Fj[4 * (c + ni)] - L0.Fj[4 * c];
      total += r * r;
    }
  return std::sqrt(total);
}

double EulerSolver::max_deviation_from_freestream() const {
  double u4[4];
  freestream(u4);
  double dev = 0.0;
  for (int c = 0; c < num_cells(); ++c)
    for (int k = 0; k < 4; ++k) dev = std::max(dev, std::abs(cur_->U[4 * c + k] - u4[k]));
  return dev;
}

void EulerSolver::current_nodes(std::vector<double>& x, std::vector<double>& y) const {
  x = grid_.node_x;
  y = grid_.node_y;
  if (moved_flap_) levels_[0]->deform->nodes(cur_->motion.delta, x.data(), y.data());
}

std::vector<SurfacePoint> EulerSolver::surface_cp() const {
  const double q = 0.5 * flow_.mach * flow_.mach, pinf = 1.0 / flow_.gamma;
  std::vector<double> x, y;
  current_nodes(x, y);
  std::vector<SurfacePoint> pts(grid_.ni);
  for (int i = 0; i < grid_.ni; ++i) {
    pts[i] = {0.5 * (x[i] + x[i + 1]), 0.5 * (y[i] + y[i + 1]), (cur_->wall_p[i] - pinf) / q};
    if (viscous_) {
      pts[i].cf = cur_->wall_cf[i];
      pts[i].yplus = cur_->wall_yplus[i];
    }
  }
  return pts;
}

void EulerSolver::write_cp_csv(const std::filesystem::path& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot write the C_p file");
  // The same columns for every model (Cf and yplus are 0 for Euler), the original three first.
  out << "x_over_c,y_over_c,Cp,Cf,yplus\n";
  out.precision(8);
  for (const auto& p : surface_cp()) out << p.x << ',' << p.y << ',' << p.cp << ',' << p.cf << ',' << p.yplus << '\n';
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

void EulerSolver::write_vtk(const std::filesystem::path& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot write the VTK file");
  const int ni = grid_.ni, nj = grid_.nj;
  const Motion& m = cur_->motion;
  const double c = std::cos(m.theta), s = std::sin(m.theta), xp = options_.x_pivot;
  std::vector<double> nx, ny;
  current_nodes(nx, ny);
  out << "# vtk DataFile Version 3.0\naeroblocks Euler solution t = " << cur_->t
      << "\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS " << ni + 1 << ' ' << nj + 1 << " 1\nPOINTS "
      << (ni + 1) * (nj + 1) << " double\n";
  out.precision(10);
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i <= ni; ++i) {
      const double xb = nx[j * (ni + 1) + i] - xp, yb = ny[j * (ni + 1) + i];
      out << xp + c * xb + s * yb << ' ' << -m.h - s * xb + c * yb << " 0\n";
    }
  const double gm1 = flow_.gamma - 1.0, q = 0.5 * flow_.mach * flow_.mach;
  std::vector<double> rho(ni * nj), u(ni * nj), v(ni * nj), p(ni * nj);
  for (int k = 0; k < ni * nj; ++k) {
    const double* U = &cur_->U[4 * k];
    rho[k] = U[0];
    u[k] = U[1] / U[0];
    v[k] = U[2] / U[0];
    p[k] = gm1 * (U[3] - 0.5 * U[0] * (u[k] * u[k] + v[k] * v[k]));
  }
  out << "CELL_DATA " << ni * nj << "\nSCALARS density double 1\nLOOKUP_TABLE default\n";
  for (double x : rho) out << x << '\n';
  out << "SCALARS pressure double 1\nLOOKUP_TABLE default\n";
  for (double x : p) out << x << '\n';
  out << "SCALARS Cp double 1\nLOOKUP_TABLE default\n";
  for (double x : p) out << (x - 1.0 / flow_.gamma) / q << '\n';
  out << "SCALARS mach double 1\nLOOKUP_TABLE default\n";
  for (int k = 0; k < ni * nj; ++k)
    out << std::sqrt((u[k] * u[k] + v[k] * v[k]) * rho[k] / (flow_.gamma * p[k])) << '\n';
  out << "VECTORS velocity double\n";
  for (int k = 0; k < ni * nj; ++k) out << u[k] << ' ' << v[k] << " 0\n";
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}


// ---- Viscous terms (laminar and rans-sa; docs/rans.md) ----

void EulerSolver::make_viscous_geometry(Level& L) {
  const OGrid& g = L.grid;
  const int ni = g.ni, nj = g.nj, n = g.num_cells(), sx = L.sx;
  auto e = [sx](int i, int j) { return (j + 2) * sx + (i + 2); };
  L.pos.assign(2 * sx * (nj + 4), 0.0);
  for (int j = -1; j <= nj; ++j)
    for (int i = 0; i < ni; ++i) {
      double x, y;
      if (j == -1 || j == nj) {
        // Ghost centre: the interior centre mirrored about the boundary face's line, so the
        // centre-to-ghost vector is normal to the wall (a point reflection through the face
        // midpoint tilts it on flat cells: a centroid 5e-6 off the midpoint of a 2e-6 high cell).
        const int jc = j < 0 ? 0 : nj - 1, f = (j < 0 ? 0 : nj) * ni + i;
        const double xc = g.cell_x[jc * ni + i], yc = g.cell_y[jc * ni + i];
        const double dn = (xc - g.fj_x[f]) * g.fj_nx[f] + (yc - g.fj_y[f]) * g.fj_ny[f];
        x = xc - 2.0 * dn * g.fj_nx[f];
        y = yc - 2.0 * dn * g.fj_ny[f];
      } else {
        x = g.cell_x[j * ni + i];
        y = g.cell_y[j * ni + i];
      }
      L.pos[2 * e(i, j)] = x;
      L.pos[2 * e(i, j) + 1] = y;
    }
  for (int j = -1; j <= nj; ++j)  // periodic copies hold the same physical centres
    for (int k = 0; k < 2; ++k) {
      L.pos[2 * e(-1, j) + k] = L.pos[2 * e(ni - 1, j) + k];
      L.pos[2 * e(-2, j) + k] = L.pos[2 * e(ni - 2, j) + k];
      L.pos[2 * e(ni, j) + k] = L.pos[2 * e(0, j) + k];
      L.pos[2 * e(ni + 1, j) + k] = L.pos[2 * e(1, j) + k];
    }
  // Least squares weighted by 1 / distance^2 over the four face neighbours: exact for a
  // linear field, and on stretched cells close to central differences in each direction.
  L.gw.assign(8 * n, 0.0);
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const int nb[4] = {e(i - 1, j), e(i + 1, j), e(i, j - 1), e(i, j + 1)};
      const double xc = L.pos[2 * e(i, j)], yc = L.pos[2 * e(i, j) + 1];
      double dx[4], dy[4], w[4], a = 0.0, b = 0.0, c = 0.0;
      for (int k = 0; k < 4; ++k) {
        dx[k] = L.pos[2 * nb[k]] - xc;
        dy[k] = L.pos[2 * nb[k] + 1] - yc;
        w[k] = 1.0 / (dx[k] * dx[k] + dy[k] * dy[k]);
        a += w[k] * dx[k] * dx[k];
        b += w[k] * dx[k] * dy[k];
        c += w[k] * dy[k] * dy[k];
      }
      const double det = a * c - b * b;
      double* gw = &L.gw[8 * (j * ni + i)];
      for (int k = 0; k < 4; ++k) {
        gw[2 * k] = w[k] * (c * dx[k] - b * dy[k]) / det;
        gw[2 * k + 1] = w[k] * (a * dy[k] - b * dx[k]) / det;
      }
    }
  // Face vectors between the centres on either side (ghost centres at the boundaries).
  // Also the offset of the face midpoint from the centres' midpoint (face values are the
  // centres' mean plus the mean gradient times it: exact for a linear field on skewed cells).
  auto face_geo = [&](int el, int er, double nx, double ny, double xf, double yf, double* geo) {
    const double dx = L.pos[2 * er] - L.pos[2 * el], dy = L.pos[2 * er + 1] - L.pos[2 * el + 1];
    const double d = std::hypot(dx, dy);
    geo[0] = dx / d;
    geo[1] = dy / d;
    geo[2] = 1.0 / d;
    geo[3] = std::abs(dx * nx + dy * ny);
    geo[4] = xf - 0.5 * (L.pos[2 * er] + L.pos[2 * el]);
    geo[5] = yf - 0.5 * (L.pos[2 * er + 1] + L.pos[2 * el + 1]);
  };
  L.geo_i.assign(kFaceGeo * (ni + 1) * nj, 0.0);
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i <= ni; ++i) {
      const int f = j * (ni + 1) + i;
      face_geo(e(i - 1, j), e(i, j), g.fi_nx[f], g.fi_ny[f], g.fi_x[f], g.fi_y[f], &L.geo_i[kFaceGeo * f]);
    }
  L.geo_j.assign(kFaceGeo * ni * (nj + 1), 0.0);
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const int f = j * ni + i;
      face_geo(e(i, j - 1), e(i, j), g.fj_nx[f], g.fj_ny[f], g.fj_x[f], g.fj_y[f], &L.geo_j[kFaceGeo * f]);
    }
  L.G.assign(6 * n, 0.0);
  L.mut.assign(n, 0.0);
  L.wall_fv.assign(2 * ni, 0.0);
  L.wall_ux.assign(ni, 0.0);
  L.wall_uy.assign(ni, 0.0);
}

void EulerSolver::compute_wall_distance() {
  // Exact distance to the polygonal wall (the j = 0 node line), in the body frame, where the
  // rigidly moving grid is fixed (deformed with a moved-surface flap: recomputed with it).
  // The wall's segments are searched in groups of kWallGroup behind bounding boxes: a group
  // whose box is farther than the nearest segment found so far cannot hold the nearest, so the
  // minimum (and every bit of it) is the full search's at a fraction of its cost.
  const OGrid& g = levels_[0]->grid;
  const int ni = g.ni, n = g.num_cells();
  wall_distance_.resize(n);
  const int groups = (ni + kWallGroup - 1) / kWallGroup;
  wall_boxes_.resize(4 * groups);
  for (int q = 0; q < groups; ++q) {
    double* box = &wall_boxes_[4 * q];  // x min, x max, y min, y max
    box[0] = box[2] = 1e300;
    box[1] = box[3] = -1e300;
    for (int k = q * kWallGroup; k <= std::min(ni, (q + 1) * kWallGroup); ++k) {
      box[0] = std::min(box[0], g.node_xi(k, 0)), box[1] = std::max(box[1], g.node_xi(k, 0));
      box[2] = std::min(box[2], g.node_yi(k, 0)), box[3] = std::max(box[3], g.node_yi(k, 0));
    }
  }
  auto group_min = [&](int q, double px, double py, double best) {
    for (int k = q * kWallGroup; k < std::min(ni, (q + 1) * kWallGroup); ++k) {
      const double ax = g.node_xi(k, 0), ay = g.node_yi(k, 0);
      const double bx = g.node_xi(k + 1, 0) - ax, by = g.node_yi(k + 1, 0) - ay;
      const double t = std::clamp(((px - ax) * bx + (py - ay) * by) / (bx * bx + by * by), 0.0, 1.0);
      const double dx = px - ax - t * bx, dy = py - ay - t * by;
      best = std::min(best, dx * dx + dy * dy);
    }
    return best;
  };
  auto box_bound = [&](int q, double px, double py) {  // squared distance to the box
    const double* box = &wall_boxes_[4 * q];
    const double dx = std::max({box[0] - px, 0.0, px - box[1]}), dy = std::max({box[2] - py, 0.0, py - box[3]});
    return dx * dx + dy * dy;
  };
  const int row_tasks = (g.nj + kRowsPerTask - 1) / kRowsPerTask;
  pool_->run(row_tasks, [&](int task) {
    const int j0 = task * kRowsPerTask, j1 = std::min(g.nj, j0 + kRowsPerTask);
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < ni; ++i) {
        const double px = g.cell_x[j * ni + i], py = g.cell_y[j * ni + i];
        // The column's own wall face is nearly always nearest: its group first.
        const int first = i / kWallGroup;
        double best = group_min(first, px, py, 1e300);
        for (int q = 0; q < groups; ++q)
          if (q != first && box_bound(q, px, py) < best) best = group_min(q, px, py, best);
        wall_distance_[j * ni + i] = std::sqrt(best);
      }
  });
}

void EulerSolver::viscous_fluxes(Level& Lv) {
  const OGrid& g = Lv.grid;
  const int ni = g.ni, nj = g.nj, sx = Lv.sx;
  const double gamma = flow_.gamma, pr = flow_.prandtl, prt = flow_.prandtl_turbulent, t_inf = flow_.temperature;
  const double lam_scale = 2.0 / options_.lusgs_omega;  // the LU-SGS operator uses omega lam / 2
  const double* W = Lv.W.data();
  auto e = [sx](int i, int j) { return (j + 2) * sx + (i + 2); };
  const int row_tasks = (nj + kRowsPerTask - 1) / kRowsPerTask;
  const bool fine_sa = turbulent_ && &Lv == levels_[0].get();
  const bool fine = &Lv == levels_[0].get();
  const double c = Lv.cos_t, s = Lv.sin_t;

  // Cell gradients of u, v and theta (body-frame least squares, rotated to inertial axes);
  // on the fine level also nu and mu_t.
  pool_->run(row_tasks, [&](int task) {
    const int j0 = task * kRowsPerTask, j1 = std::min(nj, j0 + kRowsPerTask);
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < ni; ++i) {
        const int cc = j * ni + i;
        const double* wc = W + 4 * e(i, j);
        const double th = wc[3] / wc[0];
        const int nb[4] = {e(i - 1, j), e(i + 1, j), e(i, j - 1), e(i, j + 1)};
        const double* gw = &Lv.gw[8 * cc];
        double gb[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        for (int k = 0; k < 4; ++k) {
          const double* wn = W + 4 * nb[k];
          const double d[3] = {wn[1] - wc[1], wn[2] - wc[2], wn[3] / wn[0] - th};
          for (int q = 0; q < 3; ++q) {
            gb[2 * q] += gw[2 * k] * d[q];
            gb[2 * q + 1] += gw[2 * k + 1] * d[q];
          }
        }
        double* G = &Lv.G[6 * cc];
        for (int q = 0; q < 3; ++q) {
          G[2 * q] = c * gb[2 * q] + s * gb[2 * q + 1];
          G[2 * q + 1] = -s * gb[2 * q] + c * gb[2 * q + 1];
        }
        if (fine) {
          const double nu = mu_inf_ * sutherland_ratio(gamma * th, t_inf) / wc[0];
          nu_lam_[cc] = nu;
          if (fine_sa) Lv.mut[cc] = sa::eddy_viscosity(wc[0], nut_[cc], nu);
        }
      }
  });

  // One face: the corrected gradients, the flux subtracted from F (times length), the
  // viscous spectral radius added to lam. Returns the flux's momentum part through fv.
  auto face = [&](const double* wl, const double* wr, const double* gl, const double* gr, double mut,
                  const double* geo, double nx, double ny, double len, bool adiabatic_wall, double* F, double& lam,
                  double* fv_momentum) {
    const double tx = c * geo[0] + s * geo[1], ty = -s * geo[0] + c * geo[1];
    const double ox = c * geo[4] + s * geo[5], oy = -s * geo[4] + c * geo[5];
    // The shift is bounded by the jump plus a quarter of the values and 1 % of the free-stream
    // speed: it engages only where the gradient is unreliable (the degenerate cells at the
    // sharp trailing edge, an impulsive start); a linear field is far inside the bound.
    auto face_value = [&](double l, double r, const double* a, const double* b, double scale) {
      const double shift = 0.5 * ((a[0] + b[0]) * ox + (a[1] + b[1]) * oy);
      const double bound = std::abs(r - l) + 0.25 * (std::abs(l) + std::abs(r)) + scale;
      return 0.5 * (l + r) + std::clamp(shift, -bound, bound);
    };
    ViscousFace vf;
    const double thl = wl[3] / wl[0], thr = wr[3] / wr[0];
    vf.u = face_value(wl[1], wr[1], gl, gr, 0.01 * flow_.mach);
    vf.v = face_value(wl[2], wr[2], gl + 2, gr + 2, 0.01 * flow_.mach);
    const double th_face = std::max(face_value(thl, thr, gl + 4, gr + 4, 0.0), 0.5 * std::min(thl, thr));
    corrected_face_gradient(gl, gr, wl[1], wr[1], tx, ty, geo[2], vf.ux, vf.uy);
    corrected_face_gradient(gl + 2, gr + 2, wl[2], wr[2], tx, ty, geo[2], vf.vx, vf.vy);
    corrected_face_gradient(gl + 4, gr + 4, thl, thr, tx, ty, geo[2], vf.tx, vf.ty);
    const double rho = 0.5 * (wl[0] + wr[0]);
    vf.mu = mu_inf_ * sutherland_ratio(gamma * th_face, t_inf);
    vf.mu_t = mut;
    double fv[4];
    viscous_flux(vf, nx, ny, gamma, pr, prt, fv);
    if (adiabatic_wall) fv[3] = vf.u * fv[1] + vf.v * fv[2];  // work of the moving wall, no heat
    for (int k = 1; k < 4; ++k) F[k] -= len * fv[k];
    if (fv_momentum) {
      fv_momentum[0] = len * fv[1];
      fv_momentum[1] = len * fv[2];
    }
    const double coef = std::max(4.0 / 3.0 * (vf.mu + mut), gamma * (vf.mu / pr + mut / prt)) / rho;
    lam += lam_scale * coef * len / geo[3];
  };

  const bool wall = !options_.wall_is_farfield;
  pool_->run(row_tasks, [&](int task) {
    const int j0 = task * kRowsPerTask, j1 = std::min(nj, j0 + kRowsPerTask);
    for (int j = j0; j < j1; ++j) {
      for (int i = 0; i <= ni; ++i) {
        const int f = j * (ni + 1) + i;
        const int cl = j * ni + (i == 0 ? ni - 1 : i - 1), cr = j * ni + (i == ni ? 0 : i);
        face(W + 4 * e(i - 1, j), W + 4 * e(i, j), &Lv.G[6 * cl], &Lv.G[6 * cr], 0.5 * (Lv.mut[cl] + Lv.mut[cr]),
             &Lv.geo_i[kFaceGeo * f], Lv.nxi[f], Lv.nyi[f], g.fi_len[f], false, &Lv.Fi[4 * f], Lv.lam_i[f], nullptr);
      }
      const int jlast = j == nj - 1 ? nj : j;
      for (int jf = j; jf <= jlast; ++jf)
        for (int i = 0; i < ni; ++i) {
          const int f = jf * ni + i;
          const int cl = jf == 0 ? i : (jf - 1) * ni + i, cr = jf == nj ? (nj - 1) * ni + i : jf * ni + i;
          double mut = 0.5 * (Lv.mut[cl] + Lv.mut[cr]);
          if (jf == 0 && wall) mut = 0.0;  // nu_tilde = 0 on the wall
          face(W + 4 * e(i, jf - 1), W + 4 * e(i, jf), &Lv.G[6 * cl], &Lv.G[6 * cr], mut, &Lv.geo_j[kFaceGeo * f],
               Lv.nxj[f], Lv.nyj[f], g.fj_len[f], jf == 0 && wall, &Lv.Fj[4 * f], Lv.lam_j[f],
               jf == 0 ? &Lv.wall_fv[2 * i] : nullptr);
        }
    }
  });
}

double EulerSolver::turbulence_iteration(double* N, const TimeTerm& tt, double cfl) {
  Level& Lv = *levels_[0];
  const OGrid& g = Lv.grid;
  const int ni = g.ni, nj = g.nj, sx = Lv.sx, chunks = Lv.chunks;
  const double* W = Lv.W.data();
  auto e = [sx](int i, int j) { return (j + 2) * sx + (i + 2); };
  const double time_diag = tt.dt > 0.0 ? (tt.bdf2 ? 1.5 : 1.0) / tt.dt : 0.0;
  const double nut_far = nu_tilde_inf_;
  double* dN = sa_dN_.data();
  pool_->run(chunks, [&](int chunk) {
    const int i0 = chunk * ni / chunks, i1 = (chunk + 1) * ni / chunks;
    // Residual R = sum_f a_f (nu_c - nu_f) - area (P - D) + time term, with a_f >= 0 the
    // first-order upwind convection plus the compact diffusion coefficient of face f.
    for (int j = 0; j < nj; ++j)
      for (int i = i0; i < i1; ++i) {
        const int c = j * ni + i;
        const double* wc = W + 4 * e(i, j);
        const double nu = nu_lam_[c], nt = N[c];
        const double dc = nu + nt * sa::fn(nt / nu);
        auto coefficient = [&](double nx, double ny, double vg, double len, double dn, const double* wn, double nt_n,
                               double nu_n, double& qn) {
          qn = 0.5 * ((wc[1] + wn[1]) * nx + (wc[2] + wn[2]) * ny) - vg;
          const double nt_f = 0.5 * (nt + nt_n), nu_f = 0.5 * (nu + nu_n);
          const double df = nu_f + nt_f * sa::fn(nt_f / nu_f);
          return len * std::max(-qn, 0.0) +
                 len / (sa::sigma * dn) * std::max(0.0, (1.0 + sa::cb2) * df - sa::cb2 * dc);
        };
        double* a = &sa_coef_[4 * c];
        double r = 0.0, diag = 0.0, qn;
        const int fw = j * (ni + 1) + i, fe = fw + 1, fs = c, fnn = c + ni;
        const int cw = i == 0 ? c + ni - 1 : c - 1, ce = i == ni - 1 ? c - ni + 1 : c + 1;
        a[0] = coefficient(-Lv.nxi[fw], -Lv.nyi[fw], -Lv.vgi[fw], g.fi_len[fw], Lv.geo_i[kFaceGeo * fw + 3],
                           W + 4 * e(i - 1, j), N[cw], nu_lam_[cw], qn);
        a[1] = coefficient(Lv.nxi[fe], Lv.nyi[fe], Lv.vgi[fe], g.fi_len[fe], Lv.geo_i[kFaceGeo * fe + 3], W + 4 * e(i + 1, j),
                           N[ce], nu_lam_[ce], qn);
        r += a[0] * (nt - N[cw]) + a[1] * (nt - N[ce]);
        diag += a[0] + a[1];
        if (j > 0) {
          a[2] = coefficient(-Lv.nxj[fs], -Lv.nyj[fs], -Lv.vgj[fs], g.fj_len[fs], Lv.geo_j[kFaceGeo * fs + 3],
                             W + 4 * e(i, j - 1), N[c - ni], nu_lam_[c - ni], qn);
          r += a[2] * (nt - N[c - ni]);
          diag += a[2];
        } else {  // wall: ghost -nu_tilde, so nu_tilde = 0 on the face
          const double aw = coefficient(-Lv.nxj[fs], -Lv.nyj[fs], -Lv.vgj[fs], g.fj_len[fs], Lv.geo_j[kFaceGeo * fs + 3],
                                        W + 4 * e(i, -1), -nt, nu, qn);
          r += 2.0 * aw * nt;
          diag += 2.0 * aw;
          a[2] = 0.0;
        }
        if (j < nj - 1) {
          a[3] = coefficient(Lv.nxj[fnn], Lv.nyj[fnn], Lv.vgj[fnn], g.fj_len[fnn], Lv.geo_j[kFaceGeo * fnn + 3],
                             W + 4 * e(i, j + 1), N[c + ni], nu_lam_[c + ni], qn);
          r += a[3] * (nt - N[c + ni]);
          diag += a[3];
        } else {  // far field: the free-stream value on inflow, extrapolated on outflow
          const double* wn = W + 4 * e(i, nj);
          const double qf = 0.5 * ((wc[1] + wn[1]) * Lv.nxj[fnn] + (wc[2] + wn[2]) * Lv.nyj[fnn]) - Lv.vgj[fnn];
          const double nt_out = qf < 0.0 ? nut_far : nt;
          const double af = coefficient(Lv.nxj[fnn], Lv.nyj[fnn], Lv.vgj[fnn], g.fj_len[fnn], Lv.geo_j[kFaceGeo * fnn + 3], wn,
                                        nt_out, nu, qn);
          r += af * (nt - nt_out);
          diag += af;
          a[3] = 0.0;
        }
        const double* G = &Lv.G[6 * c];
        const double omega = std::abs(G[2] - G[1]);  // |dv/dx - du/dy|
        const sa::Source src = sa::source(omega, nt, nu, wall_distance_[c]);
        const double area = g.area[c];
        r -= area * (src.production - src.destruction);
        diag += area * src.implicit_diagonal;
        if (tt.dt > 0.0) {
          if (tt.bdf2)
            r += area / (2.0 * tt.dt) * (3.0 * nt - 4.0 * tt.Nn[c] + tt.Nnm1[c]);
          else
            r += area / tt.dt * (nt - tt.Nn[c]);
        }
        // Pseudo time: the mean flow's local step (inviscid and viscous spectral radii).
        diag += time_diag * area + 0.5 * (Lv.lam_i[fw] + Lv.lam_i[fe] + Lv.lam_j[fs] + Lv.lam_j[fnn]) / cfl;
        sa_diag_[c] = diag;
        dN[c] = -r;
      }
    // Forward and backward sweeps, neighbours outside the strip taken as dN = 0.
    for (int j = 0; j < nj; ++j)
      for (int i = i0; i < i1; ++i) {
        const int c = j * ni + i;
        const double* a = &sa_coef_[4 * c];
        double d = dN[c];
        if (i > i0) d += a[0] * dN[c - 1];
        if (j > 0) d += a[2] * dN[c - ni];
        dN[c] = d / sa_diag_[c];
      }
    for (int j = nj - 1; j >= 0; --j)
      for (int i = i1 - 1; i >= i0; --i) {
        const int c = j * ni + i;
        const double* a = &sa_coef_[4 * c];
        double acc = 0.0;
        if (i + 1 < i1) acc += a[1] * dN[c + 1];
        if (j + 1 < nj) acc += a[3] * dN[c + ni];
        dN[c] += acc / sa_diag_[c];
      }
  });
  // The update after all strips: their residuals read nu_tilde across the strip edges.
  pool_->run(chunks, [&](int chunk) {
    const int i0 = chunk * ni / chunks, i1 = (chunk + 1) * ni / chunks;
    double worst = 0.0;
    for (int j = 0; j < nj; ++j)
      for (int i = i0; i < i1; ++i) {
        const int c = j * ni + i;
        N[c] += dN[c];
        const double m = std::abs(N[c]);
        worst = std::isfinite(m) ? std::max(worst, m) : HUGE_VAL;
      }
    sa_chunk_max_[chunk] = worst;
  });
  double worst = 0.0;
  for (double w : sa_chunk_max_) worst = std::max(worst, w);
  return worst / mu_inf_;  // nu_inf = mu_inf (rho_inf = 1)
}

void EulerSolver::check_turbulence(const char* where, int iteration) const {
  if (!turbulent_) return;
  // TMR's free stream is nu_tilde = 3 nu_inf; attached boundary layers and wakes at
  // Re ~ 1e7 reach a few 1e3 nu_inf. 1e8 is a blown-up solution.
  if (!(sa_worst_ < 1e8))
    throw std::runtime_error(std::string(where) + ": the Spalart-Allmaras solution diverged at iteration " +
                             std::to_string(iteration) + " (max |nu_tilde| / nu_inf = " + std::to_string(sa_worst_) +
                             "): lower the CFL (cfl_start, cfl_max, cfl_growth), refine the wall spacing, "
                             "or start from a converged solution");
}

}  // namespace aeroblocks::cfd
