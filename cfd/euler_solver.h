// 2-D compressible Euler solver: cell-centred finite volume on the O-grid, Roe flux with
// MUSCL (van Albada) reconstruction of primitive variables, characteristic far field, slip
// wall with the flap by transpiration or as a moved surface; LU-SGS in pseudo time (local
// time steps) for steady states and inside BDF2 dual time stepping for unsteady ones. The grid moves rigidly (pitch about
// a pivot and plunge): normals rotate, areas stay constant and the grid velocity enters the
// fluxes, so geometric conservation holds exactly. The flap is either a transpiration
// condition on the fixed wall (Euler's default) or a moved surface (the viscous models): the
// grid deforms about the hinge (cfd/flap_deformation.h), the cells' areas change in time, and
// the grid's normal speed on each face is its swept area over the step in the BDF2 form, so
// the discrete geometric conservation law holds exactly on the deforming grid too.
//
// Non-dimensional: chord 1, free-stream density 1 and speed of sound 1 (p_inf = 1/gamma,
// V_inf = M); time in chords per speed of sound. Velocities are inertial-frame components.
// Body frame: the grid's coordinates (leading edge at 0, trailing edge at (1, 0)).
// Sign conventions: plunge h positive down, pitch theta positive nose up, flap delta
// positive trailing edge down; C_M and the hinge moment C_H positive nose up / trailing edge
// down (the generalized force of theta and delta).
//
// Viscous models (FlowConditions::model laminar or rans_sa, docs/rans.md): Navier-Stokes
// fluxes with Sutherland viscosity (cfd/viscous.h), an adiabatic no-slip wall moving with the
// grid (the flap a moved surface, the only flap they take), and for rans_sa the Spalart-Allmaras
// model (cfd/spalart_allmaras.h) loosely coupled: one scalar LU-SGS sweep per mean-flow
// iteration, mu_t frozen on the coarse multigrid levels. The Euler path is unchanged.
//
// Deterministic for any thread count: the domain is cut into a fixed number of strips
// (options.chunks, independent of the threads), every face flux is computed once, and all
// reductions are summed in a fixed order.
#pragma once

#include <functional>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cfd/flap_deformation.h"
#include "cfd/grid.h"
#include "cfd/thread_pool.h"

namespace aeroblocks::cfd {

// Which equations the solver integrates. Euler is the default and its path is unchanged by
// the viscous option.
enum class FlowModel {
  euler,    // inviscid, slip wall
  rans_sa,  // Reynolds-averaged Navier-Stokes with the Spalart-Allmaras model (docs/rans.md)
  laminar,  // Navier-Stokes without a turbulence model (checks the viscous terms alone)
};

struct FlowConditions {
  double mach = 0.5;
  double alpha_deg = 0.0;  // free-stream angle of attack (the grid at theta = 0)
  double gamma = 1.4;
  FlowModel model = FlowModel::euler;
  // Viscous flow only (ignored by Euler):
  double reynolds = 0.0;            // rho_inf V_inf c / mu_inf, per chord; required, > 0
  double temperature = 300.0;       // free-stream static temperature (K), for Sutherland's law
  double prandtl = 0.72;            // laminar
  double prandtl_turbulent = 0.9;
  double nu_tilde_farfield = 3.0;   // far-field SA variable over nu_inf (TMR: 3)
};

// "euler", "rans-sa" or "laminar" (the names the CLI and the block take); throws std::invalid_argument
// naming the accepted values otherwise.
FlowModel parse_flow_model(const std::string& name);
const char* flow_model_name(FlowModel model);

// How the flap acts (docs/rans.md, "The flap as a moved surface").
enum class FlapModel {
  by_model,       // transpiration for euler, moved_surface for the viscous models
  transpiration,  // the wall stays; its ghost state turns the flow to the deflected flap (Euler
                  // only: under no-slip the flow at the wall has no speed to turn)
  moved_surface,  // the grid deforms about the hinge and the wall is the deflected flap
};
// "transpiration" or "moved-surface"; throws std::invalid_argument naming the accepted values.
FlapModel parse_flap_model(const std::string& name);
const char* flap_model_name(FlapModel model);
// The one rule on which flap goes with which model, applied by the solver, the block and the
// commands: transpiration on a viscous wall is refused. Empty when the pair is accepted.
std::string flap_model_problem(FlowModel model, FlapModel flap);

// Rigid motion of the grid and flap deflection at one instant (non-dimensional).
struct Motion {
  double h = 0.0, hdot = 0.0;          // plunge (chords), positive down, and its rate
  double theta = 0.0, thetadot = 0.0;  // pitch (rad), nose up, about (x_pivot, 0)
  double delta = 0.0, deltadot = 0.0;  // flap (rad), trailing edge down, about (x_hinge, 0)
};

struct SolverOptions {
  double x_pivot = 0.25;   // body-frame pitch axis (chords)
  double x_moment = 0.25;  // C_M reference point (chords)
  double x_hinge = 0.75;   // flap hinge; faces aft of it are the flap
  FlapModel flap = FlapModel::by_model;
  // The moved surface's deformation (cfd/flap_deformation.h): the hinge fairing's half-width
  // on the wall, and the distances from the wall within which the nodes turn with the flap
  // and beyond which they stay (chords).
  double flap_fairing = 0.02;
  double flap_rigid_radius = 0.05;
  double flap_decay_radius = 1.0;
  int threads = 0;         // 0: all cores
  int chunks = 8;          // strips of the implicit sweeps (fixes the result, not the threads)
  int order = 2;           // 1: first-order upwind, 2: MUSCL
  double entropy_fix = 0.1;   // Harten delta relative to |q| + a
  // Low-Mach accuracy (docs/rans.md, "What was wrong"), both off by default (the Euler path
  // and every figure before them unchanged); TMR NACA 0012 at M 0.15 needs both:
  // low_mach_roe: Rieper's LM-Roe dissipation on the fine level's interior faces (cfd/flux.h);
  // limiter false: unlimited MUSCL (Fromm) on the fine level (the coarse levels are first
  // order), for flow without shocks (van Albada clips smooth extrema and stretched gradients).
  bool low_mach_roe = false;
  bool limiter = true;
  double lusgs_omega = 1.5;   // implicit operator's spectral radius scaling (>= 1)
  double cfl_start = 5.0;     // pseudo-time CFL ramp: cfl_start * growth^it up to cfl_max
  double cfl_max = 200.0;
  double cfl_growth = 1.05;
  bool wall_is_farfield = false;  // replaces the wall by a far-field boundary (GCL tests)
  // Far-field free stream corrected by the compressible point vortex of the current lift
  // (circulation C_L M / 2 at the quarter chord), so a 20-chord far field acts like a
  // distant one.
  bool farfield_vortex = true;
  // Multigrid (FAS, first-order coarse levels, LU-SGS smoother): levels including the fine
  // grid (1: single grid), each coarsening halving ni and nj while they stay even and
  // ni >= 16, nj >= 4; cycles per pseudo-iteration level (1: V cycle, 2: W cycle).
  int multigrid_levels = 6;
  int multigrid_cycle = 1;
};

struct Coefficients {
  double cl = 0.0, cd = 0.0;  // wind axes (free-stream direction)
  double cd_pressure = 0.0, cd_friction = 0.0;  // cd = cd_pressure + cd_friction (Euler: no friction)
  double cm = 0.0;            // about (x_moment, 0), nose up
  double cm_pivot = 0.0;      // about the pitch axis (x_pivot, 0), nose up
  double ch = 0.0;            // hinge moment about (x_hinge, 0), trailing edge down, / (q c^2)
  double fx = 0.0, fy = 0.0;  // force on the body, inertial axes, / (q c)
};

struct SteadyOptions {
  int max_iterations = 3000;     // multigrid cycles
  double residual_drop = 1e-6;  // stop when the density residual fell by this factor
  int progress_every = 50;
  // Called every progress_every iterations: iteration, residual drop so far, C_L.
  std::function<void(int, double, double)> progress;
};

struct SteadyResult {
  int iterations = 0;
  double residual_drop = 1.0;  // final / initial density residual (the convergence test)
  // final / largest density residual: the same from an impulsive start; from a state that is
  // nearly the solution (the free stream past a flat plate) the first residual is tiny and the
  // drop from it says nothing.
  double peak_drop = 1.0;
  bool converged = false;
};

struct StepOptions {
  int max_subiterations = 30;
  double subiteration_drop = 1e-2;  // pseudo-time residual drop per physical step
  double cfl = 100.0;
};

struct StepResult {
  int subiterations = 0;
  double residual_drop = 1.0;
};

// Non-dimensional free-stream viscosity mu_inf = M / Re (rho_inf = a_inf = c = 1).
inline double freestream_viscosity(const FlowConditions& f) { return f.mach / f.reynolds; }

struct SurfacePoint {
  double x = 0.0, y = 0.0;  // body frame (chords)
  double cp = 0.0;
  double cf = 0.0;     // skin friction tau_w / q_inf, signed along the surface direction of i (0: Euler)
  double yplus = 0.0;  // of the first cell centre (0: Euler)
};

class EulerSolver {
 public:
  EulerSolver(OGrid grid, const FlowConditions& flow, const SolverOptions& options = {});
  ~EulerSolver();

  // The undeformed grid (with a moved-surface flap the solver's own deforms about the hinge).
  const OGrid& grid() const { return grid_; }
  FlapModel flap_model() const { return moved_flap_ ? FlapModel::moved_surface : FlapModel::transpiration; }
  const FlowConditions& flow() const { return flow_; }
  const SolverOptions& options() const { return options_; }
  int num_cells() const { return grid_.num_cells(); }
  int threads() const { return pool_->size(); }
  int multigrid_levels() const { return static_cast<int>(levels_.size()); }

  // Uniform free stream everywhere, motion m, time 0.
  void reset_to_freestream(const Motion& m = {});
  // Sets the conserved variables of every cell (4 per cell, as conserved()) at motion m and
  // time 0, history steady, and evaluates the fluxes and coefficients (tests, restarts).
  // Throws std::invalid_argument for a wrong size.
  void set_state(const std::vector<double>& U, const Motion& m = {});
  // Face fluxes (inviscid minus viscous, times face length, 4 components) of the last fine
  // flux evaluation: i-face (i, j) between cells i-1 and i, j-face (i, j) between j-1 and j.
  const double* face_flux_i(int i, int j) const { return &levels_[0]->Fi[4 * (j * (grid_.ni + 1) + i)]; }
  const double* face_flux_j(int i, int j) const { return &levels_[0]->Fj[4 * (j * grid_.ni + i)]; }
  // Converges the current state to steady flow with the grid held at (or moving with the
  // constant velocities of) m. Resets the time history: the flow is taken as steady so far.
  SteadyResult solve_steady(const SteadyOptions& opts, const Motion& m = {});

  // Dual time stepping: one BDF2 physical step of length dt to the motion m (at t + dt).
  // advance() replaces the current state; advance_into_next() writes a separate next state
  // that commit_next() swaps in (the current state and its coefficients stay untouched).
  StepResult advance(double dt, const Motion& m, const StepOptions& opts);
  StepResult advance_into_next(double dt, const Motion& m, const StepOptions& opts);
  void commit_next();

  // One checkpoint of the current state, for rollback (strong coupling): the next state is a
  // function of the current one only, so restoring it repeats a step exactly.
  // prepare_checkpoint() allocates the slot; save and restore copy without allocating.
  void prepare_checkpoint();
  void save_checkpoint();
  void restore_checkpoint();

  double time() const { return cur_->t; }
  const Motion& motion() const { return cur_->motion; }
  // Coefficients of the current state (computed when it was produced).
  const Coefficients& coefficients() const { return cur_->coef; }
  // Conserved variables of cell (i, j): rho, rho u, rho v, E.
  const double* conserved(int i, int j) const { return &cur_->U[4 * (j * grid_.ni + i)]; }

  std::vector<SurfacePoint> surface_cp() const;
  // The Spalart-Allmaras variable nu_tilde of cell (i, j) (rans-sa only).
  double nu_tilde(int i, int j) const { return cur_->N[j * grid_.ni + i]; }
  // Exact distance of the centre of cell (i, j) to the polygonal wall, body frame (viscous
  // models only).
  double wall_distance(int i, int j) const { return wall_distance_[j * grid_.ni + i]; }
  // Columns x_over_c, y_over_c, Cp, Cf, yplus (Cf and yplus 0 for Euler).
  // Throws std::runtime_error if the file cannot be written.
  void write_cp_csv(const std::filesystem::path& path) const;
  void write_vtk(const std::filesystem::path& path) const;

  // One flux evaluation and residual norm of the current state (benchmarks, tests).
  double residual_norm();
  // One steady pseudo-time iteration (a multigrid cycle; one LU-SGS iteration with a single
  // level) on the current state at the given CFL, returning the residual norm before it.
  double steady_cycle(double cfl);
  // Maximum |U - U_inf| over all cells and components (free-stream preservation tests).
  double max_deviation_from_freestream() const;

 private:
  struct FlowState {
    std::vector<double> U, Un, Unm1;  // current iterate and the two previous time levels
    std::vector<double> wall_p;       // wall pressure per wall face (for C_p)
    std::vector<double> N, Nn, Nnm1;  // nu_tilde per cell and time level (rans-sa; else empty)
    std::vector<double> wall_cf, wall_yplus;  // per wall face (viscous models; else empty)
    Motion motion;
    Coefficients coef;
    double t = 0.0;
    double dt_prev = 0.0;  // the previous step's dt (0: history is steady)
    double delta_nm1 = 0.0;  // the flap's deflection at the time level before `motion`'s
    double circulation = 0.0;  // far-field vortex strength of this state
  };
  // The physical-time term of the dual-time residual (dt <= 0: steady).
  struct TimeTerm {
    double dt = 0.0;
    bool bdf2 = true;
    const double* Un = nullptr;
    const double* Unm1 = nullptr;
    const double* Nn = nullptr;  // nu_tilde's history (rans-sa)
    const double* Nnm1 = nullptr;
  };
  // One multigrid level: its grid, metrics at the current motion and work arrays. Coarse
  // levels (first order) also hold their FAS state.
  struct Level {
    OGrid grid;
    int chunks = 1, order = 2, sx = 0;
    std::vector<double> W;               // primitives with two ghost layers, 4 per cell
    std::vector<double> Fi, Fj;          // face fluxes (times length), 4 per face
    std::vector<double> lam_i, lam_j;    // spectral radius times length per face
    std::vector<double> dU, diag, R, chunk_norm;
    std::vector<double> nxi, nyi, vgi, nxj, nyj, vgj;  // rotated normals, grid normal speed
    std::vector<double> wall_nx, wall_ny, wall_vbn;    // transpiration normal, wall speed
    std::vector<double> wall_x, wall_y;                // inertial wall face midpoints
    std::vector<char> on_flap;
    std::vector<double> vortex_x, vortex_y;            // far-field velocity per unit circulation
    std::vector<double> U, U0, Un, Unm1, forcing;      // coarse levels only
    // Viscous models only. pos: body-frame centres in W's layout (ghost centres mirrored
    // about the boundary face's line); gw: least-squares gradient weights, 2 per neighbour
    // (west, east, south, north) per cell; G: cell gradients of u, v, theta (inertial axes);
    // geo_i, geo_j: per face the body-frame unit vector between the two centres, 1 / its
    // length, its normal projection and the face midpoint's offset from the centres' midpoint;
    // mut per cell (fine level: from nu_tilde; coarse levels: frozen at the restricted fine
    // value); wall_fv: viscous momentum flux times length per wall face; wall_ux, wall_uy:
    // the no-slip wall velocity per wall face.
    std::vector<double> pos, gw, G, geo_i, geo_j, mut, wall_fv, wall_ux, wall_uy;
    double cos_t = 1.0, sin_t = 0.0;  // the grid's rotation at the current motion
    // Flap as a moved surface only: the deformation of this level's undeformed nodes, the
    // deflection its metrics are for; in a physical step (moving_volumes) the nodes and cell
    // areas at the two earlier time levels, the grid's normal speed from the deformation per
    // face (swept areas, BDF2 form); the body-frame deformation velocity of each wall face.
    std::unique_ptr<FlapDeformation> deform;
    double geometry_delta = 0.0;
    bool moving_volumes = false;
    std::vector<double> xn, yn, xnm1, ynm1, area_n, area_nm1, vdef_i, vdef_j, wall_dvx, wall_dvy;
  };
  // The time levels a physical step's deforming grid moves through.
  struct FlapStep {
    double dt = 0.0;
    bool bdf2 = true;
    double delta_n = 0.0, delta_nm1 = 0.0;
  };

  void make_level(OGrid grid, int order);
  // The grid at motion m: with a moved-surface flap its deformed metrics, and in a physical
  // step (step non-null) the deformation's face speeds and earlier areas; then the rigid motion.
  void set_motion(const Motion& m, const FlapStep* step = nullptr);
  // Deforms level L to m.delta (metrics recomputed only if it changed, returned true) and sets
  // its deformation velocities; throws std::invalid_argument if the deflection folds a cell.
  bool update_flap_geometry(Level& L, const Motion& m, const FlapStep* step);
  void set_level_motion(Level& L, const Motion& m);
  FlapDeformationSpec flap_spec() const;
  // The body-frame nodes of the fine grid at the current state's deflection (surface and
  // VTK output; the levels may hold the next state's geometry).
  void current_nodes(std::vector<double>& x, std::vector<double>& y) const;
  void evaluate_fluxes(Level& L, const double* U);
  void make_viscous_geometry(Level& L);
  void viscous_fluxes(Level& L);
  void compute_wall_distance();
  // One scalar LU-SGS iteration of the SA equation on the fine level with the velocities of
  // its last flux evaluation (loosely coupled); returns max |nu_tilde| / nu_inf after it
  // (infinite if not finite).
  double turbulence_iteration(double* N, const TimeTerm& tt, double cfl);
  void check_turbulence(const char* where, int iteration) const;
  void assemble_residual(const Level& L, const double* U, const TimeTerm& tt, const double* forcing, double* R);
  // One LU-SGS pseudo-time iteration on U; returns the residual norm before the update.
  double implicit_iteration(Level& L, double* U, const TimeTerm& tt, const double* forcing, double cfl);
  // One FAS multigrid cycle from level l (a single LU-SGS iteration with one level).
  double cycle(int l, double* U, const TimeTerm& tt, const double* forcing, double cfl);
  void restrict_average(const Level& fine, const double* Uf, Level& coarse, double* Uc) const;
  void restrict_history(const FlowState& s);
  void compute_coefficients(FlowState& s) const;
  StepResult run_dual_time(FlowState& next, double dt, const Motion& m, const StepOptions& opts);
  void freestream(double* u4) const;

  OGrid grid_;
  FlowConditions flow_;
  SolverOptions options_;
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<FlowState> cur_, next_, checkpoint_;
  std::vector<std::unique_ptr<Level>> levels_;
  double circulation_ = 0.0;  // of the far-field vortex, from the last fine-level fluxes
  // Viscous models.
  bool viscous_ = false, turbulent_ = false, moved_flap_ = false;
  double mu_inf_ = 0.0, nu_tilde_inf_ = 0.0;
  double* nut_ = nullptr;  // nu_tilde of the state being iterated (fine-level mu_t)
  std::vector<double> wall_distance_, wall_boxes_, nu_lam_, sa_coef_, sa_dN_, sa_diag_, sa_chunk_max_;
  double sa_worst_ = 0.0;  // max |nu_tilde| / nu_inf after the last turbulence iteration
};

}  // namespace aeroblocks::cfd
