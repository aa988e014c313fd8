#include "blocks/aero/cfd_euler2d.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "blocks/aeroservo/typical_section.h"
#include "cfd/viscous_inputs.h"
#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"

namespace aeroblocks::blocks {

BlockSchema CfdEuler2d::schema() {
  BlockSchema s;
  s.type = "aero.cfd_euler2d";
  s.summary = "2-D compressible CFD (Euler, or RANS with model rans-sa) of the airfoil section moving with q and the flap (docs/cfd.md)";
  s.description =
      "Finite-volume Euler solver on an O-grid around the airfoil (Roe flux, MUSCL, LU-SGS "
      "multigrid, BDF2 dual time stepping); with model \"rans-sa\" the Reynolds-averaged "
      "Navier-Stokes equations with the Spalart-Allmaras model at the chord Reynolds number "
      "`reynolds`, on a wall-resolved grid whose first cell is sized for `yplus` (default 1) by "
      "the flat-plate skin friction (docs/cfd.md, \"Viscous flow: grids and options\"). The grid pitches (theta, nose up) about the pitch "
      "axis and plunges (h, positive down) rigidly; the flap (delta, trailing edge down) aft of the "
      "hinge is a transpiration condition (Euler's default) or a moved surface, the grid deformed "
      "about the hinge (the viscous models' only flap; parameter flap). Flight condition: airspeed V, density rho, Mach number "
      "(so the speed of sound is V/Mach), gamma. Each hit outputs the forces of the current flow "
      "state: Q = {Q_h = -L, Q_theta = M about the pitch axis} = q_dyn S {-C_L, c C_M}, the "
      "hinge moment q_dyn S c C_H (trailing edge down positive), C_L, C_M; then advances the "
      "flow one physical step dt with the grid placed at q + dt q' and moving at q' (staggered "
      "coupling). Ma is zero: the CFD forces include the added mass. The grid and the initial "
      "steady solution (at theta0, h0) are computed in initialize().";
  auto geo = [](const char* n) { return std::string("/geometry/") + n + "/value"; };
  auto flow = [](const char* n) { return std::string("/flow/") + n + "/value"; };
  s.params = {
      number_param("V", "airspeed", "m/s") | above(0.0) | with_default(nullptr),
      number_param("rho", "free-stream density", "kg/m^3") | above(0.0) | from_reference(flow("rho")) | with_default(nullptr),
      number_param("Mach", "free-stream Mach number", "-") | above(0.0) | at_most(0.95) |
          from_reference(flow("Mach")) | with_default(nullptr),
      number_param("gamma", "ratio of specific heats (R-12 about 1.13, air 1.4)", "-") | above(1.0) |
          at_most(1.67) | from_reference(flow("gamma")),
      number_param("c", "chord", "m") | above(0.0) | from_reference(geo("c")) | with_default(nullptr),
      number_param("S", "reference area (span times chord)", "m^2") | above(0.0) | from_reference(geo("S")) | with_default(nullptr),
      number_param("x_pitch_axis",
                   "pitch axis, fraction of chord from the leading edge (anywhere: < 0 is ahead of the leading edge)", "-") |
          at_least(-10.0) | at_most(10.0) | from_reference(geo("x_pitch_axis_over_c")) | with_default(nullptr),
      json_param("section",
                 "nondimensional typical section instead of V, rho, Mach, c, S, x_pitch_axis: {mu, a, b, omega_alpha, "
                 "rho or m, speed_index, Mach}; c = 2b, S = c (unit span), x_pitch_axis = (1 + a)/2, V = speed_index b "
                 "omega_alpha sqrt(mu) (docs/blocks.md, Typical section)") |
          with_default(nullptr),
      number_param("x_hinge", "flap hinge, fraction of chord", "-") | above(0.0) | at_most(1.0) |
          from_reference(geo("flap_hinge_over_c")),
      number_param("alpha0", "free-stream incidence at theta = 0", "rad") | with_default(0.0),
      number_param("dt", "physical time step, the block's sample period (0: the diagram's sample_time)", "s") |
          at_least(0.0) | with_default(0.0),
      number_param("theta0", "pitch of the initial steady solution", "rad") | with_default(0.0),
      number_param("h0", "plunge of the initial steady solution", "m") | with_default(0.0),
      string_param("airfoil", "NACA 4-digit designation, or a Selig or Lednicer coordinate file (an existing file wins)") |
          with_default("naca0012"),
      integer_param("ni", "grid cells around the airfoil (even)") | with_default(160) | at_least(16) | at_most(4096),
      integer_param("nj", "grid cells from the wall to the far field") | with_default(64) | at_least(4) | at_most(2048),
      number_param("farfield_radius", "far-field distance", "chords") | with_default(20.0) | at_least(2.0),
      number_param("wall_spacing", "first cell height at mid-chord (0: automatic, or from yplus)", "chords") |
          with_default(0.0) | at_least(0.0),
      number_param("tangential_clustering",
                   "a in (-1, 1): wall spacing at both edges (and across the wake) times 1 - a (0: the cosine rule)", "-") |
          with_default(0.0) | above(-1.0) | at_most(1.0),
      boolean_param("wall_normal_start",
                    "wall-resolved grids: start the grid lines along the wall normal (for sections whose first cells fold "
                    "otherwise; costs accuracy on NACA 0012, docs/rans.md)") |
          with_default(false),
      boolean_param("low_mach_roe",
                    "Rieper's low-Mach Roe dissipation on the fine grid (accurate at M below about 0.3, docs/rans.md)") |
          with_default(false),
      boolean_param("limiter", "van Albada-limited MUSCL on the fine grid (false: unlimited, for flow without shocks)") |
          with_default(true),
      string_param("flap",
                   "the flap: transpiration (the wall stays, the flow is turned; euler only) or moved-surface (the grid "
                   "deforms about the hinge); default transpiration for euler, moved-surface for the viscous models") |
          with_default(nullptr),
      string_param("model", "flow model: euler (inviscid), rans-sa (Spalart-Allmaras RANS) or laminar (Navier-Stokes); the viscous ones need reynolds") |
          with_default("euler"),
      number_param("reynolds",
                   "chord Reynolds number rho V c / mu of the free stream (viscous models, required there; with euler "
                   "only to size a yplus grid)",
                   "-") |
          above(0.0) | with_default(nullptr),
      number_param("temperature", "free-stream static temperature for Sutherland's law (viscous models; default 300)", "K") |
          above(0.0) | with_default(nullptr),
      number_param("yplus",
                   "wall-resolved grid: first-cell y+ at mid-chord from the flat-plate c_f (viscous default 1; instead "
                   "of wall_spacing); nj must keep the wall-normal stretching <= 1.3",
                   "-") |
          above(0.0) | with_default(nullptr),
      integer_param("subiterations", "maximum pseudo-time multigrid cycles per physical step") |
          with_default(30) | at_least(1),
      number_param("subiteration_drop", "pseudo-time residual drop that ends a physical step", "-") |
          with_default(1e-2) | above(0.0),
      number_param("steady_drop", "residual drop of the initial steady solution", "-") | with_default(1e-5) |
          above(0.0),
      integer_param("steady_iterations", "maximum cycles of the initial steady solution") | with_default(2000) |
          at_least(1),
      integer_param("multigrid_levels", "maximum multigrid levels (1: single grid)") | with_default(6) | at_least(1) | at_most(16),
      integer_param("threads", "solver threads (0: all cores)") | with_default(0) | at_least(0) | at_most(256),
  };
  s.inputs = {
      {"q", "2: h (m, positive down), theta (rad, nose up)"},
      {"qdot", "2: h' (m/s), theta' (rad/s)"},
      {"flap", "3: delta (rad, trailing edge down), delta' (rad/s), delta'' (rad/s^2)"},
  };
  s.outputs = {
      {"Q", "2: Q_h = -L (N), Q_theta = M about the pitch axis (N m); no feedthrough"},
      {"Ma", "4: added mass, zeros (the CFD forces include it)"},
      {"hinge_moment", "1: flap hinge moment (N m), trailing edge down positive"},
      {"CL", "1: lift coefficient"},
      {"CM", "1: moment coefficient about the pitch axis, nose up"},
  };
  s.sample_time = "discrete: period dt (or the diagram's sample_time; they must agree)";
  s.example_params = {{"reference", "bact"}, {"V", 114.093}, {"dt", 0.005}, {"ni", 32}, {"nj", 8}};
  return s;
}

CfdEuler2d::CfdEuler2d(const BlockConfig& config) : Block("aero.cfd_euler2d"), id_(config.id) {
  const Params& p = config.params;
  double x_pitch_axis = 0.0;
  if (!p.json_value("section").is_null()) {
    refuse_with_section(p, {"V", "rho", "Mach", "c", "S", "x_pitch_axis"});
    const TypicalSection s = read_section(p, {"a", "speed_index", "Mach"});
    if (s.mach > 0.95) p.fail("section", "member 'Mach' must be at most 0.95, got " + significant(s.mach, 10));
    v_ = s.airspeed(), rho_ = s.rho, chord_ = s.chord(), area_ = chord_, flow_.mach = s.mach;
    x_pitch_axis = s.pitch_axis_over_chord();
  } else {
    v_ = p.number("V");
    rho_ = p.number("rho");
    chord_ = p.number("c");
    area_ = p.number("S");
    flow_.mach = p.number("Mach");
    x_pitch_axis = p.number("x_pitch_axis");
  }
  flow_.gamma = p.number("gamma");
  flow_.alpha_deg = p.number("alpha0") * 180.0 / 3.14159265358979323846;
  q_dyn_ = 0.5 * rho_ * v_ * v_;
  a_inf_ = v_ / flow_.mach;
  theta0_ = p.number("theta0");
  h0_ = p.number("h0");

  // Time step: the parameter, the diagram's sample_time, or both if they agree.
  dt_ = p.number("dt");
  double offset = 0.0;
  if (config.sample_time) {
    if (config.sample_time->kind != SampleKind::kDiscrete)
      p.fail("sample_time", "the CFD block is discrete: give a discrete sample_time or none");
    const double period = config.sample_time->period;
    if (dt_ > 0.0 && std::abs(period - dt_) > 1e-12 * dt_)
      p.fail("sample_time", "period " + std::to_string(period) + " s differs from dt = " + std::to_string(dt_) + " s");
    dt_ = period;
    offset = config.sample_time->offset;
  }
  if (!(dt_ > 0.0)) p.fail("dt", "the physical time step is needed: give dt or a discrete sample_time");

  grid_spec_.ni = p.integer("ni");
  grid_spec_.nj = p.integer("nj");
  grid_spec_.farfield_radius = p.number("farfield_radius");
  grid_spec_.wall_spacing = p.number("wall_spacing");
  grid_spec_.tangential_clustering = p.number("tangential_clustering");
  grid_spec_.wall_normal_start = p.boolean("wall_normal_start");
  if (!(grid_spec_.tangential_clustering < 1.0)) p.fail("tangential_clustering", "expected -1 < a < 1");
  if (grid_spec_.ni % 2 != 0) p.fail("ni", "expected an even number of cells around the airfoil");
  read_flow_model(p);

  const std::string spec = p.string("airfoil");
  try {
    // An existing file wins over a designation of the same spelling (docs/cfd.md).
    if (cfd::Airfoil::is_naca4_designation(spec)) {
      std::filesystem::path file;
      try {
        file = p.resolve_data_file("airfoil", spec);
      } catch (const InputError&) {
        // no such file: the designation
      }
      airfoil_ = file.empty() ? cfd::Airfoil::naca4(spec) : cfd::Airfoil::from_file(file);
    } else {
      airfoil_ = cfd::Airfoil::from_file(p.resolve_data_file("airfoil", spec));
    }
  } catch (const std::invalid_argument& e) {
    p.fail("airfoil", e.what());
  }
  if (grid_spec_.yplus > 0.0) {
    // A grid that cannot reach the y+ is an input error now, not at initialize().
    cfd::WallNormalLayout layout;
    try {
      layout = cfd::wall_normal_layout(airfoil_, grid_spec_);
    } catch (const std::invalid_argument& e) {
      p.fail("yplus", e.what());
    }
    if (layout.ratio > grid_spec_.max_stretching)
      p.fail("nj", cfd::wall_resolution_shortfall(grid_spec_, layout) + ": give nj >= " +
                       std::to_string(layout.nj_needed) + " or a larger yplus");
  }

  solver_options_.x_pivot = x_pitch_axis;
  solver_options_.x_moment = solver_options_.x_pivot;
  solver_options_.x_hinge = p.number("x_hinge");
  solver_options_.threads = p.integer("threads");
  solver_options_.multigrid_levels = p.integer("multigrid_levels");
  solver_options_.low_mach_roe = p.boolean("low_mach_roe");
  solver_options_.limiter = p.boolean("limiter");
  step_options_.max_subiterations = p.integer("subiterations");
  step_options_.subiteration_drop = p.number("subiteration_drop");
  steady_options_.residual_drop = p.number("steady_drop");
  steady_options_.max_iterations = p.integer("steady_iterations");

  declare_input("q", 2);
  declare_input("qdot", 2);
  declare_input("flap", 3);
  declare_output("Q", 2, Feedthrough::kNone);
  declare_output("Ma", 4, Feedthrough::kNone);
  declare_output("hinge_moment", 1, Feedthrough::kNone);
  declare_output("CL", 1, Feedthrough::kNone);
  declare_output("CM", 1, Feedthrough::kNone);
  set_output_units(0, {"N", "N m"});
  set_output_units(1, {"kg", "kg m", "kg m", "kg m^2"});
  set_output_units(2, {"N m"});
  set_output_units(3, {"1"});
  set_output_units(4, {"1"});
  declare_sample_time(SampleTime::discrete(dt_, offset));
}

CfdEuler2d::~CfdEuler2d() = default;

// The viscous parameters, with the checks of `aeroblocks cfd` (docs/cfd.md): nothing given is
// silently ignored.
void CfdEuler2d::read_flow_model(const Params& p) {
  try {
    flow_.model = cfd::parse_flow_model(p.string("model"));
  } catch (const std::invalid_argument& e) {
    p.fail("model", e.what());
  }
  const bool viscous = flow_.model != cfd::FlowModel::euler;
  const bool reynolds = p.given("reynolds"), temperature = p.given("temperature"), yplus = p.given("yplus");
  static const cfd::ViscousInputNames names{"reynolds", "temperature", "yplus", "wall_spacing",
                                            "\"model\": \"rans-sa\"", "\"reynolds\": 6e6"};
  if (const auto problem =
          cfd::viscous_input_problem({flow_.model, reynolds, temperature, yplus, grid_spec_.wall_spacing > 0.0}, names))
    p.fail(problem->field, problem->message);
  if (viscous) {
    flow_.reynolds = p.number("reynolds");
    if (temperature) flow_.temperature = p.number("temperature");
  }
  grid_spec_.yplus = yplus ? p.number("yplus") : (viscous && grid_spec_.wall_spacing == 0.0 ? 1.0 : 0.0);
  if (grid_spec_.yplus > 0.0) grid_spec_.reynolds = p.number("reynolds");
  if (p.given("flap")) {
    try {
      solver_options_.flap = cfd::parse_flap_model(p.string("flap"));
    } catch (const std::invalid_argument& e) {
      p.fail("flap", e.what());
    }
    if (const std::string problem = cfd::flap_model_problem(flow_.model, solver_options_.flap); !problem.empty())
      p.fail("flap", problem);
  }
}

void CfdEuler2d::initialize() {
  cfd::OGrid grid;
  try {
    grid = cfd::make_ogrid(airfoil_, grid_spec_);
  } catch (const std::invalid_argument& e) {
    throw InputError(ErrorLocation{"", id_, "ni"}, std::string("cannot build the CFD grid: ") + e.what());
  }
  try {
    solver_ = std::make_unique<cfd::EulerSolver>(std::move(grid), flow_, solver_options_);
  } catch (const std::invalid_argument& e) {
    throw InputError(ErrorLocation{"", id_, "model"}, std::string("cannot build the CFD solver: ") + e.what());
  }
  try {
    cfd::Motion m;
    m.theta = theta0_;
    m.h = h0_ / chord_;
    solver_->reset_to_freestream(m);
    initial_ = solver_->solve_steady(steady_options_, m);
  } catch (const std::runtime_error& e) {
    throw RunError("block '" + id_ + "': initial steady CFD solution failed: " + e.what());
  }
}

void CfdEuler2d::outputs(const BlockContext& ctx, const BlockOutputs& y) const {
  const auto Q = y[kOutQ];
  const auto ma = y[kOutMa];
  for (auto& v : ma) v = 0.0;
  if (!solver_) {  // declarations only (never initialized): no forces
    Q[0] = Q[1] = 0.0;
    y[kOutHinge][0] = y[kOutCL][0] = y[kOutCM][0] = 0.0;
    return;
  }
  const cfd::Coefficients& c = solver_->coefficients();
  const double qs = q_dyn_ * area_;
  Q[0] = -c.cl * qs;
  Q[1] = c.cm_pivot * qs * chord_;
  y[kOutHinge][0] = c.ch * qs * chord_;
  y[kOutCL][0] = c.cl;
  y[kOutCM][0] = c.cm_pivot;
}

void CfdEuler2d::discrete_update(const BlockContext& ctx, std::span<double> xd_next) {
  if (!solver_) throw RunError("block '" + id_ + "': discrete_update before initialize()");
  const double* q = ctx.u[kInQ];
  const double* qdot = ctx.u[kInQdot];
  const double* flap = ctx.u[kInFlap];
  // Non-dimensional: lengths in chords, time in chords per speed of sound.
  const double tscale = a_inf_ / chord_;
  cfd::Motion m;
  if (ctx.inputs_at_interval_end) {
    // Strong coupling: the inputs are the structure's iterate at t + dt itself.
    m.h = q[0] / chord_;
    m.hdot = qdot[0] / a_inf_;
    m.theta = q[1];
    m.thetadot = qdot[1] / tscale;
    m.delta = flap[0];
    m.deltadot = flap[1] / tscale;
  } else {
    // The motion at t + dt predicted from the inputs at t.
    m.h = (q[0] + dt_ * qdot[0]) / chord_;
    m.hdot = qdot[0] / a_inf_;
    m.theta = q[1] + dt_ * qdot[1];
    m.thetadot = qdot[1] / tscale;
    m.delta = flap[0] + dt_ * flap[1] + 0.5 * dt_ * dt_ * flap[2];
    m.deltadot = (flap[1] + dt_ * flap[2]) / tscale;
  }
  try {
    last_step_ = solver_->advance_into_next(dt_ * tscale, m, step_options_);
  } catch (const std::exception& e) {
    throw RunError("block '" + id_ + "': CFD step at t = " + std::to_string(ctx.t) + " s failed: " + e.what());
  }
}

void CfdEuler2d::commit_discrete_update() {
  if (solver_) solver_->commit_next();
}

void CfdEuler2d::prepare_snapshot() {
  if (solver_) solver_->prepare_checkpoint();
}

void CfdEuler2d::save_state() {
  if (!solver_) return;
  solver_->save_checkpoint();
  saved_step_ = last_step_;
}

void CfdEuler2d::restore_state() {
  if (!solver_) return;
  solver_->restore_checkpoint();
  last_step_ = saved_step_;
}

AEROBLOCKS_REGISTER_BLOCK(CfdEuler2d);
AEROBLOCKS_REGISTER_BLOCK_ALIAS(CfdEuler2d, "aero.cfd2d");  // the name that says it runs Euler, RANS-SA or laminar

}  // namespace aeroblocks::blocks
