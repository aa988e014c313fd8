#include "analysis/linearize.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numeric>
#include <sstream>

#include "analysis/modes.h"
#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"
#include "runtime/core/params.h"
#include "runtime/solver/matrix_exponential.h"

namespace aeroblocks::analysis {

namespace {

std::string element_name(const std::string& base, int width, int i) {
  return width == 1 ? base : base + "[" + std::to_string(i) + "]";
}

// The Jacobian of f at `point` by central differences, each coordinate's step relative to its
// size (relative_step * max(|p_j|, 1)); f(p, value) writes its value at p. The one
// finite-difference rule of every linearization here.
template <class F>
Eigen::MatrixXd central_jacobian(const Eigen::VectorXd& point, double relative_step, F&& f) {
  Eigen::VectorXd p = point, plus, minus;
  if (point.size() == 0) {  // no columns, but the rows of f's value
    f(p, plus);
    return Eigen::MatrixXd(plus.size(), 0);
  }
  Eigen::MatrixXd J;
  for (Eigen::Index j = 0; j < point.size(); ++j) {
    const double h = relative_step * std::max(std::abs(point[j]), 1.0);
    p[j] = point[j] + h;
    const double up = p[j];
    f(p, plus);
    p[j] = point[j] - h;
    const double span = up - p[j];  // the steps as represented, not 2h
    f(p, minus);
    p[j] = point[j];
    if (j == 0) J.resize(plus.size(), point.size());
    J.col(j) = (plus - minus) / span;
  }
  return J;
}

// [a; b] (for the Jacobian of several outputs at once).
Eigen::VectorXd stacked(std::initializer_list<const Eigen::VectorXd*> parts) {
  Eigen::Index n = 0;
  for (const auto* v : parts) n += v->size();
  Eigen::VectorXd out(n);
  n = 0;
  for (const auto* v : parts) {
    out.segment(n, v->size()) = *v;
    n += v->size();
  }
  return out;
}

nlohmann::ordered_json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

std::vector<std::string> state_names(const CompiledDiagram& diagram) {
  std::vector<std::string> names(static_cast<std::size_t>(diagram.nx));
  for (const auto& cb : diagram.blocks)
    for (int i = 0; i < cb.nx; ++i) names[static_cast<std::size_t>(cb.x_offset + i)] = cb.id + ".x[" + std::to_string(i) + "]";
  return names;
}

std::vector<std::string> discrete_state_names(const CompiledDiagram& diagram) {
  std::vector<std::string> names(static_cast<std::size_t>(diagram.nxd));
  for (const auto& cb : diagram.blocks)
    for (int i = 0; i < cb.nxd; ++i) names[static_cast<std::size_t>(cb.xd_offset + i)] = cb.id + ".xd[" + std::to_string(i) + "]";
  return names;
}

namespace {

// Recorded signals, element by element: (signal offset, name).
std::vector<std::pair<int, std::string>> recorded_elements(const CompiledDiagram& diagram) {
  std::vector<std::pair<int, std::string>> recorded;
  for (const auto& r : diagram.records)
    for (int i = 0; i < r.width; ++i)
      if (static_cast<std::size_t>(i) < r.names.size()) recorded.emplace_back(r.signal + i, r.names[static_cast<std::size_t>(i)]);
  return recorded;
}

// A state is labelled by a record whose row of dR/dz is that state's unit vector.
std::vector<std::string> labels_from_records(const Eigen::MatrixXd& R, const std::vector<std::pair<int, std::string>>& recorded,
                                             int n) {
  std::vector<std::string> labels(static_cast<std::size_t>(n), "");
  for (Eigen::Index r = 0; r < R.rows(); ++r) {
    if (R.cols() == 0) break;
    Eigen::Index j = 0;
    R.row(r).cwiseAbs().maxCoeff(&j);
    const double rest = (R.row(r).cwiseAbs().sum() - std::abs(R(r, j)));
    if (std::abs(R(r, j) - 1.0) < 1e-8 && rest < 1e-8 && labels[static_cast<std::size_t>(j)].empty())
      labels[static_cast<std::size_t>(j)] = recorded[static_cast<std::size_t>(r)].second;
  }
  return labels;
}

}  // namespace

Linearizer::Linearizer(std::unique_ptr<CompiledDiagram> diagram, LinearizeOptions options)
    : diagram_(std::move(diagram)), options_(std::move(options)) {
  if (!(options_.relative_step > 0) || !(options_.relative_step < 1))
    throw InputError(ErrorLocation{diagram_->spec.file, "", "relative_step"}, "expected a step in (0, 1)");
  std::vector<int> input_blocks;
  for (const auto& text : options_.inputs) {
    Port p = find_port(text, true);
    auto& cb = diagram_->blocks[static_cast<std::size_t>(p.block)];
    // The source is replaced by an external signal: as a constant-rate block it is not
    // re-evaluated by outputs_continuous, so the value written into its signal stays.
    cb.kind = RateKind::kConstant;
    input_blocks.push_back(p.block);
    nu_ += p.width;
    inputs_.push_back(p);
  }
  for (const auto& text : options_.outputs) {
    Port p = find_port(text, false);
    ny_ += p.width;
    outputs_.push_back(p);
  }
  std::vector<std::string> feeding;
  for (std::size_t b = 0; b < diagram_->blocks.size(); ++b) {
    const auto& cb = diagram_->blocks[b];
    if (cb.kind != RateKind::kDiscrete || !cb.feeds_continuous) continue;
    if (std::find(input_blocks.begin(), input_blocks.end(), static_cast<int>(b)) != input_blocks.end()) continue;
    feeding.push_back(cb.id);
  }
  // Sampled-data when a discrete block drives the continuous part or a discrete signal is an
  // output (a loop broken at a hold's output: analysis/loop.h).
  bool discrete_output = false;
  for (const auto& p : outputs_)
    discrete_output |= diagram_->blocks[static_cast<std::size_t>(p.block)].kind == RateKind::kDiscrete;
  sampled_ = (!feeding.empty() || discrete_output) && options_.discrete == DiscretePolicy::kSampled;
  if (!feeding.empty() && options_.discrete == DiscretePolicy::kRefuse) {
    std::string list;
    for (const auto& id : feeding) list += (list.empty() ? "'" : ", '") + id + "'";
    throw InputError(ErrorLocation{diagram_->spec.file, feeding.front(), "sample_time"},
                     "discrete block" + std::string(feeding.size() > 1 ? "s " : " ") + list +
                         " feed the continuous part: a sampled-data loop has no continuous-time state "
                         "matrix. Linearize it in discrete time (--discrete sampled), hold their outputs at their "
                         "initial values (--discrete hold; the loop is then open there) or remove their "
                         "sample_time to linearize the continuous equivalent");
  }
  if (options_.discrete == DiscretePolicy::kHold) held_ = feeding;
  for (const auto& p : outputs_) {
    const auto& cb = diagram_->blocks[static_cast<std::size_t>(p.block)];
    if (cb.kind == RateKind::kDiscrete && options_.discrete == DiscretePolicy::kRefuse)
      throw InputError(ErrorLocation{diagram_->spec.file, cb.id, "--output"},
                       "output " + p.name + " is a discrete signal; it has no continuous-time linearization");
  }
  context_ = std::make_unique<DiagramContext>(*diagram_);
  if (sampled_) plan_frame();
}

Linearizer::~Linearizer() = default;

void Linearizer::plan_frame() {
  const auto& rates = diagram_->rates;
  const std::string& file = diagram_->spec.file;
  auto block_of_rate = [&](std::size_t r) {
    for (const auto& cb : diagram_->blocks)
      if (cb.kind == RateKind::kDiscrete && (cb.rate_mask & (std::uint64_t{1} << r))) return cb.id;
    return std::string();
  };
  // The frame: the least common multiple of the periods, bounded so that a pair of rates
  // without a common base period (0.005 and 0.0051 s) is an error, not a million-hit frame.
  constexpr Tick kMostHitsPerFrame = 10000;
  Tick length = rates.front().period, fastest = rates.front().period;
  std::size_t slowest = 0;
  for (std::size_t r = 0; r < rates.size(); ++r) {
    fastest = std::min(fastest, rates[r].period);
    if (rates[r].period > rates[slowest].period) slowest = r;
  }
  for (std::size_t r = 0; r < rates.size(); ++r) {
    const Tick factor = rates[r].period / std::gcd(length, rates[r].period);
    if (factor > kMostHitsPerFrame || length / fastest > kMostHitsPerFrame / factor)
      throw InputError(ErrorLocation{file, block_of_rate(r), "sample_time"},
                       "the discrete rates have no common base period: the period " +
                           significant(rates[r].period_seconds, 9) + " s of '" + block_of_rate(r) +
                           "' and the others repeat together only after more than " +
                           std::to_string(kMostHitsPerFrame) + " hits of the fastest rate (" +
                           significant(diagram_->seconds(fastest), 9) +
                           " s); expected periods that are small multiples of one base period");
    length *= factor;
  }
  // Its start: the first tick at or after the start where every rate hits.
  std::uint64_t all = 0;
  for (std::size_t r = 0; r < rates.size(); ++r) all |= std::uint64_t{1} << r;
  Tick start = -1;
  Tick t = rates[slowest].first_hit_at_or_after(diagram_->start_tick);
  for (Tick k = 0; k <= length / rates[slowest].period; ++k, t += rates[slowest].period)
    if (context_->due_at(t) == all) {
      start = t;
      break;
    }
  if (start < 0)
    throw InputError(ErrorLocation{file, block_of_rate(slowest), "sample_time"},
                     "the discrete rates' offsets never hit together, so the sampled-data model has no frame "
                     "start; expected offsets that coincide at some hit");
  frame_start_ = start;
  frame_length_ = length;
  frame_seconds_ = diagram_->seconds(length);
  for (Tick h = start; h < start + length; h = context_->next_hit_after(h)) {
    hit_ticks_.push_back(h);
    hit_masks_.push_back(context_->due_at(h));
  }
  for (const auto& cb : diagram_->blocks) {
    if (cb.kind != RateKind::kDiscrete) continue;
    for (std::size_t o = 0; o < cb.output_signal.size(); ++o) {
      held_signals_.emplace_back(cb.output_signal[o], cb.output_width[o]);
      ns_ += cb.output_width[o];
    }
  }
}

Eigen::VectorXd Linearizer::working_start() const {
  const int nx = diagram_->nx, nxd = diagram_->nxd;
  Eigen::VectorXd w(nw());
  w.head(nx) = x0_;
  w.segment(nx, nxd) = xd0_;
  w.segment(nx + nxd, ns_) = s0_;
  w.tail(nu_) = u0_;
  return w;
}

void Linearizer::load(const Eigen::VectorXd& w) {
  auto& ctx = *context_;
  const int nx = diagram_->nx, nxd = diagram_->nxd;
  std::copy_n(w.data(), nx, ctx.x.begin());
  std::copy_n(w.data() + nx, nxd, ctx.xd.begin());
  int k = nx + nxd;
  for (const auto& [offset, width] : held_signals_)
    for (int i = 0; i < width; ++i) ctx.signals[static_cast<std::size_t>(offset + i)] = w[k++];
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) ctx.signals[static_cast<std::size_t>(p.signal + i)] = w[k++];
  // Modes frozen at the operating point: a discrete block choosing its mode at a hit
  // chooses it again from the perturbed values, from the same start.
  std::copy(modes0_.begin(), modes0_.end(), ctx.modes.begin());
}

std::vector<int> Linearizer::probe_signals() const {
  std::vector<int> probe;
  for (const auto& p : outputs_)
    for (int i = 0; i < p.width; ++i) probe.push_back(p.signal + i);
  for (const auto& [signal, name] : recorded_elements(*diagram_)) probe.push_back(signal);
  return probe;
}

void Linearizer::hit(const Eigen::VectorXd& w, double t, std::uint64_t mask, Eigen::VectorXd& w_out,
                     Eigen::VectorXd* probe) {
  auto& ctx = *context_;
  const int nx = diagram_->nx, nxd = diagram_->nxd;
  load(w);
  // Scicos order: outputs from the state before the hit, then the updates.
  ctx.outputs_at_hit(t, ctx.x.data(), mask);
  w_out = w;
  int k = nx + nxd;
  for (const auto& [offset, width] : held_signals_)
    for (int i = 0; i < width; ++i) w_out[k++] = ctx.signals[static_cast<std::size_t>(offset + i)];
  if (probe) {
    const auto signals = probe_signals();
    probe->resize(static_cast<Eigen::Index>(signals.size()));
    for (std::size_t i = 0; i < signals.size(); ++i) (*probe)[static_cast<Eigen::Index>(i)] = ctx.signals[static_cast<std::size_t>(signals[i])];
  }
  ctx.discrete_update(t, mask);
  for (int i = 0; i < nxd; ++i) w_out[nx + i] = ctx.xd[static_cast<std::size_t>(i)];
}

void Linearizer::flow(const Eigen::VectorXd& w, double t, Eigen::VectorXd& xdot) {
  auto& ctx = *context_;
  load(w);
  ctx.outputs_continuous(t, ctx.x.data());
  xdot.resize(diagram_->nx);
  ctx.derivatives(t, ctx.x.data(), xdot.data());
}

Linearizer::Frame Linearizer::frame(const Eigen::VectorXd& w0) {
  const int n = nw(), nx = diagram_->nx;
  Frame f;
  f.J = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd w = w0, next, a, pa, f0;
  Eigen::MatrixXd augmented, exponential;
  MatrixExponential expm(n + 1);
  for (std::size_t h = 0; h < hit_ticks_.size(); ++h) {
    const double t = diagram_->seconds(hit_ticks_[h]);
    const std::uint64_t mask = hit_masks_[h];
    const bool first = h == 0;
    hit(w, t, mask, next, first ? &f.probe : nullptr);
    if (first) f.Y.resize(f.probe.size(), n);
    const Eigen::MatrixXd stage = central_jacobian(w, options_.relative_step, [&](const Eigen::VectorXd& p, Eigen::VectorXd& value) {
      hit(p, t, mask, a, first ? &pa : nullptr);
      value = first ? stacked({&a, &pa}) : a;
    });
    if (first) f.Y = stage.bottomRows(f.probe.size());
    f.J = stage.topRows(n) * f.J;
    w = next;
    // Between this hit and the next the held outputs are constant: the affine flow
    // x' = f0 + J (w - w*) of the whole working vector (only x moves) is exact over dt
    // as the exponential of the augmented matrix [[J f0]; [0 0]] dt.
    const Tick end = h + 1 < hit_ticks_.size() ? hit_ticks_[h + 1] : frame_start_ + frame_length_;
    const double dt = diagram_->seconds(end - hit_ticks_[h]);
    if (nx == 0) continue;
    flow(w, t, f0);
    const Eigen::MatrixXd flow_jacobian =
        central_jacobian(w, options_.relative_step, [&](const Eigen::VectorXd& p, Eigen::VectorXd& value) { flow(p, t, value); });
    augmented.setZero(n + 1, n + 1);
    augmented.topLeftCorner(nx, n) = flow_jacobian * dt;
    augmented.block(0, n, nx, 1) = f0 * dt;
    exponential.resize(n + 1, n + 1);
    expm.compute(augmented, exponential);
    f.J = exponential.topLeftCorner(n, n) * f.J;
    w += exponential.topRightCorner(n, 1);
  }
  f.w_end = w;
  return f;
}

void Linearizer::find_sampled_equilibrium() {
  const int nz = diagram_->nx + diagram_->nxd;
  Eigen::VectorXd w = working_start();
  double first_residual = -1.0, residual = 0.0;
  bool converged = false;
  for (int iteration = 0; iteration < 30 && !converged; ++iteration) {
    const Frame f = frame(w);
    const Eigen::VectorXd r = f.w_end.head(nz) - w.head(nz);
    residual = r.lpNorm<Eigen::Infinity>();
    if (first_residual < 0) first_residual = residual;
    const double scale = std::max(1.0, w.head(nz).lpNorm<Eigen::Infinity>());
    converged = residual == 0.0 || residual <= 1e-9 * first_residual || residual <= 1e-14 * scale;
    if (converged) break;
    const Eigen::MatrixXd I_minus_M = Eigen::MatrixXd::Identity(nz, nz) - f.J.topLeftCorner(nz, nz);
    w.head(nz) += I_minus_M.completeOrthogonalDecomposition().solve(r);
  }
  if (!converged || !w.allFinite()) {
    std::ostringstream msg;
    msg << diagram_->spec.file << ": no fixed point of the sampled-data frame map near the initial state (|z[k+1] - z[k]| = "
        << residual << " after Newton iterations from " << first_residual << "); linearize about the initial state instead";
    throw RunError(msg.str());
  }
  x0_ = w.head(diagram_->nx);
  xd0_ = w.segment(diagram_->nx, diagram_->nxd);
}

LinearModel Linearizer::linearize_sampled() {
  const int nx = diagram_->nx, nxd = diagram_->nxd, nz = nx + nxd, u_at = nx + nxd + ns_;
  LinearModel m;
  m.file = diagram_->spec.file;
  m.t0 = diagram_->seconds(frame_start_);
  m.about = options_.about == OperatingPoint::kEquilibrium ? "equilibrium" : "initial state";
  m.sample_period = frame_seconds_;
  m.state_names = state_names(*diagram_);
  for (auto& name : discrete_state_names(*diagram_)) m.state_names.push_back(std::move(name));
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) m.input_names.push_back(element_name(p.name, p.width, i));
  for (const auto& p : outputs_)
    for (int i = 0; i < p.width; ++i) m.output_names.push_back(element_name(p.name, p.width, i));
  const Frame f = frame(working_start());
  m.A = f.J.topLeftCorner(nz, nz);
  m.B = f.J.block(0, u_at, nz, nu_);
  m.C = f.Y.topLeftCorner(ny_, nz);
  m.D = f.Y.block(0, u_at, ny_, nu_);
  m.x0.resize(nz);
  m.x0 << x0_, xd0_;
  m.u0 = u0_;
  m.y0 = f.probe.head(ny_);
  const auto recorded = recorded_elements(*diagram_);
  m.state_labels = labels_from_records(f.Y.bottomRows(static_cast<Eigen::Index>(recorded.size())).leftCols(nz), recorded, nz);
  return m;
}

Linearizer::Port Linearizer::find_port(const std::string& text, bool as_input) const {
  const std::string field = as_input ? "--input" : "--output";
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size())
    throw InputError(ErrorLocation{diagram_->spec.file, "", field}, "expected BLOCK.PORT, got \"" + text + "\"");
  const std::string id = text.substr(0, dot), port = text.substr(dot + 1);
  const int b = diagram_->find_block(id);
  if (b < 0) {
    std::vector<std::string> ids;
    for (const auto& cb : diagram_->blocks) ids.push_back(cb.id);
    throw InputError(ErrorLocation{diagram_->spec.file, id, field}, "no block '" + id + "'" + did_you_mean(id, ids));
  }
  const auto& cb = diagram_->blocks[static_cast<std::size_t>(b)];
  const int o = cb.block->output_index(port);
  if (o < 0) {
    std::vector<std::string> ports;
    for (const auto& d : cb.block->outputs_decl()) ports.push_back(d.name);
    throw InputError(ErrorLocation{diagram_->spec.file, id, field},
                     "no output port '" + port + "'" + did_you_mean(port, ports));
  }
  if (as_input && (!cb.block->inputs().empty() || cb.nx > 0 || cb.nxd > 0))
    throw InputError(ErrorLocation{diagram_->spec.file, id, field},
                     "an input must be the output of a source block (no inputs, no state); '" + id + "' is a " +
                         cb.block->type());
  Port p;
  p.name = text;
  p.block = b;
  p.signal = cb.output_signal[static_cast<std::size_t>(o)];
  p.width = cb.output_width[static_cast<std::size_t>(o)];
  return p;
}

void Linearizer::evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& xdot,
                          Eigen::VectorXd* y) {
  auto& ctx = *context_;
  int k = 0;
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) ctx.signals[static_cast<std::size_t>(p.signal + i)] = u[k++];
  const double t0 = diagram_->spec.time.start;
  ctx.outputs_continuous(t0, x.data());
  xdot.resize(diagram_->nx);
  if (diagram_->nx > 0) ctx.derivatives(t0, x.data(), xdot.data());
  if (y) {
    y->resize(ny_);
    k = 0;
    for (const auto& p : outputs_)
      for (int i = 0; i < p.width; ++i) (*y)[k++] = ctx.signals[static_cast<std::size_t>(p.signal + i)];
  }
}

Eigen::MatrixXd Linearizer::jacobian_x(const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  return central_jacobian(x, options_.relative_step,
                          [&](const Eigen::VectorXd& p, Eigen::VectorXd& value) { evaluate(p, u, value, nullptr); });
}

void Linearizer::find_equilibrium() {
  Eigen::VectorXd x = x0_, f;
  auto& ctx = *context_;
  const double t0 = diagram_->spec.time.start;
  for (int round = 0; round < 4; ++round) {
    evaluate(x, u0_, f, nullptr);
    const double f0 = f.lpNorm<Eigen::Infinity>();
    bool converged = f0 == 0.0;
    for (int iteration = 0; iteration < 30 && !converged; ++iteration) {
      const Eigen::MatrixXd J = jacobian_x(x, u0_);
      x += J.completeOrthogonalDecomposition().solve(-f);
      evaluate(x, u0_, f, nullptr);
      converged = f.lpNorm<Eigen::Infinity>() <= 1e-9 * f0;
    }
    if (!converged || !x.allFinite()) {
      std::ostringstream msg;
      msg << diagram_->spec.file << ": no equilibrium near the initial state (|dx/dt| = "
          << f.lpNorm<Eigen::Infinity>() << " after Newton iterations from " << f0
          << "); linearize about the initial state instead";
      throw RunError(msg.str());
    }
    // Let the blocks choose their modes at the equilibrium; if one changes, the frozen
    // right-hand side was the wrong one: solve again with the new modes.
    const std::vector<int> before = ctx.modes;
    ctx.outputs_all(t0, x.data());
    if (ctx.modes == before) break;
  }
  x0_ = x;
  std::copy(x.data(), x.data() + x.size(), ctx.x.begin());
}

void Linearizer::prepare_operating_point() {
  if (prepared_) return;
  auto& ctx = *context_;
  const double t0 = diagram_->spec.time.start;
  ctx.set_initial_state();
  ctx.outputs_all(t0, ctx.x.data());  // initialization: every block's outputs, modes from values
  x0_ = Eigen::Map<const Eigen::VectorXd>(ctx.x.data(), diagram_->nx);
  u0_.resize(nu_);
  int k = 0;
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) u0_[k++] = ctx.signals[static_cast<std::size_t>(p.signal + i)];
  if (sampled_) {
    xd0_ = Eigen::Map<const Eigen::VectorXd>(ctx.xd.data(), diagram_->nxd);
    modes0_ = ctx.modes;
    s0_.resize(ns_);
    k = 0;
    for (const auto& [offset, width] : held_signals_)
      for (int i = 0; i < width; ++i) s0_[k++] = ctx.signals[static_cast<std::size_t>(offset + i)];
    if (options_.about == OperatingPoint::kEquilibrium) find_sampled_equilibrium();
  } else if (options_.about == OperatingPoint::kEquilibrium) {
    find_equilibrium();
  }
  prepared_ = true;
}

Eigen::MatrixXd Linearizer::state_matrix() {
  prepare_operating_point();
  if (sampled_) {
    const int nz = diagram_->nx + diagram_->nxd;
    return frame(working_start()).J.topLeftCorner(nz, nz);
  }
  return jacobian_x(x0_, u0_);
}

LinearModel Linearizer::linearize() {
  prepare_operating_point();
  if (sampled_) return linearize_sampled();
  const int n = diagram_->nx;
  LinearModel m;
  m.file = diagram_->spec.file;
  m.t0 = diagram_->spec.time.start;
  m.about = options_.about == OperatingPoint::kEquilibrium ? "equilibrium" : "initial state";
  m.held_discrete = held_;
  m.state_names = state_names(*diagram_);
  for (const auto& p : inputs_)
    for (int i = 0; i < p.width; ++i) m.input_names.push_back(element_name(p.name, p.width, i));
  for (const auto& p : outputs_)
    for (int i = 0; i < p.width; ++i) m.output_names.push_back(element_name(p.name, p.width, i));
  m.x0 = x0_;
  m.u0 = u0_;
  Eigen::VectorXd xdot;
  m.y0.resize(ny_);
  evaluate(x0_, u0_, xdot, &m.y0);

  // Recorded signals ride along as extra outputs: a record whose row of C is a unit vector
  // names that state ("theta" for wing.x[1]).
  const std::vector<std::pair<int, std::string>> recorded = recorded_elements(*diagram_);
  const int nr = static_cast<int>(recorded.size());
  auto records_now = [&] {
    Eigen::VectorXd v(nr);
    for (int i = 0; i < nr; ++i) v[i] = context_->signals[static_cast<std::size_t>(recorded[static_cast<std::size_t>(i)].first)];
    return v;
  };

  Eigen::VectorXd fp, yp;
  const Eigen::MatrixXd by_state =
      central_jacobian(x0_, options_.relative_step, [&](const Eigen::VectorXd& p, Eigen::VectorXd& value) {
        evaluate(p, u0_, fp, &yp);
        const Eigen::VectorXd r = records_now();
        value = stacked({&fp, &yp, &r});
      });
  m.A = by_state.topRows(n);
  m.C = by_state.middleRows(n, ny_);
  const Eigen::MatrixXd R = by_state.bottomRows(nr);
  const Eigen::MatrixXd by_input =
      central_jacobian(u0_, options_.relative_step, [&](const Eigen::VectorXd& p, Eigen::VectorXd& value) {
        evaluate(x0_, p, fp, &yp);
        value = stacked({&fp, &yp});
      });
  m.B = by_input.topRows(n);
  m.D = by_input.bottomRows(ny_);
  evaluate(x0_, u0_, xdot, nullptr);  // leave the signals at the operating point

  m.state_labels = labels_from_records(R, recorded, n);
  return m;
}

LinearModel linearize(DiagramSpec spec, const LinearizeOptions& options) {
  Linearizer lin(compile_diagram(std::move(spec)), options);
  return lin.linearize();
}

nlohmann::ordered_json LinearModel::to_json() const {
  nlohmann::ordered_json j;
  j["format"] = "aeroblocks-linear/1";
  j["file"] = file;
  j["about"] = about;
  j["t0"] = t0;
  if (sample_period > 0) {
    j["sample_period"] = sample_period;
    j["note"] = "z[k+1] = A z[k] + B u[k], y[k] = C z[k] + D u[k] (deviations about (x0, u0)) over one frame of "
                "sample_period seconds: z = (continuous, discrete states) just before the frame's first hit, u held, "
                "y at that hit; exact discretization between hits, Scicos hit order, modes frozen, central finite "
                "differences";
  } else {
    j["note"] = "dx/dt = A dx + B du, dy = C dx + D du about (x0, u0); continuous states only, modes frozen, "
                "central finite differences";
  }
  if (!held_discrete.empty()) j["held_discrete_blocks"] = held_discrete;
  nlohmann::ordered_json states = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < state_names.size(); ++i) {
    nlohmann::ordered_json s;
    s["name"] = state_names[i];
    if (i < state_labels.size() && !state_labels[i].empty()) s["label"] = state_labels[i];
    s["x0"] = x0[static_cast<Eigen::Index>(i)];
    states.push_back(s);
  }
  j["states"] = states;
  nlohmann::ordered_json in = nlohmann::ordered_json::array(), out = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < input_names.size(); ++i) in.push_back({{"name", input_names[i]}, {"u0", u0[static_cast<Eigen::Index>(i)]}});
  for (std::size_t i = 0; i < output_names.size(); ++i) out.push_back({{"name", output_names[i]}, {"y0", y0[static_cast<Eigen::Index>(i)]}});
  j["inputs"] = in;
  j["outputs"] = out;
  j["A"] = matrix_json(A);
  j["B"] = matrix_json(B);
  j["C"] = matrix_json(C);
  j["D"] = matrix_json(D);
  nlohmann::ordered_json eig = nlohmann::ordered_json::array();
  if (A.rows() > 0) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    std::vector<std::complex<double>> v(es.eigenvalues().begin(), es.eigenvalues().end());
    std::sort(v.begin(), v.end(), [](auto a, auto b) { return a.imag() != b.imag() ? a.imag() > b.imag() : a.real() > b.real(); });
    for (const auto& e : v) {
      if (sample_period > 0) {
        // z-plane eigenvalue and its s-plane equivalent s = ln z / T.
        const Complex s = s_from_z(e, sample_period);
        eig.push_back({{"re", e.real()}, {"im", e.imag()}, {"abs", std::abs(e)}, {"s_re", s.real()}, {"s_im", s.imag()},
                       {"damping_ratio", damping_ratio(s)}, {"frequency_hz", frequency_hz(s)}});
      } else {
        eig.push_back({{"re", e.real()}, {"im", e.imag()}});
      }
    }
  }
  j["eigenvalues"] = eig;
  return j;
}

}  // namespace aeroblocks::analysis
