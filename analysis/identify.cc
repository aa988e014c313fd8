#include "analysis/identify.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "analysis/point_map.h"
#include "runtime/core/errors.h"
#include "runtime/core/json_reader.h"
#include "runtime/core/number_text.h"
#include "runtime/core/params.h"
#include "runtime/core/registry.h"
#include "runtime/graph/compiler.h"
#include "runtime/sim/standalone_block.h"

namespace aeroblocks::analysis {

namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kCfdType = "aero.cfd_euler2d";

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// What every point shares: the block's flight condition and geometry, the source with the
// block's own sample_time removed (each point sets its physical step through `dt`).
struct Setup {
  std::shared_ptr<const DiagramSource> source;
  std::string block;
  int block_index = -1;
  double V = 0.0, rho = 0.0, mach = 0.0, q = 0.0, S = 0.0, c = 0.0, length = 0.0, tick = 1e-9;
};

// Overrides of one point: ours (threads 1, unless the user set them, for the points run in
// parallel) before the user's, then the motion's (the attitude of the initial steady solution
// is the motion's centre, 0; the step is the point's).
std::vector<Override> point_overrides(const Setup& s, const IdentifyOptions& o, double dt) {
  std::vector<Override> v;
  v.push_back({s.block + ".threads", "1"});
  v.insert(v.end(), o.overrides.begin(), o.overrides.end());
  v.push_back({s.block + ".theta0", "0"});
  v.push_back({s.block + ".h0", "0"});
  v.push_back({s.block + ".dt", override_number(dt)});
  return v;
}

// The motion of coordinate j: x = a sin(omega t) (omega = 0: a step to a held at t > 0).
struct Motion {
  int coordinate = 0;
  double a = 0.0, omega = 0.0;
  void at(double t, double& x, double& xdot, double& xddot) const {
    if (omega == 0.0) {
      x = t > 0.0 ? a : 0.0, xdot = 0.0, xddot = 0.0;
      return;
    }
    x = a * std::sin(omega * t);
    xdot = a * omega * std::cos(omega * t);
    xddot = -a * omega * omega * std::sin(omega * t);
  }
};

void run_point(const Setup& s, const IdentifyOptions& o, IdentifyPoint& p) {
  const auto t0 = Clock::now();
  Motion m;
  m.coordinate = p.coordinate;
  m.a = p.amplitude;
  // The step as a whole number of the diagram's ticks; omega follows from it, so that the
  // record holds whole periods (k then differs from the asked one by at most tick/dt).
  double dt;
  if (p.k > 0.0) {
    const double omega = p.k * s.V / s.length;
    dt = std::max(1.0, std::round(2.0 * M_PI / omega / o.steps_per_cycle / s.tick)) * s.tick;
    m.omega = 2.0 * M_PI / (o.steps_per_cycle * dt);
  } else {
    dt = std::max(1.0, std::round(o.static_step_chords * s.c / s.V / s.tick)) * s.tick;
  }
  p.dt = dt;
  const auto diagram = s.source->compile(point_overrides(s, o, dt));
  Block& block = *diagram->blocks[s.block_index].block;
  StandaloneBlock driver(block);
  const int in_q = block.input_index("q"), in_qdot = block.input_index("qdot"), in_flap = block.input_index("flap");
  const int out_q = block.output_index("Q");
  block.initialize();
  auto set_inputs = [&](double t) {
    double x, xdot, xddot;
    m.at(t, x, xdot, xddot);
    auto q = driver.input(in_q), qdot = driver.input(in_qdot), flap = driver.input(in_flap);
    std::fill(q.begin(), q.end(), 0.0);
    std::fill(qdot.begin(), qdot.end(), 0.0);
    std::fill(flap.begin(), flap.end(), 0.0);
    if (m.coordinate < 2) {
      q[m.coordinate] = x;
      qdot[m.coordinate] = xdot;
    } else {
      flap[0] = x, flap[1] = xdot, flap[2] = xddot;
    }
  };
  // One physical step to t: the inputs are the prescribed motion at the step's end, given as
  // such (the strong-coupling form of the block's update), so the grid is where the motion
  // puts it, not where a one-step prediction from t - dt would.
  auto step_to = [&](double t) {
    set_inputs(t);
    BlockContext ctx = driver.context(t, false);
    ctx.inputs_at_interval_end = true;
    block.discrete_update(ctx, driver.discrete_state());
    block.commit_discrete_update();
    driver.evaluate_outputs(t, false);
    ++p.steps;
  };
  set_inputs(0.0);
  driver.evaluate_outputs(0.0, false);
  const std::array<double, kForces> initial = {driver.output(out_q)[0], driver.output(out_q)[1]};
  // Natural force scales for a coefficient of one per unit amplitude (q S a, q S c a).
  const std::array<double, kForces> scale = {s.q * s.S * p.amplitude, s.q * s.S * s.c * p.amplitude};

  if (p.k == 0.0) {
    std::array<double, kForces> last = initial, change{};
    for (int n = 1; n <= o.static_max_steps; ++n) {
      step_to(n * dt);
      const auto out = driver.output(out_q);
      double worst = 0.0;
      for (int f = 0; f < kForces; ++f) {
        change[f] = std::abs(out[f] - last[f]) / scale[f];
        worst = std::max(worst, change[f]);
        last[f] = out[f];
      }
      if (n >= 3 && worst < o.static_tolerance) break;
    }
    for (int f = 0; f < kForces; ++f) {
      p.Q[f] = (last[f] - initial[f]) / (s.q * p.amplitude);
      // The last step's change relative to the settled response, or to 1e-3 of the natural
      // scale where the response is smaller (a plunge step, whose forces are round-off).
      p.residual[f] = change[f] * scale[f] / std::max(std::abs(last[f] - initial[f]), 1e-3 * scale[f]);
    }
  } else {
    const int total = o.steps_per_cycle * o.cycles;
    std::vector<double> t, y0, y1;
    t.reserve(total), y0.reserve(total), y1.reserve(total);
    for (int n = 1; n <= total; ++n) {
      step_to(n * dt);
      if (n > o.steps_per_cycle) {  // the first cycle is the transient
        t.push_back(n * dt);
        y0.push_back(driver.output(out_q)[0]);
        y1.push_back(driver.output(out_q)[1]);
      }
    }
    // x = a sin(omega t) = Re(-i a e^{i omega t}): Q = F_hat / (q x_hat).
    const Complex x_hat(0.0, -p.amplitude);
    const std::array<HarmonicFit, kForces> fits = {fit_first_harmonic(t, y0, m.omega), fit_first_harmonic(t, y1, m.omega)};
    for (int f = 0; f < kForces; ++f) {
      p.Q[f] = fits[f].amplitude / (s.q * x_hat);
      p.residual[f] = fits[f].residual;
    }
  }
  block.finish();
  p.ok = true;
  p.seconds = seconds_since(t0);
}

PointResult pack(const IdentifyPoint& p) {
  PointResult r;
  r.ok = p.ok;
  r.error = p.error;
  r.input_error = p.input_error;
  r.values = {p.Q[0].real(), p.Q[0].imag(), p.Q[1].real(), p.Q[1].imag(), p.residual[0], p.residual[1],
              static_cast<double>(p.steps), p.dt, p.seconds};
  return r;
}

void unpack(const PointResult& r, IdentifyPoint& p) {
  p.ok = r.ok;
  p.error = r.error;
  p.input_error = r.input_error;
  if (r.values.size() < 9) return;
  p.Q = {Complex(r.values[0], r.values[1]), Complex(r.values[2], r.values[3])};
  p.residual = {r.values[4], r.values[5]};
  p.steps = static_cast<int>(r.values[6]);
  p.dt = r.values[7];
  p.seconds = r.values[8];
}

double column_norm(const std::array<Complex, kForces>& a, const std::array<Complex, kForces>& b, double c) {
  // Q_theta is a moment: divided by the chord so that both rows weigh alike.
  return std::sqrt(std::norm(a[0] - b[0]) + std::norm((a[1] - b[1]) / c));
}

nlohmann::json read_reference(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return parse_json_text<nlohmann::json>(text.str(), path.string());
}

// Quasi-steady derivatives of aeroservo.quasi_steady_aero from Q(0) = Q0 and the slope
// Q1 = dQ/d(ik) at small k. That block's forces per unit q_dyn in the frequency domain are
//   Q(ik) = Ka/q + ik Ca/q + (ik)^2 Ma/q  (h, theta)     and   Kc/q + ik Cc/q  (delta), with
//   Ka/q = S [[0, -CL_a], [0, c CM_a]],  Kc/q = S [-CL_d; c CM_d],  Cc/q = S [-CL_dd; c CM_dd],
//   Ca/q = (2S/c) [[-CL_a, -(l CL_a + La (CL_ad + CL_q))], [c CM_a, c (l CM_a + La (CM_ad + CM_q))]].
// So CL_a, CM_a, CL_d, CM_d come from Q0; the pitch column's slope gives the sums CL_ad + CL_q
// and CM_ad + CM_q (written as CL_q, CM_q with the alpha-dot terms 0: at first order in k
// only the sums act); the flap column's slope gives CL_dd, CM_dd. The plunge column's slope
// is fixed by CL_a and CM_a in that model: it is reported as a consistency check.
void quasi_steady_derivatives(Identification& id) {
  const auto& k = id.options.k;
  std::array<std::array<double, kCoordinates>, kForces> q0{}, q1{};
  double kk = 0.0;
  for (std::size_t i = 0; i < k.size(); ++i) {
    if (k[i] == 0.0) {
      for (int f = 0; f < kForces; ++f)
        for (int j = 0; j < kCoordinates; ++j) q0[f][j] = id.Q[i][f][j].real();
    } else if (k[i] <= id.options.slope_k_max * (1.0 + 1e-12)) {
      kk += k[i] * k[i];
      for (int f = 0; f < kForces; ++f)
        for (int j = 0; j < kCoordinates; ++j) q1[f][j] += k[i] * id.Q[i][f][j].imag();
    }
  }
  for (auto& row : q1)
    for (double& v : row) v /= kk;
  const double S = id.S, c = id.c, l = id.l, La = id.length;
  const double cl_a = -q0[0][1] / S, cm_a = q0[1][1] / (S * c);
  std::string slope_ks;
  for (double v : k)
    if (v > 0.0 && v <= id.options.slope_k_max * (1.0 + 1e-12)) slope_ks += (slope_ks.empty() ? "" : ", ") + significant(v, 4);
  const std::string q0_text = "Q(0) (static step)";
  const std::string q1_text = "the slope of Im Q in k (least squares through 0 over k = " + slope_ks + ")";
  id.derivatives = {
      {"CL_alpha", cl_a, "-Q_h/theta at " + q0_text + " / S"},
      {"CM_alpha", cm_a, "Q_theta/theta at " + q0_text + " / (S c)"},
      {"CL_alphadot", 0.0, "not separable from CL_q at first order in k: their sum is in CL_q"},
      {"CM_alphadot", 0.0, "not separable from CM_q at first order in k: their sum is in CM_q"},
      {"CL_q", (-(c / (2.0 * S)) * q1[0][1] - l * cl_a) / La,
       "from Q_h/theta at " + q1_text + ": -(c/(2S) slope + l CL_alpha) / La (the sum CL_alphadot + CL_q)"},
      {"CM_q", (q1[1][1] / (2.0 * S) - l * cm_a) / La,
       "from Q_theta/theta at " + q1_text + ": (slope/(2S) - l CM_alpha) / La (the sum CM_alphadot + CM_q)"},
      {"CL_delta", -q0[0][2] / S, "-Q_h/delta at " + q0_text + " / S"},
      {"CM_delta", q0[1][2] / (S * c), "Q_theta/delta at " + q0_text + " / (S c)"},
      {"CL_deltadot", -q1[0][2] / S, "-Q_h/delta at " + q1_text + " / S"},
      {"CM_deltadot", q1[1][2] / (S * c), "Q_theta/delta at " + q1_text + " / (S c)"},
  };
  id.CL_alpha_from_plunge = -(c / (2.0 * S)) * q1[0][0];
  id.CM_alpha_from_plunge = q1[1][0] / (2.0 * S);
}

}  // namespace

HarmonicFit fit_first_harmonic(const std::vector<double>& t, const std::vector<double>& y, double omega) {
  const int n = static_cast<int>(t.size());
  if (n < 3 || y.size() != t.size()) throw InputError("a harmonic fit needs at least 3 samples, got " + std::to_string(n));
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = 1.0;
    a(i, 1) = std::cos(omega * t[i]);
    a(i, 2) = std::sin(omega * t[i]);
    b(i) = y[i];
  }
  const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
  HarmonicFit fit;
  fit.mean = x(0);
  // a cos + b sin = Re((a - i b) e^{i omega t})
  fit.amplitude = Complex(x(1), -x(2));
  const double rms = std::sqrt((a * x - b).squaredNorm() / n);
  const double amp = std::abs(fit.amplitude);
  fit.residual = amp > 0.0 ? rms / amp : (rms > 0.0 ? INFINITY : 0.0);
  return fit;
}

bool Identification::all_ok() const {
  return std::all_of(points.begin(), points.end(), [](const IdentifyPoint& p) { return p.ok; });
}

double Identification::max_fit_residual() const {
  double r = 0.0;
  for (const auto& p : points)
    if (p.ok) r = std::max({r, p.residual[0], p.residual[1]});
  return r;
}

double Identification::max_nonlinearity() const {
  double r = 0.0;
  for (const auto& row : nonlinearity)
    for (double v : row) r = std::max(r, v);
  return r;
}

Identification identify(std::shared_ptr<const DiagramSource> source, const IdentifyOptions& o) {
  const auto t0 = Clock::now();
  const std::string& file = source->file();
  Identification id;
  id.file = file;
  id.block = o.block;
  id.options = o;
  if (o.k.empty()) throw InputError(ErrorLocation{file, o.block, "--k"}, "no reduced frequency given");
  for (std::size_t i = 0; i < o.k.size(); ++i) {
    if (!(o.k[i] >= 0.0) || !std::isfinite(o.k[i]))
      throw InputError(ErrorLocation{file, o.block, "--k"}, "reduced frequencies must be >= 0, got " + significant(o.k[i], 6));
    if (i > 0 && !(o.k[i] > o.k[i - 1]))
      throw InputError(ErrorLocation{file, o.block, "--k"}, "reduced frequencies must be strictly increasing, got " +
                                                               significant(o.k[i - 1], 6) + " then " + significant(o.k[i], 6));
  }
  if (o.k.front() != 0.0)
    throw InputError(ErrorLocation{file, o.block, "--k"},
                     "the list must start with k = 0 (the static step gives Q(0), which the quasi-steady stiffness needs)");
  if (o.k.size() < 2 || o.k[1] > o.slope_k_max * (1.0 + 1e-12))
    throw InputError(ErrorLocation{file, o.block, "--k"},
                     "the slope of Q at small k needs a k in (0, " + significant(o.slope_k_max, 4) +
                         "] (--slope-k-max); the list has none");
  if (o.cycles < 2)
    throw InputError(ErrorLocation{file, o.block, "--cycles"},
                     "block '" + o.block + "': " + std::to_string(o.cycles) +
                         " cycle(s) leave nothing for the harmonic fit: the first cycle is the transient; give at least 2");
  if (o.steps_per_cycle < 8)
    throw InputError(ErrorLocation{file, o.block, "--steps-per-cycle"},
                     "block '" + o.block + "': " + std::to_string(o.steps_per_cycle) +
                         " steps per cycle cannot resolve the first harmonic; give at least 8");
  for (int j = 0; j < kCoordinates; ++j)
    if (!(o.amplitude[j] > 0.0) || !std::isfinite(o.amplitude[j]))
      throw InputError(ErrorLocation{file, o.block, "--amplitude"},
                       std::string("the amplitude of ") + kCoordinateNames[j] + " must be positive, got " + significant(o.amplitude[j], 6));

  // The block, its type and its flight condition, from the diagram as compiled with the
  // user's overrides (the same rule as run and flutter).
  auto document = source->document();
  bool found = false;
  if (document.contains("blocks") && document["blocks"].is_array())
    for (auto& b : document["blocks"])
      if (b.is_object() && b.value("id", "") == o.block) {
        found = true;
        const std::string type = b.value("type", "");
        const auto* entry = BlockRegistry::global().find(type);  // the type or an alias of it (aero.cfd2d)
        if (!entry || entry->schema.type != kCfdType)  // before the overrides of a CFD block's parameters are applied to it
          throw InputError(ErrorLocation{file, o.block, "--block"},
                           "block '" + o.block + "' is a " + type + ", not a CFD block (" + kCfdType +
                               "): identify drives the CFD block alone");
        b.erase("sample_time");  // each point sets its own step through `dt`
      }
  Setup s;
  s.source = std::make_shared<DiagramSource>(document, file);
  s.block = o.block;
  std::vector<Override> first = o.overrides;
  if (found) first.push_back({o.block + ".dt", "0.005"});  // a step for the checks; each point sets its own
  const auto diagram = s.source->compile(first);
  s.block_index = diagram->find_block(o.block);
  if (s.block_index < 0 || !found) {
    std::vector<std::string> ids, cfd;
    for (const auto& b : diagram->blocks) {
      ids.push_back(b.id);
      if (b.block->type() == kCfdType) cfd.push_back(b.id);
    }
    std::string list;
    for (const auto& c : cfd) list += (list.empty() ? "" : ", ") + c;
    throw InputError(ErrorLocation{file, o.block, "--block"},
                     "no block '" + o.block + "' at the diagram's top level" + did_you_mean(o.block, ids) +
                         (cfd.empty() ? std::string("; the diagram has no ") + kCfdType + " block"
                                      : "; its " + std::string(kCfdType) + " blocks: " + list));
  }
  const Block& block = *diagram->blocks[s.block_index].block;
  if (block.type() != kCfdType)
    throw InputError(ErrorLocation{file, o.block, "--block"}, "block '" + o.block + "' is a " + block.type() +
                                                                  ", not a CFD block (" + kCfdType +
                                                                  "): identify drives the CFD block alone");
  const BlockSpec* spec = nullptr;
  for (const auto& b : diagram->spec.blocks)
    if (b.id == o.block) spec = &b;
  ParamEnvironment env = diagram_param_environment(diagram->spec.parameters, diagram->spec.file);
  env.diagram_dir = diagram->spec.directory;
  const Params params(BlockRegistry::global().find(kCfdType)->schema.params, spec->params, env, o.block);
  if (!params.json_value("section").is_null())
    throw InputError(ErrorLocation{file, o.block, "section"},
                     "identify takes the block's flight condition from V, rho, Mach, c and S; give those instead of 'section'");
  const auto& r = params.resolved();
  s.V = r.at("V").get<double>(), s.rho = r.at("rho").get<double>(), s.mach = r.at("Mach").get<double>();
  s.c = r.at("c").get<double>(), s.S = r.at("S").get<double>();
  s.q = 0.5 * s.rho * s.V * s.V;
  s.tick = diagram->spec.time.tick;
  s.length = 0.5 * s.c;
  id.l = 0.0;
  if (spec->params.contains(kReferenceParam) && spec->params[kReferenceParam].is_string()) {
    id.reference_file = params.resolve_data_file(kReferenceParam, spec->params[kReferenceParam].get<std::string>());
    const auto ref = read_reference(id.reference_file);
    // The reference length of k and the angle-of-attack point are the structure's aero data.
    const auto la = ref.value(nlohmann::json::json_pointer("/geometry/La/value"), nlohmann::json());
    if (la.is_number()) s.length = la.get<double>();
    const auto l = ref.value(nlohmann::json::json_pointer("/geometry/l/value"), nlohmann::json());
    if (l.is_number()) id.l = l.get<double>();
  }
  id.V = s.V, id.rho = s.rho, id.mach = s.mach, id.q = s.q, id.length = s.length, id.S = s.S, id.c = s.c;
  id.grid = std::to_string(r.at("ni").get<int>()) + " x " + std::to_string(r.at("nj").get<int>()) + ", " +
            std::to_string(r.at("multigrid_levels").get<int>()) + " multigrid levels, far field " +
            significant(r.at("farfield_radius").get<double>(), 4) + " chords";

  for (int j = 0; j < kCoordinates; ++j)
    for (double k : o.k)
      for (int half = 0; half < 2; ++half) {
        IdentifyPoint p;
        p.coordinate = j;
        p.k = k;
        p.half = half == 1;
        p.amplitude = o.amplitude[j] * (half ? 0.5 : 1.0);
        id.points.push_back(p);
      }
  id.threads = point_threads(o.threads, id.points.size());
  PointMapOptions map_options;
  map_options.threads = id.threads;
  const auto results = map_points(
      id.points.size(),
      [&](std::size_t i) {
        IdentifyPoint p = id.points[i];
        run_point(s, o, p);  // a block's RunError or InputError lands in the PointResult
        return pack(p);
      },
      map_options);
  for (std::size_t i = 0; i < results.size(); ++i) unpack(results[i], id.points[i]);
  id.seconds = seconds_since(t0);
  if (!id.all_ok()) return id;

  const std::size_t nk = o.k.size();
  id.Q.resize(nk);
  id.nonlinearity.resize(nk);
  const std::array<Complex, kForces> nil = {Complex(0.0), Complex(0.0)};
  for (int j = 0; j < kCoordinates; ++j) {
    double largest = 0.0;
    for (std::size_t i = 0; i < nk; ++i) largest = std::max(largest, column_norm(id.points[(j * nk + i) * 2].Q, nil, s.c));
    for (std::size_t i = 0; i < nk; ++i) {
      const IdentifyPoint& full = id.points[(j * nk + i) * 2];
      const IdentifyPoint& half = id.points[(j * nk + i) * 2 + 1];
      for (int f = 0; f < kForces; ++f) id.Q[i][f][j] = full.Q[f];
      // Relative to the column, or to 1 % of the coordinate's largest column where the column
      // is nearly nil (the plunge step at k = 0, whose forces are the solver's round-off).
      const double scale = std::max({column_norm(full.Q, nil, s.c), 0.01 * largest, 1e-300});
      id.nonlinearity[i][j] = column_norm(full.Q, half.Q, s.c) / scale;
    }
  }
  quasi_steady_derivatives(id);
  id.seconds = seconds_since(t0);
  return id;
}

void check_identification(const Identification& id) {
  const IdentifyPoint* worst = nullptr;
  int worst_force = 0;
  for (const auto& p : id.points)
    for (int f = 0; f < kForces; ++f)
      if (!worst || p.residual[f] > worst->residual[worst_force]) worst = &p, worst_force = f;
  if (worst && worst->residual[worst_force] > id.options.max_fit_residual) {
    const bool steady = worst->k == 0.0;
    throw InputError(ErrorLocation{id.file, id.block, steady ? "--static-steps" : "--cycles"},
                     "block '" + id.block + "': " +
                         (steady ? "the static step of " + std::string(kCoordinateNames[worst->coordinate]) +
                                       " did not settle: its last step changed " + kForceNames[worst_force] + " by " +
                                       significant(worst->residual[worst_force], 3)
                                 : "the harmonic fit of " + std::string(kForceNames[worst_force]) + " for " +
                                       kCoordinateNames[worst->coordinate] + " at k = " + significant(worst->k, 4) +
                                       " (amplitude " + significant(worst->amplitude, 4) + ") leaves a residual of " +
                                       significant(worst->residual[worst_force], 3)) +
                         " (threshold " + significant(id.options.max_fit_residual, 3) +
                         ", --max-residual): the response is not periodic or not linear; more --cycles, a smaller "
                         "--amplitude or more --steps-per-cycle");
  }
  for (std::size_t i = 0; i < id.nonlinearity.size(); ++i)
    for (int j = 0; j < kCoordinates; ++j)
      if (id.nonlinearity[i][j] > id.options.max_nonlinearity)
        throw InputError(ErrorLocation{id.file, id.block, "--amplitude"},
                         "block '" + id.block + "': halving the amplitude of " + kCoordinateNames[j] + " (" +
                             significant(id.options.amplitude[j], 4) + ") at k = " + significant(id.options.k[i], 4) +
                             " changes Q by " + significant(100.0 * id.nonlinearity[i][j], 3) + " % (threshold " +
                             significant(100.0 * id.options.max_nonlinearity, 3) +
                             " %, --max-nonlinearity): not linear; give a smaller --amplitude");
}

void Identification::write_points(const std::filesystem::path& path) const {
  std::filesystem::create_directories(path.parent_path().empty() ? "." : path.parent_path());
  std::ofstream f(path);
  if (!f) throw RunError("cannot write " + path.string());
  f << "coordinate,k,amplitude,status,Q_h_re,Q_h_im,Q_theta_re,Q_theta_im,residual_Q_h,residual_Q_theta,steps,dt,seconds,reason\n";
  for (const auto& p : points) {
    f << kCoordinateNames[p.coordinate] << "," << significant(p.k, 12) << "," << significant(p.amplitude, 12) << ","
      << (p.ok ? "ok" : "failed") << ",";
    if (p.ok) {
      for (int k = 0; k < kForces; ++k) f << significant(p.Q[k].real(), 12) << "," << significant(p.Q[k].imag(), 12) << ",";
      f << significant(p.residual[0], 4) << "," << significant(p.residual[1], 4) << ",";
    } else {
      f << ",,,,,,";
    }
    std::string reason = p.error;
    std::replace(reason.begin(), reason.end(), '"', '\'');
    f << p.steps << "," << significant(p.dt, 9) << "," << significant(p.seconds, 3) << ",\"" << reason << "\"\n";
  }
}

nlohmann::ordered_json Identification::gaf() const {
  nlohmann::ordered_json j;
  j["format"] = "aeroblocks-gaf/1";
  j["about"] = "aeroblocks identify: block '" + block + "' (" + kCfdType + ", grid " + grid +
               ") of " + file + " driven alone in harmonic h, theta, delta of amplitude " + significant(options.amplitude[0], 4) +
               " m, " + significant(options.amplitude[1], 4) + " rad, " + significant(options.amplitude[2], 4) + " rad, " +
               std::to_string(options.cycles) + " cycles of " + std::to_string(options.steps_per_cycle) +
               " steps (first harmonic of the forces over all but the first); k = 0 a static step; command: " + options.command;
  j["source"] = {{"diagram", file},
                 {"block", block},
                 {"type", kCfdType},
                 {"grid", grid},
                 {"amplitude", {{"h", options.amplitude[0]}, {"theta", options.amplitude[1]}, {"delta", options.amplitude[2]}}},
                 {"cycles", options.cycles},
                 {"steps_per_cycle", options.steps_per_cycle},
                 {"max_fit_residual", max_fit_residual()},
                 {"max_nonlinearity", max_nonlinearity()},
                 {"command", options.command}};
  j["reference"] = {{"V", V}, {"rho", rho}, {"Mach", mach}, {"q", q}, {"length", length}};
  j["coordinates"] = {"h", "theta", "delta"};
  j["forces"] = {"Q_h", "Q_theta"};
  j["k"] = options.k;
  auto all = nlohmann::ordered_json::array();
  for (const auto& m : Q) {
    auto rows = nlohmann::ordered_json::array();
    for (int f = 0; f < kForces; ++f) {
      auto row = nlohmann::ordered_json::array();
      for (int c = 0; c < kCoordinates; ++c) row.push_back({m[f][c].real(), m[f][c].imag()});
      rows.push_back(row);
    }
    all.push_back(rows);
  }
  j["Q"] = all;
  return j;
}

nlohmann::ordered_json Identification::reference_document() const {
  nlohmann::ordered_json doc = nlohmann::ordered_json::object();
  if (!reference_file.empty()) {
    std::ifstream in(reference_file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    doc = parse_json_text<nlohmann::ordered_json>(text.str(), reference_file.string());
  }
  const std::string note_tail = "identified by `" + options.command + "` from block '" + block + "' (" + kCfdType + ") of " +
                                file + ", grid " + grid + ", at V = " + significant(V, 6) + " m/s, Mach " +
                                significant(mach, 4) + ", q = " + significant(q, 6) + " Pa";
  doc["about"] = std::string(doc.value("about", "")) + " THIS COPY: aero_derivatives " + note_tail +
                 " (docs/cfd.md, \"Models identified from the CFD block\"); the other sections are copied from " +
                 (reference_file.empty() ? std::string("nothing (the block had no reference file)") : reference_file.string()) + ".";
  auto& der = doc["aero_derivatives"];
  if (!der.is_object()) der = nlohmann::ordered_json::object();
  for (const auto& d : derivatives) {
    std::string unit = d.name.find("dot") != std::string::npos || d.name.ends_with("_q") ? "1/rad per (La/V)" : "1/rad";
    if (der.contains(d.name) && der[d.name].is_object() && der[d.name].contains("unit")) unit = der[d.name]["unit"];
    der[d.name] = {{"value", d.value}, {"unit", unit}, {"status", "identified"}, {"note", d.from + "; " + note_tail}};
  }
  return doc;
}

}  // namespace aeroblocks::analysis
