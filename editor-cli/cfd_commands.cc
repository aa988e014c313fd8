// `aeroblocks cfd steady` and `aeroblocks cfd pitch`: the CFD solver on its own (Euler, or a
// viscous model on a wall-resolved grid).

#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cfd/cases.h"
#include "cfd/grid_quality.h"
#include "cfd/viscous_inputs.h"
#include "editor-cli/commands.h"
#include "editor-cli/plot_output.h"
#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"

namespace aeroblocks::cli {
namespace {

struct CommonOptions {
  std::string airfoil = "naca0012";
  std::string grid = "160x64";
  double farfield = 20.0;
  double gamma = 1.4;
  double mach = 0.0;
  int threads = 0;
  int multigrid = 6;
  // Flow model and wall-resolved grid; the options, to tell "given" from the default.
  std::string model = "euler";
  double reynolds = 0.0;
  double temperature = 300.0;
  double yplus = 0.0;
  double wall_spacing = 0.0;
  double clustering = 0.0;
  bool wall_normal_start = false;
  // Low-Mach accuracy (docs/rans.md, "What was wrong"): LM-Roe and unlimited MUSCL.
  bool low_mach_roe = false;
  bool no_limiter = false;
  std::string flap;  // empty: by model (transpiration for euler, moved-surface for the viscous ones)
  CLI::Option *reynolds_opt = nullptr, *temperature_opt = nullptr, *yplus_opt = nullptr, *wall_spacing_opt = nullptr;
};

void add_common(CLI::App* cmd, CommonOptions& o) {
  cmd->add_option("--airfoil", o.airfoil, "a Selig or Lednicer coordinate file (an existing file wins), or a NACA 4-digit designation (naca0012)")
      ->capture_default_str();
  cmd->add_option("--grid", o.grid, "cells around x cells outwards, e.g. 160x64")->capture_default_str();
  cmd->add_option("--farfield", o.farfield, "far-field radius in chords")->capture_default_str();
  cmd->add_option("--gamma", o.gamma, "ratio of specific heats")->capture_default_str();
  cmd->add_option("--mach", o.mach, "free-stream Mach number")->required();
  cmd->add_option("--threads", o.threads, "solver threads (0: all cores)")->capture_default_str();
  cmd->add_option("--multigrid", o.multigrid, "maximum multigrid levels (1: single grid)")->capture_default_str();
  cmd->add_option("--model", o.model, "flow model: euler (inviscid), rans-sa (Spalart-Allmaras RANS) or laminar (Navier-Stokes); the viscous ones need --reynolds")
      ->capture_default_str();
  o.reynolds_opt = cmd->add_option("--reynolds", o.reynolds,
                                   "chord Reynolds number rho V c / mu of the free stream (viscous models; with euler "
                                   "only to size a --yplus grid)");
  o.temperature_opt = cmd->add_option("--temperature", o.temperature,
                                      "free-stream static temperature (K) for Sutherland's law (viscous models; default 300)");
  o.yplus_opt = cmd->add_option("--yplus", o.yplus,
                                "wall-resolved grid: first-cell y+ at mid-chord from the flat-plate c_f (viscous default 1)");
  o.wall_spacing_opt = cmd->add_option("--wall-spacing", o.wall_spacing,
                                       "first cell height at mid-chord, chords (0: pi/(2 ni); instead of --yplus)");
  cmd->add_flag("--wall-normal-start", o.wall_normal_start,
                "wall-resolved grids: start the grid lines along the wall normal (orthogonal wall cells; for sections "
                "whose first cells fold otherwise; costs accuracy on NACA 0012, docs/rans.md)");
  cmd->add_flag("--low-mach-roe", o.low_mach_roe,
                "Rieper's low-Mach Roe dissipation on the fine grid (accurate at M below about 0.3; off: Roe's, "
                "as every figure before it)");
  cmd->add_flag("--no-limiter", o.no_limiter,
                "unlimited MUSCL on the fine grid, for flow without shocks (van Albada clips smooth extrema)");
  cmd->add_option("--flap", o.flap,
                  "the flap: transpiration (the wall stays, the flow is turned; euler only) or moved-surface (the grid "
                  "deforms about the hinge at x/c 0.75); default transpiration for euler, moved-surface for the viscous "
                  "models");
  cmd->add_option("--clustering", o.clustering,
                  "tangential clustering a in (-1, 1): wall spacing at both edges (and across the wake) times 1 - a")
      ->capture_default_str();
}

bool given(const CLI::Option* opt) { return opt && opt->count() > 0; }

cfd::FlowModel flow_model(const CommonOptions& o) {
  try {
    return cfd::parse_flow_model(o.model);
  } catch (const std::invalid_argument& e) {
    throw InputError(ErrorLocation{"", "", "--model"}, e.what());
  }
}

// The viscous options' checks (docs/cfd.md, "Viscous flow: grids and options"): nothing given
// is silently ignored, so the Euler model refuses a Reynolds number or temperature it would
// not use (a Reynolds number with --yplus sizes the grid of an Euler comparison).
void check_viscous(const CommonOptions& o) {
  auto positive = [](const char* field, double v, const std::string& what) {
    if (!(v > 0.0 && std::isfinite(v)))
      throw InputError(ErrorLocation{"", "", field}, "expected " + what + ", finite and > 0, got " + significant(v, 6));
  };
  if (given(o.reynolds_opt)) positive("--reynolds", o.reynolds, "the chord Reynolds number rho V c / mu");
  if (given(o.temperature_opt)) positive("--temperature", o.temperature, "the free-stream static temperature in K");
  if (given(o.yplus_opt)) positive("--yplus", o.yplus, "the first cell's y+");
  if (given(o.wall_spacing_opt) && !(o.wall_spacing >= 0.0 && std::isfinite(o.wall_spacing)))
    throw InputError(ErrorLocation{"", "", "--wall-spacing"},
                     "expected a first cell height in chords, finite and >= 0, got " + significant(o.wall_spacing, 6));
  static const cfd::ViscousInputNames names{"--reynolds", "--temperature", "--yplus", "--wall-spacing",
                                            "--model rans-sa", "--reynolds 6e6"};
  const cfd::ViscousInputs inputs{flow_model(o), given(o.reynolds_opt), given(o.temperature_opt), given(o.yplus_opt),
                                  given(o.wall_spacing_opt)};
  if (const auto problem = cfd::viscous_input_problem(inputs, names))
    throw InputError(ErrorLocation{"", "", problem->field}, problem->message);
}

cfd::FlowConditions flow_conditions(const CommonOptions& o, double alpha) {
  cfd::FlowConditions f;
  f.mach = o.mach;
  f.alpha_deg = alpha;
  f.gamma = o.gamma;
  f.model = flow_model(o);
  if (f.model != cfd::FlowModel::euler) {
    f.reynolds = o.reynolds;
    if (given(o.temperature_opt)) f.temperature = o.temperature;
  }
  return f;
}

// y+ of the grid: the option, or 1 for viscous models without --wall-spacing, or off.
double yplus_target(const CommonOptions& o) {
  if (given(o.yplus_opt)) return o.yplus;
  if (flow_model(o) != cfd::FlowModel::euler && !given(o.wall_spacing_opt)) return 1.0;
  return 0.0;
}

cfd::OGrid build_grid(const CommonOptions& o) {
  cfd::GridSpec spec;
  char x = 0;
  std::istringstream in(o.grid);
  if (!(in >> spec.ni >> x >> spec.nj) || (x != 'x' && x != 'X') || !in.eof())
    throw InputError(ErrorLocation{"", "", "--grid"}, "expected NIxNJ such as 160x64, got '" + o.grid + "'");
  spec.farfield_radius = o.farfield;
  spec.wall_spacing = o.wall_spacing;
  if (!(std::abs(o.clustering) < 1.0))
    throw InputError(ErrorLocation{"", "", "--clustering"}, "expected a tangential clustering in (-1, 1), got " +
                                                                significant(o.clustering, 6));
  spec.tangential_clustering = o.clustering;
  spec.wall_normal_start = o.wall_normal_start;
  spec.yplus = yplus_target(o);
  if (spec.yplus > 0.0) spec.reynolds = o.reynolds;
  cfd::Airfoil airfoil;
  try {
    airfoil = cfd::Airfoil::from_spec(o.airfoil);
  } catch (const std::invalid_argument& e) {
    throw InputError(ErrorLocation{"", "", "--airfoil"}, e.what());
  }
  try {
    return cfd::make_ogrid(airfoil, spec);
  } catch (const cfd::WallResolutionError& e) {
    const auto& L = e.layout;
    throw InputError(ErrorLocation{"", "", "--grid"},
                     cfd::wall_resolution_shortfall(spec, L) + ": give --grid " + std::to_string(spec.ni) + "x" +
                         std::to_string(L.nj_needed) + " or more cells outwards, or a larger --yplus");
  } catch (const std::invalid_argument& e) {
    throw InputError(ErrorLocation{"", "", given(o.yplus_opt) ? "--yplus" : "--grid"}, e.what());
  }
}

// The grid numbers that matter for a viscous run, printed before it (cfd/grid_quality.h).
void print_grid_report(const cfd::OGrid& g, const CommonOptions& o) {
  const cfd::GridQuality q = cfd::grid_quality(g);
  const double yplus = yplus_target(o);
  std::printf("first cell  %.3g to %.3g chords", q.first_height_min, q.first_height_max);
  if (yplus > 0.0)
    std::printf(" (mid-chord %.3g: y+ %g at Re %g by the flat-plate c_f)\n", g.wall_spacing, yplus, o.reynolds);
  else
    std::printf(" (mid-chord %.3g)\n", g.wall_spacing);
  std::printf("stretching  %.4f design (%s), %.4f max (i %d, j %d)\n", g.stretching,
              g.wall_resolved ? "cell heights at mid-chord" : "mu steps", q.max_stretching, q.max_stretching_i,
              q.max_stretching_j);
  std::printf("aspect      %.4g max (i %d, j %d)\n", q.max_aspect_ratio, q.max_aspect_i, q.max_aspect_j);
  std::printf("wall angle  %.2f deg min (i %d)\n", q.min_wall_angle_deg, q.min_wall_angle_i);
  std::printf("tangential  %.3f max (wall faces %d, %d)\n", q.max_tangential_ratio, q.max_tangential_i,
              (q.max_tangential_i + 1) % g.ni);
  std::fflush(stdout);
}

std::string flow_text(const cfd::FlowConditions& f) {
  char buf[160];
  if (f.model == cfd::FlowModel::euler) return "euler (inviscid)";
  std::snprintf(buf, sizeof buf, "%s, Re %g, T %g K", cfd::flow_model_name(f.model), f.reynolds, f.temperature);
  return buf;
}

// "0.12 to 1.05 (first cell centres)", or "- (inviscid)" when every y+ is 0 (Euler).
std::string yplus_range(const std::vector<cfd::SurfacePoint>& surface) {
  double lo = 1e300, hi = 0.0;
  for (const auto& p : surface) lo = std::min(lo, p.yplus), hi = std::max(hi, p.yplus);
  if (surface.empty() || hi == 0.0) return "- (inviscid)";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3g to %.3g (first cell centres)", lo, hi);
  return buf;
}

void check_flow(const CommonOptions& o) {
  if (!(o.mach > 0.0 && o.mach < 0.95))
    throw InputError(ErrorLocation{"", "", "--mach"}, "expected a subsonic free stream, 0 < M < 0.95");
  if (!(o.gamma > 1.0 && o.gamma <= 1.67))
    throw InputError(ErrorLocation{"", "", "--gamma"}, "expected 1 < gamma <= 1.67");
  if (o.threads < 0) throw InputError(ErrorLocation{"", "", "--threads"}, "expected 0 or more");
  if (o.multigrid < 1) throw InputError(ErrorLocation{"", "", "--multigrid"}, "expected 1 or more");
}

cfd::SolverOptions solver_options(const CommonOptions& o) {
  cfd::SolverOptions s;
  s.threads = o.threads;
  s.multigrid_levels = o.multigrid;
  s.low_mach_roe = o.low_mach_roe;
  s.limiter = !o.no_limiter;
  if (!o.flap.empty()) {
    try {
      s.flap = cfd::parse_flap_model(o.flap);
    } catch (const std::invalid_argument& e) {
      throw InputError(ErrorLocation{"", "", "--flap"}, e.what());
    }
    if (const std::string problem = cfd::flap_model_problem(flow_model(o), s.flap); !problem.empty())
      throw InputError(ErrorLocation{"", "", "--flap"}, problem);
  }
  return s;
}

// Output names from the case, so that two cases do not overwrite each other's files:
// naca0012 at M 0.8, alpha 1.25 -> "naca0012_M0.8_a1.25".
std::string case_stem(const CommonOptions& o, const std::string& rest) {
  std::string airfoil = std::filesystem::path(o.airfoil).stem().string();
  for (char& c : airfoil)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return airfoil + "_M" + significant(o.mach, 6) + rest;
}

std::string format_shocks(const std::vector<double>& xs) {
  if (xs.empty()) return "none";
  std::ostringstream out;
  out.precision(3);
  for (std::size_t k = 0; k < xs.size(); ++k) out << (k ? ", " : "") << std::fixed << xs[k];
  return out.str();
}

// -C_p against x/c (the aerodynamicists' way up: suction up), upper and lower surfaces apart.
plot::Figure cp_figure(const std::vector<cfd::SurfacePoint>& surface, const CommonOptions& o, double alpha) {
  plot::Series upper{"upper surface", {}, {}, ""}, lower{"lower surface", {}, {}, ""};
  const cfd::SurfaceSides sides = cfd::split_at_leading_edge(surface);
  for (auto [points, series] : {std::pair{&sides.upper, &upper}, std::pair{&sides.lower, &lower}})
    for (const auto& p : *points) {
      series->x.push_back(p.x);
      series->y.push_back(-p.cp);
    }
  plot::Figure f;
  char title[160];
  std::snprintf(title, sizeof title, "%s, M %g, alpha %g deg: surface pressure", o.airfoil.c_str(), o.mach, alpha);
  f.title = title;
  f.x_label = "x/c";
  f.panels.push_back({"", "-C_p", {upper, lower}, {}, {}});
  return f;
}

// C_L and C_M against alpha over every cycle (the loops), the last cycle drawn apart.
plot::Figure pitch_figure(const std::vector<cfd::PitchSample>& samples, const cfd::PitchCaseSpec& spec) {
  const std::size_t per = static_cast<std::size_t>(spec.steps_per_cycle);
  const std::size_t last = samples.size() > per ? samples.size() - per - 1 : 0;
  plot::Series cl_all{"all cycles", {}, {}, "#9a9a9a"}, cl_last{"last cycle", {}, {}, ""};
  plot::Series cm_all{"all cycles", {}, {}, "#9a9a9a"}, cm_last{"last cycle", {}, {}, ""};
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto& s = samples[k];
    cl_all.x.push_back(s.alpha_deg), cl_all.y.push_back(s.cl);
    cm_all.x.push_back(s.alpha_deg), cm_all.y.push_back(s.cm);
    if (k >= last) {
      cl_last.x.push_back(s.alpha_deg), cl_last.y.push_back(s.cl);
      cm_last.x.push_back(s.alpha_deg), cm_last.y.push_back(s.cm);
    }
  }
  plot::Figure f;
  char title[160];
  std::snprintf(title, sizeof title, "forced pitch: M %g, alpha = %g + %g sin(omega t) deg, k %g", spec.mach,
                spec.alpha_mean_deg, spec.amplitude_deg, spec.reduced_frequency);
  f.title = title;
  f.x_label = "alpha [deg]";
  f.panels.push_back({"lift", "C_L", {cl_all, cl_last}, {}, {}});
  f.panels.push_back({"moment about the pivot", "C_M", {cm_all, cm_last}, {}, {}});
  return f;
}

void run_steady(const CommonOptions& o, double alpha, std::optional<double> alpha_from, double delta_deg,
                double x_moment, int iterations, double drop, const std::string& cp_file, const std::string& vtk_file,
                bool no_plot) {
  check_flow(o);
  check_viscous(o);
  if (!(std::abs(delta_deg) <= 30.0))
    throw InputError(ErrorLocation{"", "", "--delta"},
                     "expected a flap deflection in deg, trailing edge down, within +/-30, got " + significant(delta_deg, 6));
  if (alpha_from && !std::isfinite(*alpha_from))
    throw InputError(ErrorLocation{"", "", "--alpha-from"},
                     "expected the angle of attack (deg) to start the continuation from, finite, got " +
                         significant(*alpha_from, 6));
  if (!(x_moment >= 0.0 && x_moment <= 1.0))
    throw InputError(ErrorLocation{"", "", "--moment-axis"}, "expected a chord fraction in [0, 1]");
  const auto t0 = std::chrono::steady_clock::now();
  cfd::SolverOptions so = solver_options(o);
  so.x_moment = x_moment;
  // With --alpha-from the free stream is at the start incidence and the grid is pitched by the
  // difference (the coefficients are in wind axes, the surface in the body frame, as for alpha).
  const double alpha0 = alpha_from.value_or(alpha);
  const cfd::FlowConditions flow = flow_conditions(o, alpha0);
  cfd::OGrid grid = build_grid(o);
  print_grid_report(grid, o);
  std::unique_ptr<cfd::EulerSolver> solver_ptr;
  try {
    solver_ptr = std::make_unique<cfd::EulerSolver>(std::move(grid), flow, so);
  } catch (const std::invalid_argument& e) {
    throw InputError(ErrorLocation{"", "", "--model"}, e.what());
  }
  cfd::EulerSolver& solver = *solver_ptr;
  cfd::SteadyOptions opts;
  opts.max_iterations = iterations;
  opts.residual_drop = drop;
  const bool progress = interactive_terminal();
  if (progress)
    opts.progress = [](int it, double res, double cl) {
      std::fprintf(stderr, "\r  cycle %5d  residual %.2e  C_L %+.5f ", it, res, cl);
      std::fflush(stderr);
    };
  cfd::ContinuationResult run;
  try {
    // Without --alpha-from the start is alpha itself: one solve.
    run = cfd::solve_steady_continued(solver, opts, alpha, cfd::kContinuationStepDeg,
                                      [&](int, double a, const cfd::SteadyResult& step) {
                                        if (!alpha_from) return;
                                        if (progress) std::fprintf(stderr, "\r%60s\r", "");
                                        std::fprintf(stderr, "continuation: alpha %g deg, C_L %.5f, %d cycles, drop %.2e\n",
                                                     a, solver.coefficients().cl, step.iterations, step.residual_drop);
                                      },
                                      delta_deg * M_PI / 180.0);
  } catch (const std::invalid_argument& e) {  // a deflection that folds the deformed grid
    throw InputError(ErrorLocation{"", "", "--delta"}, e.what());
  } catch (const std::runtime_error& e) {
    throw RunError(e.what());
  }
  if (progress) std::fprintf(stderr, "\r%60s\r", "");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& c = solver.coefficients();
  const auto shocks = cfd::find_shocks(solver.surface_cp(), o.mach, o.gamma);
  std::printf("airfoil     %s\n", cfd::Airfoil::from_spec(o.airfoil).name().c_str());
  std::printf("grid        %d x %d = %d cells, far field %g chords, %d multigrid levels\n", solver.grid().ni,
              solver.grid().nj, solver.num_cells(), o.farfield, solver.multigrid_levels());
  std::printf("flow        M %g, alpha %g deg, gamma %g, %s\n", o.mach, alpha, o.gamma, flow_text(flow).c_str());
  if (alpha_from)
    std::printf("continued   from alpha %g deg in %d step%s of at most %g deg\n", alpha0, run.steps,
                run.steps == 1 ? "" : "s", cfd::kContinuationStepDeg);
  std::printf("C_L         %.5f\n", c.cl);
  std::printf("C_D         %.5f (pressure %.5f, friction %.5f)\n", c.cd, c.cd_pressure, c.cd_friction);
  std::printf("C_M         %.5f (about x/c = %g, nose up)\n", c.cm, x_moment);
  if (delta_deg != 0.0)
    std::printf("flap        %g deg (trailing edge down, %s), C_H %.5f (about x/c = %g, / q c^2)\n", delta_deg,
                cfd::flap_model_name(solver.flap_model()), c.ch, so.x_hinge);
  std::printf("cells       %d\n", solver.num_cells());
  std::printf("iterations  %d\n", run.cycles);
  if (run.last.peak_drop < 0.99 * run.last.residual_drop)  // it rose above the first cycle's: say both
    std::printf("residual    %.3e drop (%s; %.3e from its peak)\n", run.last.residual_drop,
                run.last.converged ? "converged" : "not converged", run.last.peak_drop);
  else
    std::printf("residual    %.3e drop (%s)\n", run.last.residual_drop,
                run.last.converged ? "converged" : "not converged");
  std::printf("shocks      upper x/c %s; lower x/c %s\n", format_shocks(shocks.upper).c_str(),
              format_shocks(shocks.lower).c_str());
  std::printf("y+          %s\n", yplus_range(solver.surface_cp()).c_str());
  std::printf("time        %.2f s on %d threads\n", seconds, solver.threads());
  // Results come out as a CSV and a plot: the surface C_p (default out/cfd_steady_<case>_cp.csv) and
  // -C_p against x/c beside it, upper and lower surfaces.
  const std::string cp_path =
      cp_file.empty() ? "out/cfd_steady_" +
                            case_stem(o, "_a" + significant(alpha, 6) +
                                             (delta_deg != 0.0 ? "_d" + significant(delta_deg, 6) : std::string())) +
                            "_cp.csv"
                      : cp_file;
  try {
    const auto parent = std::filesystem::path(cp_path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    solver.write_cp_csv(cp_path);
    std::printf("C_p         %s\n", cp_path.c_str());
    if (!vtk_file.empty()) {
      solver.write_vtk(vtk_file);
      std::printf("field       %s\n", vtk_file.c_str());
    }
  } catch (const std::exception& e) {
    throw InputError(ErrorLocation{"", "", std::filesystem::exists(cp_path) ? "--vtk" : "--cp"}, e.what());
  }
  std::fflush(stdout);
  if (!no_plot) {
    const auto surface = solver.surface_cp();
    write_plot([&] { return cp_figure(surface, o, alpha); }, std::filesystem::path(cp_path).replace_extension(".png"),
               false, false);
  }
}

void run_pitch(const CommonOptions& o, const cfd::PitchCaseSpec& spec, const std::string& out_arg, bool no_plot) {
  const std::string out_file =
      out_arg.empty() ? "out/cfd_pitch_" +
                            case_stem(o, "_a" + significant(spec.alpha_mean_deg, 6) + "+-" + significant(spec.amplitude_deg, 6) +
                                             "_k" + significant(spec.reduced_frequency, 6)) +
                            ".csv"
                      : out_arg;
  check_flow(o);
  check_viscous(o);
  if (!(spec.reduced_frequency > 0.0)) throw InputError(ErrorLocation{"", "", "--k"}, "expected k > 0");
  if (spec.steps_per_cycle < 4) throw InputError(ErrorLocation{"", "", "--steps-per-cycle"}, "expected 4 or more");
  if (spec.cycles < 1) throw InputError(ErrorLocation{"", "", "--cycles"}, "expected 1 or more");
  const auto parent = std::filesystem::path(out_file).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  std::ofstream out(out_file);
  if (!out) throw InputError(ErrorLocation{"", "", "--out"}, "cannot write " + out_file);
  const bool progress = interactive_terminal();
  const cfd::OGrid grid = build_grid(o);
  print_grid_report(grid, o);
  const cfd::FlowConditions flow = flow_conditions(o, spec.alpha_mean_deg);
  cfd::PitchCaseResult r;
  try {
    r = cfd::run_pitch_case(grid, flow, spec, solver_options(o),
                            [&](int n, int steps, const cfd::PitchSample& s) {
                              if (progress) {
                                std::fprintf(stderr, "\r  step %5d/%d  alpha %+.3f  C_L %+.5f  sub %d ", n, steps,
                                             s.alpha_deg, s.cl, s.subiterations);
                                std::fflush(stderr);
                              }
                            });
  } catch (const std::invalid_argument& e) {
    throw InputError(ErrorLocation{"", "", "--model"}, e.what());
  } catch (const std::runtime_error& e) {
    throw RunError(e.what());
  }
  if (progress) std::fprintf(stderr, "\r%70s\r", "");
  // The last cycle: amplitudes of the loops.
  const int per = spec.steps_per_cycle;
  double cl_min = 1e300, cl_max = -1e300, cm_min = 1e300, cm_max = -1e300;
  for (std::size_t k = r.samples.size() - per; k < r.samples.size(); ++k) {
    cl_min = std::min(cl_min, r.samples[k].cl), cl_max = std::max(cl_max, r.samples[k].cl);
    cm_min = std::min(cm_min, r.samples[k].cm), cm_max = std::max(cm_max, r.samples[k].cm);
  }
  long sub = 0;
  for (const auto& s : r.samples) sub += s.subiterations;
  std::printf("case        M %g, alpha %g + %g sin(omega t) deg, k %g, pivot x/c %g\n", spec.mach, spec.alpha_mean_deg,
              spec.amplitude_deg, spec.reduced_frequency, spec.pivot);
  std::printf("flow        %s\n", flow_text(flow).c_str());
  std::printf("cells       %d\n", r.initial.cells);
  std::printf("steady      C_L %.5f, C_M %.5f, C_D %.5f (pressure %.5f, friction %.5f), %d cycles, drop %.2e\n",
              r.initial.coef.cl, r.initial.coef.cm, r.initial.coef.cd, r.initial.coef.cd_pressure,
              r.initial.coef.cd_friction, r.initial.run.iterations, r.initial.run.residual_drop);
  std::printf("steps       %d (%d per cycle), %.1f pseudo-time cycles per step\n", per * spec.cycles, per,
              static_cast<double>(sub) / (per * spec.cycles));
  std::printf("last cycle  C_L %.4f to %.4f (amplitude %.4f); C_M %.4f to %.4f (amplitude %.4f)\n", cl_min, cl_max,
              0.5 * (cl_max - cl_min), cm_min, cm_max, 0.5 * (cm_max - cm_min));
  std::printf("y+          %s, last state\n", yplus_range(r.surface).c_str());
  std::printf("time        %.1f s\n", r.seconds);
  out << "t,cycle,alpha_deg,CL,CM,subiterations,residual_drop\n";
  out.precision(10);
  for (const auto& s : r.samples)
    out << s.t << ',' << s.cycle << ',' << s.alpha_deg << ',' << s.cl << ',' << s.cm << ',' << s.subiterations << ','
        << s.residual_drop << '\n';
  out.close();
  if (!out) throw RunError("cannot write " + out_file);
  std::printf("history     %s\n", out_file.c_str());
  std::fflush(stdout);
  if (!no_plot) {
    write_plot([&] { return pitch_figure(r.samples, spec); }, std::filesystem::path(out_file).replace_extension(".png"),
               false, false);
  }
}

}  // namespace

void add_cfd_commands(CLI::App& app) {
  auto* cfd = app.add_subcommand("cfd", "2-D CFD of an airfoil, Euler or viscous (steady or forced pitching)");
  cfd->require_subcommand(1);

  auto common_steady = std::make_shared<CommonOptions>();
  auto alpha = std::make_shared<double>(0.0);
  auto x_moment = std::make_shared<double>(0.25);
  auto iterations = std::make_shared<int>(3000);
  auto drop = std::make_shared<double>(1e-6);
  auto cp = std::make_shared<std::string>();
  auto vtk = std::make_shared<std::string>();
  auto* steady = cfd->add_subcommand("steady", "steady flow: prints C_L, C_D, C_M, writes the surface C_p");
  add_common(steady, *common_steady);
  steady->add_option("--alpha", *alpha, "angle of attack (deg)")->required();
  auto alpha_from = std::make_shared<double>(0.0);
  auto* alpha_from_opt = steady->add_option(
      "--alpha-from", *alpha_from,
      "continuation: converge at this angle of attack (deg) first, then step to --alpha by at most 2.5 deg, each "
      "step converged (a start at high incidence can stall where the continued solution stays attached, docs/rans.md)");
  auto delta = std::make_shared<double>(0.0);
  steady->add_option("--delta", *delta,
                     "flap deflection (deg, trailing edge down; hinge at x/c 0.75), held steady (see --flap)")
      ->capture_default_str();
  steady->add_option("--moment-axis", *x_moment, "C_M reference point, x/c")->capture_default_str();
  steady->add_option("--iterations", *iterations, "maximum multigrid cycles")->capture_default_str();
  steady->add_option("--drop", *drop, "residual drop to converge to")->capture_default_str();
  auto steady_no_plot = std::make_shared<bool>(false);
  steady->add_option("--cp", *cp, "surface CSV file (x_over_c, y_over_c, Cp, Cf, yplus; default out/cfd_steady_<airfoil>_M<mach>_a<alpha>_cp.csv, its plot beside it)");
  steady->add_option("--vtk", *vtk, "VTK file of the flow field");
  steady->add_flag("--no-plot", *steady_no_plot, "write the C_p CSV only");
  steady->callback([=] {
    const std::optional<double> from = alpha_from_opt->count() ? std::optional<double>(*alpha_from) : std::nullopt;
    run_steady(*common_steady, *alpha, from, *delta, *x_moment, *iterations, *drop, *cp, *vtk, *steady_no_plot);
  });

  auto common_pitch = std::make_shared<CommonOptions>();
  auto spec = std::make_shared<cfd::PitchCaseSpec>();
  auto out = std::make_shared<std::string>();
  auto* pitch = cfd->add_subcommand("pitch", "forced pitching: C_L, C_M against alpha and time (AGARD CT5 defaults)");
  add_common(pitch, *common_pitch);
  pitch->add_option("--mean", spec->alpha_mean_deg, "mean angle of attack (deg)")->capture_default_str();
  pitch->add_option("--amplitude", spec->amplitude_deg, "pitch amplitude (deg)")->capture_default_str();
  pitch->add_option("--k", spec->reduced_frequency, "reduced frequency omega c / (2 V)")->capture_default_str();
  pitch->add_option("--pivot", spec->pivot, "pitch axis x/c (C_M is about it)")->capture_default_str();
  pitch->add_option("--steps-per-cycle", spec->steps_per_cycle, "physical time steps per cycle")->capture_default_str();
  pitch->add_option("--cycles", spec->cycles, "cycles to run")->capture_default_str();
  pitch->add_option("--subiterations", spec->step.max_subiterations, "maximum pseudo-time cycles per step")
      ->capture_default_str();
  pitch->add_option("--drop", spec->step.subiteration_drop, "pseudo-time residual drop per step")->capture_default_str();
  auto pitch_no_plot = std::make_shared<bool>(false);
  pitch->add_option("--out", *out, "CSV of t, cycle, alpha_deg, CL, CM per step (default out/cfd_pitch_<airfoil>_M<mach>_a<mean>+-<amplitude>_k<k>.csv, its plot beside it)");
  pitch->add_flag("--no-plot", *pitch_no_plot, "write the CSV only");
  pitch->callback([=] {
    spec->mach = common_pitch->mach;
    run_pitch(*common_pitch, *spec, *out, *pitch_no_plot);
  });
}

}  // namespace aeroblocks::cli
