#include "blocks/aeroservo/structure_2dof.h"

#include <cmath>
#include <sstream>

#include "blocks/aeroservo/typical_section.h"
#include "runtime/core/errors.h"

namespace aeroblocks::blocks {

BlockSchema Structure2Dof::schema() {
  BlockSchema s;
  s.type = "aeroservo.structure_2dof";
  s.summary = "pitch/plunge structure M q'' + C q' + K q = Q + Ma q'' + Mc delta'' (q = h, theta)";
  s.description =
      "Two-degree-of-freedom typical section (bact.md). M = [[m, S_htheta], [S_htheta, I_theta]], "
      "C = diag(2 m zeta_h omega_h, 2 I_theta zeta_theta omega_theta), K = diag(m omega_h^2, "
      "I_theta omega_theta^2), Mc = -[S_hdelta; S_thetadelta] (flap inertial coupling). Solves "
      "(M - Ma) q'' = Q + Mc delta'' - C q' - K q, where Ma (input, row-major 2x2) is the "
      "aerodynamic added mass La^2/V^2 Ma of the aerodynamic block and Q its forces without the "
      "q'' term: the aero-inertia term thus needs no algebraic loop. States [h, theta, h', "
      "theta']; q and qdot are states (no feedthrough). E = 1/2 q'^T M q' + 1/2 q^T K q. "
      "Conventions (bact.json): h plunge positive down (m), theta pitch positive nose-up (rad), "
      "Q = {-L, M_pitch}, delta trailing-edge flap positive trailing-edge down (rad).";
  auto ref = [](const char* name) { return std::string("/structure/") + name + "/value"; };
  s.params = {
      number_param("m", "plunging mass", "kg") | above(0.0) | from_reference(ref("m")) | with_default(nullptr),
      number_param("S_htheta", "static unbalance (mass coupling h-theta)", "kg m") |
          from_reference(ref("S_htheta")) | with_default(nullptr),
      number_param("I_theta", "pitch inertia about the pitch axis", "kg m^2") | above(0.0) |
          from_reference(ref("I_theta")) | with_default(nullptr),
      number_param("omega_h", "uncoupled plunge natural frequency", "rad/s") | above(0.0) |
          from_reference(ref("omega_h")) | with_default(nullptr),
      number_param("omega_theta", "uncoupled pitch natural frequency", "rad/s") | above(0.0) |
          from_reference(ref("omega_theta")) | with_default(nullptr),
      number_param("zeta_h", "plunge structural damping ratio", "-") | at_least(0.0) |
          from_reference(ref("zeta_h")) | with_default(nullptr),
      number_param("zeta_theta", "pitch structural damping ratio", "-") | at_least(0.0) |
          from_reference(ref("zeta_theta")) | with_default(nullptr),
      number_param("S_hdelta", "flap inertial coupling on plunge (Mc = -[S_hdelta; S_thetadelta])",
                   "kg m") |
          from_reference(ref("S_hdelta")) | with_default(nullptr),
      number_param("S_thetadelta", "flap inertial coupling on pitch", "kg m^2") |
          from_reference(ref("S_thetadelta")) | with_default(nullptr),
      json_param("section",
                 "nondimensional typical section instead of m ... zeta_theta: {mu, x_alpha, r_alpha2, omega_ratio, "
                 "zeta_h, zeta_alpha, b, omega_alpha, rho or m} (docs/blocks.md, Typical section); S_hdelta and "
                 "S_thetadelta then default to 0") |
          with_default(nullptr),
      number_param("h0", "initial plunge", "m") | with_default(0.0),
      number_param("theta0", "initial pitch", "rad") | with_default(0.0),
      number_param("hdot0", "initial plunge rate", "m/s") | with_default(0.0),
      number_param("thetadot0", "initial pitch rate", "rad/s") | with_default(0.0),
      boolean_param("added_mass_port",
                    "true: input Ma (2x2 added mass); false: no such port (zero added mass), and "
                    "the block is linear time-invariant") |
          with_default(true),
  };
  s.inputs = {
      {"Q", "2: generalized aerodynamic forces {Q_h = -L (N), Q_theta = M (N m)} without the q'' term"},
      {"Ma", "4: aerodynamic added mass La^2/V^2 Ma, row-major [M11, M12, M21, M22] (kg, kg m, kg m^2); "
             "absent when added_mass_port is false"},
      {"flap", "3: delta (rad), delta' (rad/s), delta'' (rad/s^2); the structure uses delta''"},
  };
  s.outputs = {
      {"q", "2: h (m), theta (rad); states, no feedthrough"},
      {"qdot", "2: h' (m/s), theta' (rad/s); states, no feedthrough"},
      {"qddot", "2: h'' (m/s^2), theta'' (rad/s^2); feedthrough from Q, Ma and flap"},
      {"E", "1: total mechanical energy 1/2 q'^T M q' + 1/2 q^T K q (J); no feedthrough"},
  };
  s.sample_time = "continuous (4 states)";
  s.example_params = {{"reference", "bact"}, {"theta0", 0.0349066}};
  return s;
}

Structure2Dof::Structure2Dof(const BlockConfig& config)
    : Block("aeroservo.structure_2dof"), file_(config.params.environment().file), id_(config.id) {
  const auto& p = config.params;
  const bool by_section = !p.json_value("section").is_null();
  double m, s_ht, i_t, wh, wt, zh, zt;
  if (by_section) {
    refuse_with_section(p, {"m", "S_htheta", "I_theta", "omega_h", "omega_theta", "zeta_h", "zeta_theta"});
    const TypicalSection s = read_section(p, {"x_alpha", "r_alpha2", "omega_ratio"});
    m = s.mass(), s_ht = s.static_unbalance(), i_t = s.pitch_inertia();
    wh = s.omega_h(), wt = s.omega_alpha, zh = s.zeta_h, zt = s.zeta_alpha;
  } else {
    m = p.number("m"), s_ht = p.number("S_htheta"), i_t = p.number("I_theta");
    wh = p.number("omega_h"), wt = p.number("omega_theta"), zh = p.number("zeta_h"), zt = p.number("zeta_theta");
  }
  mass_ << m, s_ht, s_ht, i_t;
  if (m * i_t - s_ht * s_ht <= 0.0) {
    p.fail(by_section ? "section" : "S_htheta",
           by_section ? "the mass matrix is not positive definite: need x_alpha^2 < r_alpha2"
                      : "the mass matrix is not positive definite: need S_htheta^2 < m I_theta");
  }
  damping_ << 2.0 * m * zh * wh, 0.0, 0.0, 2.0 * i_t * zt * wt;
  stiffness_ << m * wh * wh, 0.0, 0.0, i_t * wt * wt;
  auto flap = [&](const char* name) { return by_section && !p.given(name) ? 0.0 : p.number(name); };
  flap_inertia_ << -flap("S_hdelta"), -flap("S_thetadelta");
  has_added_mass_port_ = p.boolean("added_mass_port");

  declare_input("Q", 2);
  if (has_added_mass_port_) declare_input("Ma", 4);
  in_flap_ = declare_input("flap", 3);
  declare_output("q", 2, Feedthrough::kNone);
  declare_output("qdot", 2, Feedthrough::kNone);
  declare_output("qddot", 2, Feedthrough::kAll);  // every input: Q, Ma, flap
  declare_output("E", 1, Feedthrough::kNone);
  set_output_units(0, {"m", "rad"});
  set_output_units(1, {"m/s", "rad/s"});
  set_output_units(2, {"m/s^2", "rad/s^2"});
  set_output_units(3, {"J"});
  declare_continuous_state(
      {p.number("h0"), p.number("theta0"), p.number("hdot0"), p.number("thetadot0")});
  if (config.sample_time && config.sample_time->kind == SampleKind::kDiscrete) {
    p.fail("sample_time", "the structure is a continuous-time block; remove its sample_time");
  }
  declare_sample_time(SampleTime::continuous());
}

Eigen::Vector2d Structure2Dof::acceleration(const BlockContext& ctx) const {
  const Eigen::Vector2d q(ctx.x[0], ctx.x[1]);
  const Eigen::Vector2d qdot(ctx.x[2], ctx.x[3]);
  const double* force = ctx.u[0];
  const double delta_ddot = ctx.u[in_flap_][2];
  const Eigen::Vector2d rhs = Eigen::Vector2d(force[0], force[1]) +
                              flap_inertia_ * delta_ddot - damping_ * qdot - stiffness_ * q;
  Eigen::Matrix2d effective_mass = mass_;
  if (has_added_mass_port_) {
    const double* ma = ctx.u[1];
    effective_mass(0, 0) -= ma[0];
    effective_mass(0, 1) -= ma[1];
    effective_mass(1, 0) -= ma[2];
    effective_mass(1, 1) -= ma[3];
  }
  const double det = effective_mass.determinant();
  if (!(det > 0.0)) {  // also catches NaN
    std::ostringstream msg;
    msg << file_ << ": block '" << id_ << "': M - Ma is not positive definite (det = " << det
        << ") at t = " << ctx.t << "; check the added-mass input Ma";
    throw RunError(msg.str());
  }
  // Cramer's rule on the 2x2 system: exact, allocation-free.
  return Eigen::Vector2d(effective_mass(1, 1) * rhs[0] - effective_mass(0, 1) * rhs[1],
                         effective_mass(0, 0) * rhs[1] - effective_mass(1, 0) * rhs[0]) /
         det;
}

void Structure2Dof::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const double* x = ctx.x;
  y[kOutQ][0] = x[0];
  y[kOutQ][1] = x[1];
  y[kOutQdot][0] = x[2];
  y[kOutQdot][1] = x[3];
  const Eigen::Vector2d qddot = acceleration(ctx);
  y[kOutQddot][0] = qddot[0];
  y[kOutQddot][1] = qddot[1];
  const Eigen::Vector2d q(x[0], x[1]), qdot(x[2], x[3]);
  y[kOutEnergy][0] = 0.5 * qdot.dot(mass_ * qdot) + 0.5 * q.dot(stiffness_ * q);
}

void Structure2Dof::derivatives(const BlockContext& ctx, std::span<double> xdot) const {
  const Eigen::Vector2d qddot = acceleration(ctx);
  xdot[0] = ctx.x[2];
  xdot[1] = ctx.x[3];
  xdot[2] = qddot[0];
  xdot[3] = qddot[1];
}

AEROBLOCKS_REGISTER_BLOCK(Structure2Dof);

}  // namespace aeroblocks::blocks
