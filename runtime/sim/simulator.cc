#include "runtime/sim/simulator.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "runtime/core/errors.h"
#include "runtime/core/number_text.h"
#include "runtime/sim/csv.h"

namespace aeroblocks {

int SimulationResult::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<double> SimulationResult::series(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw std::invalid_argument("no recorded column '" + name + "'");
  std::vector<double> out(rows());
  for (std::size_t r = 0; r < out.size(); ++r) out[r] = at(r, c);
  return out;
}


namespace {

// A signal is constant in time when its block is constant-rate, or is a stateless LTI block
// and the port reads no input directly (then it depends on nothing).
bool constant_signal(const CompiledDiagram& d, int signal) {
  for (const auto& cb : d.blocks) {
    for (std::size_t o = 0; o < cb.output_signal.size(); ++o) {
      if (cb.output_signal[o] != signal) continue;
      if (cb.kind == RateKind::kConstant) return true;
      return cb.nx == 0 && cb.nxd == 0 && cb.block->is_linear_time_invariant() &&
             cb.block->outputs_decl()[o].feedthrough.empty();
    }
  }
  return false;
}

bool is_lti_in_diagram(const CompiledDiagram& d, const CompiledBlock& cb) {
  if (cb.block->is_linear_time_invariant()) return true;
  const auto needed = cb.block->lti_when_constant();
  if (needed.empty()) return false;
  for (int port : needed)
    if (cb.input_signal[port] >= 0 && !constant_signal(d, cb.input_signal[port])) return false;
  return true;
}

}  // namespace

Tick default_record_period(Tick span, double tick) {
  // The largest 1, 2 or 5 times a power of ten that is a whole number of ticks and at most
  // span / kDefaultRecordIntervals, so the recorded times read well; else whole ticks.
  const double limit = static_cast<double>(span) * tick / kDefaultRecordIntervals;
  for (double decade = std::pow(10.0, std::floor(std::log10(limit))); decade * 5 >= tick; decade /= 10) {
    for (double mantissa : {5.0, 2.0, 1.0}) {
      const double period = mantissa * decade;
      if (period > limit * (1 + 1e-12)) continue;
      const double ticks = std::round(period / tick);
      if (ticks >= 1 && std::abs(ticks * tick - period) <= 1e-9 * period) return static_cast<Tick>(ticks);
    }
  }
  return std::max<Tick>(1, span / kDefaultRecordIntervals);
}

Simulator::Simulator(CompiledDiagram& diagram, SimulationOptions options)
    : diagram_(diagram), options_(std::move(options)), context_(diagram) {
  has_continuous_ = diagram.nx > 0 || diagram.nzc > 0;
  x_work_.assign(std::max(diagram.nx, 1), 0.0);
  directions_.assign(std::max(diagram.nzc, 1), 0);
  columns_.push_back("t");
  units_.push_back("s");
  for (const auto& r : diagram.records) {
    for (const auto& n : r.names) columns_.push_back(n);
    for (int k = 0; k < r.width; ++k) units_.push_back(k < static_cast<int>(r.units.size()) ? r.units[k] : "");
  }
  row_width_ = columns_.size();

  const auto& spec = diagram.spec;
  SolverMethod method = spec.solver.method;
  // exact-lti needs every block evaluated inside the solver to be linear time invariant
  // (with modes frozen); "auto" takes it when it applies, CVODE BDF otherwise.
  std::string not_lti;
  for (const auto& cb : diagram.blocks) {
    if (cb.kind == RateKind::kContinuous && !is_lti_in_diagram(diagram, cb))
      not_lti += (not_lti.empty() ? "" : ", ") + cb.id + " (" + cb.block->type() + ")";
  }
  affine_ = not_lti.empty();
  coupling_ = diagram.coupling_scheme;
  if (options_.defer_end_hit && coupling_ == CouplingScheme::kStrong)
    throw InputError(ErrorLocation{spec.file, "", "coupling"},
                     "the strong coupling scheme iterates intervals that end at hits, which a co-simulation slave leaves to its next step: use staggered or second-order");
  const bool varying_inputs = coupling_ != CouplingScheme::kStaggered;
  if (method == SolverMethod::kAuto)
    method = affine_ && !varying_inputs ? SolverMethod::kExactLti : SolverMethod::kCvodeBdf;
  if (method == SolverMethod::kExactLti && varying_inputs) {
    throw InputError(ErrorLocation{spec.file, "", "solver/method"},
                     std::string("exact-lti holds the continuous part's inputs constant between hits, but the coupling scheme ") +
                         coupling_scheme_name(coupling_) + " varies them across each interval: use \"auto\" or \"cvode-bdf\"");
  }
  if (method == SolverMethod::kExactLti && !affine_) {
    throw InputError(ErrorLocation{spec.file, "", "solver/method"},
                     "exact-lti needs a continuous part that is linear and time invariant; these blocks are not: " + not_lti);
  }
  stats_.method = has_continuous_ ? std::string(solver_method_name(method)) : "none (no continuous state)";
  if (has_continuous_) {
    IntegratorSettings settings{method, spec.solver.rtol, spec.solver.atol, spec.solver.max_step, spec.solver.step,
                                spec.time.tick};
    integrator_ = make_integrator(*this, settings);
  }
  const Tick span = diagram.stop_tick - diagram.start_tick;
  if (spec.output_period) {
    record_period_ = diagram.to_ticks(*spec.output_period, "", "output/period");
  } else {
    // No output period: every solver step, hit and event, and also a default grid, so that a
    // solver taking few long steps (exact-lti) still gives a history (docs/semantics.md).
    record_steps_ = true;
    record_period_ = default_record_period(span, spec.time.tick);
  }
  // Reserve every row now so that recording does not allocate during the run; with every
  // step recorded the count is unknown and the buffer may grow.
  const std::size_t expected = static_cast<std::size_t>(span / record_period_ + 2) + (record_steps_ ? 4096 : 0);
  rows_.reserve(expected * row_width_);

  if (coupling_ != CouplingScheme::kStaggered) {
    stats_.coupling = coupling_scheme_name(coupling_);
    const Rate& rate = diagram.rates[diagram.coupling_rate];
    coupling_mask_ = std::uint64_t{1} << diagram.coupling_rate;
    coupling_period_ = rate.period;
    coupled_.assign(diagram.blocks.size(), 0);
    int width = 0;
    for (std::size_t b = 0; b < diagram.blocks.size(); ++b) {
      const auto& cb = diagram.blocks[b];
      if (cb.coupling != coupling_) continue;
      coupled_[b] = 1;
      if (coupling_ == CouplingScheme::kStrong) context_.set_update_deferred(static_cast<int>(b), true);
      for (std::size_t o = 0; o < cb.output_signal.size(); ++o) {
        coupled_signals_.push_back(cb.output_signal[o]);
        coupled_signals_.push_back(cb.output_width[o]);
        width += cb.output_width[o];
      }
    }
    for (auto* v : {&y_prev_, &y_start_, &y_end_, &y_trial_, &residual_, &residual_prev_}) v->assign(width, 0.0);
    if (coupling_ == CouplingScheme::kStrong) {
      checkpoint_.x.assign(diagram.nx, 0.0);
      checkpoint_.xd.assign(diagram.nxd, 0.0);
      checkpoint_.xd_next.assign(diagram.nxd, 0.0);
      checkpoint_.signals.assign(diagram.signal_size, 0.0);
      checkpoint_.modes.assign(diagram.nmode, 0);
      const std::size_t intervals = static_cast<std::size_t>(span / coupling_period_ + 2);
      stats_.coupling_iterations_per_interval.reserve(intervals);
      stats_.coupling_residual_per_interval.reserve(intervals);
    }
  }
}

Simulator::~Simulator() {
  if (initialized_ && !finished_) {
    try {
      finish();
    } catch (...) {
    }
  }
}

int Simulator::rhs(double t, const double* x, double* xdot) {
  try {
    // A state that overflowed cannot recover: stop at once instead of letting the solver
    // shrink its step until it gives up.
    for (int i = 0; i < diagram_.nx; ++i) {
      if (!std::isfinite(x[i])) {
        std::copy_n(x, diagram_.nx, context_.x.data());
        check_finite(t);
      }
    }
    continuous_outputs(t, x);
    context_.derivatives(t, x, xdot);
    if (diagram_.nx == 0) xdot[0] = 0.0;  // a placeholder state keeps the solver for zero crossings
    return 0;
  } catch (...) {
    block_failure_ = std::current_exception();
    return -1;
  }
}

int Simulator::roots(double t, const double* x, double* g) {
  try {
    continuous_outputs(t, x);
    context_.zero_crossings(t, x, g);
    return 0;
  } catch (...) {
    block_failure_ = std::current_exception();
    return -1;
  }
}

void Simulator::rethrow_block_failure() {
  if (!block_failure_) return;
  auto failure = block_failure_;
  block_failure_ = nullptr;
  std::rethrow_exception(failure);
}

void Simulator::initialize() {
  started_ = last_progress_ = std::chrono::steady_clock::now();
  for (auto& cb : diagram_.blocks) {
    try {
      cb.block->initialize();
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw RunError("block '" + cb.id + "' failed to initialize: " + e.what());
    }
  }
  initialized_ = true;
  if (coupling_ == CouplingScheme::kStrong)
    for (auto& cb : diagram_.blocks) cb.block->prepare_snapshot();
  context_.set_initial_state();
  tick_ = diagram_.start_tick;
  t_ = diagram_.seconds(tick_);
  context_.outputs_all(t_, context_.x.data());
  if (options_.defer_end_hit) {
    // The start's hit, its record included, waits for the first advance_to.
    if (has_continuous_) {
      std::copy(context_.x.begin(), context_.x.end(), x_work_.begin());
      integrator_->reset(t_, x_work_.data());
      integrator_started_ = true;
      continuous_outputs(t_, context_.x.data());
    }
    next_record_ = tick_;
    hit_pending_ = true;
    return;
  }
  if (const auto due = context_.due_at(tick_)) do_hit(due);
  if (has_continuous_) {
    std::copy(context_.x.begin(), context_.x.end(), x_work_.begin());
    integrator_->reset(t_, x_work_.data());
    integrator_started_ = true;
    continuous_outputs(t_, context_.x.data());
  }
  record(t_);
  next_record_ = tick_ + record_period_;
  if (context_.due_at(tick_) & coupling_mask_) begin_exchange_interval();
}

void Simulator::check_finite(double t) const {
  for (const auto& cb : diagram_.blocks) {
    for (int i = 0; i < cb.nx; ++i) {
      if (!std::isfinite(context_.x[cb.x_offset + i]))
        throw RunError("non-finite continuous state " + std::to_string(i) + " of block '" + cb.id + "' at t = " + significant(t, 10) + " s");
    }
    for (int i = 0; i < cb.nxd; ++i) {
      if (!std::isfinite(context_.xd[cb.xd_offset + i]))
        throw RunError("non-finite discrete state " + std::to_string(i) + " of block '" + cb.id + "' at t = " + significant(t, 10) + " s");
    }
  }
}

void Simulator::record(double t) {
  // The signals are those of the last evaluation, which is at t by construction.
  rows_.push_back(t);
  for (const auto& r : diagram_.records)
    for (int k = 0; k < r.width; ++k) rows_.push_back(context_.signals[r.signal + k]);
  ++stats_.rows;
}

void Simulator::do_hit(std::uint64_t due) {
  ++stats_.sample_hits;
  // A hit of the coupled rate ends the exchange interval: its outputs are the hit's from here.
  const bool coupled_hit = (due & coupling_mask_) != 0;
  if (coupled_hit) interval_active_ = false;
  context_.snapshot_discrete_to_continuous(due);
  context_.outputs_at_hit(t_, context_.x.data(), due);
  context_.discrete_update(t_, due);
  check_finite(t_);
  // Under second-order and strong the coupled inputs change slope at every coupled hit.
  if (has_continuous_ && (context_.discrete_to_continuous_changed(due) || coupled_hit)) {
    // A held input of the continuous part jumped: a discontinuity. Let continuous blocks
    // re-select their modes from the new values and restart the solver here.
    continuous_outputs(t_, context_.x.data(), /*unfrozen=*/true);
    if (integrator_started_) {
      std::copy(context_.x.begin(), context_.x.end(), x_work_.begin());
      integrator_->reset(t_, x_work_.data());
      // A reset may evaluate the right-hand side elsewhere (exact-lti reads f(0)): make the
      // signals those of t again before anything records them.
      continuous_outputs(t_, context_.x.data());
    }
    ++stats_.critical_hits;
  }
}

void Simulator::handle_event() {
  ++stats_.events;
  integrator_->root_directions(directions_.data());
  continuous_outputs(t_, context_.x.data());
  context_.on_zero_crossings(t_, directions_.data());  // modes and state jumps
  std::copy(context_.x.begin(), context_.x.end(), x_work_.begin());
  integrator_->reset(t_, x_work_.data());
  continuous_outputs(t_, context_.x.data());
}

void Simulator::integrate_to(Tick hit) {
  const double t_hit = diagram_.seconds(hit);
  const bool every_step = record_steps_;
  if (!has_continuous_) {
    // Nothing to integrate: only record the continuous outputs (sources) on the way.
    while (next_record_ < hit) {
      const double tr = diagram_.seconds(next_record_);
      continuous_outputs(tr, context_.x.data());
      record(tr);
      next_record_ += record_period_;
    }
    return;
  }
  for (;;) {
    const bool record_first = next_record_ < hit;
    const double target = record_first ? diagram_.seconds(next_record_) : t_hit;
    double reached = t_;
    ContinuousIntegrator::Status status;
    if (target <= t_) {
      // Already there (an event landed on a recording instant or on the hit itself).
      status = ContinuousIntegrator::Status::kReachedTarget;
      reached = target;
      std::copy_n(context_.x.data(), diagram_.nx, x_work_.data());
    } else
    {
      try {
        status = integrator_->advance(target, t_hit, every_step, x_work_.data(), &reached);
      } catch (const RunError&) {
        rethrow_block_failure();
        throw;
      }
      rethrow_block_failure();
    }
    t_ = reached;
    std::copy_n(x_work_.data(), diagram_.nx, context_.x.data());
    check_finite(t_);
    maybe_report_progress();
    switch (status) {
      case ContinuousIntegrator::Status::kRoot:
        handle_event();
        if (every_step) record(t_);
        continue;
      case ContinuousIntegrator::Status::kStep:
        continuous_outputs(t_, context_.x.data());
        record(t_);
        continue;
      case ContinuousIntegrator::Status::kReachedTarget:
        if (!record_first) {
          t_ = t_hit;  // exactly, whatever the solver's last rounding
          return;
        }
        continuous_outputs(t_, context_.x.data());
        // An event recorded with the steps may sit exactly on this grid instant: once is enough.
        if (!(every_step && stats_.rows > 0 && rows_[rows_.size() - row_width_] == t_)) record(t_);
        next_record_ += record_period_;
        continue;
    }
  }
}

void Simulator::maybe_report_progress() {
  if (!options_.progress) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_progress_ < std::chrono::milliseconds(100)) return;
  last_progress_ = now;
  options_.progress(t_, diagram_.seconds(diagram_.stop_tick));
}

void Simulator::advance_to(Tick end) {
  if (!initialized_) initialize();
  end = std::min(end, diagram_.stop_tick);
  if (hit_pending_ && tick_ < end) {
    hit_pending_ = false;
    complete_step();
  }
  while (tick_ < end) {
    const Tick hit = std::min(context_.next_hit_after(tick_), end);
    integrate_to(hit);
    tick_ = hit;
    t_ = diagram_.seconds(tick_);
    if (options_.defer_end_hit && tick_ == end) {
      continuous_outputs(t_, context_.x.data());
      hit_pending_ = true;
      break;
    }
    complete_step();
  }
}

bool Simulator::complete_step() {
  if (interval_active_) {
    apply_coupled_inputs(t_);
    if (coupling_ == CouplingScheme::kStrong && tick_ == interval_end_ && !end_exchange_interval()) return false;
  }
  const auto due = context_.due_at(tick_);
  if (due) do_hit(due);
  if (record_steps_ || tick_ == next_record_) {
    if (!due) continuous_outputs(t_, context_.x.data());
    record(t_);
    if (tick_ == next_record_) next_record_ += record_period_;
  }
  if (due & coupling_mask_) begin_exchange_interval();
  maybe_report_progress();
  return true;
}

void Simulator::continuous_outputs(double t, const double* x, bool unfrozen) {
  if (interval_active_) apply_coupled_inputs(t);
  context_.outputs_continuous(t, x, unfrozen);
}

void Simulator::apply_coupled_inputs(double t) {
  // Linear in time between the interval's start value and its end value (the extrapolated
  // one under second-order, the current iterate under strong).
  const double s = (t - interval_t0_) / interval_length_;
  const double* y0 = y_start_.data();
  const double* y1 = y_end_.data();
  for (std::size_t k = 0; k < coupled_signals_.size(); k += 2) {
    double* y = context_.signals.data() + coupled_signals_[k];
    for (int i = 0; i < coupled_signals_[k + 1]; ++i, ++y0, ++y1) y[i] = *y0 + s * (*y1 - *y0);
  }
}

void Simulator::begin_exchange_interval() {
  // The coupled outputs of the hit just made start the interval; the previous start gives the
  // slope of the extrapolation (none at the first interval: held).
  std::copy(y_start_.begin(), y_start_.end(), y_prev_.begin());
  double* out = y_start_.data();
  for (std::size_t k = 0; k < coupled_signals_.size(); k += 2)
    out = std::copy_n(context_.signals.data() + coupled_signals_[k], coupled_signals_[k + 1], out);
  for (std::size_t i = 0; i < y_end_.size(); ++i) y_end_[i] = have_start_ ? 2.0 * y_start_[i] - y_prev_[i] : y_start_[i];
  have_start_ = true;
  interval_t0_ = t_;
  interval_length_ = diagram_.seconds(coupling_period_);
  interval_end_ = tick_ + coupling_period_;
  interval_active_ = true;
  if (coupling_ == CouplingScheme::kStrong) {
    iteration_ = 0;
    omega_ = diagram_.spec.coupling.initial_relaxation;
    save_checkpoint();
  }
}

bool Simulator::end_exchange_interval() {
  // The coupled blocks' answer to the continuous part's state at the interval's end: their
  // update over the interval from the inputs at its end, then their outputs.
  continuous_outputs(t_, context_.x.data());
  context_.update_at_interval_end(t_, coupled_);
  context_.outputs_of(t_, context_.x.data(), coupled_);
  double* out = y_trial_.data();
  for (std::size_t k = 0; k < coupled_signals_.size(); k += 2)
    out = std::copy_n(context_.signals.data() + coupled_signals_[k], coupled_signals_[k + 1], out);
  double rr = 0.0, yy = 0.0;
  for (std::size_t i = 0; i < y_trial_.size(); ++i) {
    residual_[i] = y_trial_[i] - y_end_[i];
    rr += residual_[i] * residual_[i];
    yy += y_trial_[i] * y_trial_[i];
  }
  const double relative = yy > 0.0 ? std::sqrt(rr / yy) : std::sqrt(rr);
  ++iteration_;
  const auto& spec = diagram_.spec.coupling;
  if (!std::isfinite(relative))
    throw RunError("strong coupling: the exchanged outputs are not finite at t = " + significant(t_, 10) + " s");
  if (relative <= spec.tolerance) {
    ++stats_.coupling_intervals;
    stats_.coupling_iterations += iteration_;
    stats_.coupling_max_iterations = std::max(stats_.coupling_max_iterations, iteration_);
    stats_.coupling_max_residual = std::max(stats_.coupling_max_residual, relative);
    stats_.coupling_iterations_per_interval.push_back(iteration_);
    stats_.coupling_residual_per_interval.push_back(relative);
    return true;
  }
  if (iteration_ >= spec.max_iterations)
    throw RunError("strong coupling did not converge over [" + significant(interval_t0_, 10) + ", " + significant(t_, 10) +
                   "] s: relative residual " + significant(relative, 3) + " > tolerance " + significant(spec.tolerance, 3) +
                   " after " + std::to_string(iteration_) +
                   " iterations (raise coupling/max_iterations or coupling/tolerance, or shorten the coupled block's period)");
  // Aitken's dynamic relaxation (Kuttler and Wall 2008): omega_i = -omega_{i-1} r_{i-1}.(r_i -
  // r_{i-1}) / |r_i - r_{i-1}|^2, from the second correction of the interval on.
  if (iteration_ > 1 && spec.relaxation == CouplingRelaxation::kAitken) {
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < residual_.size(); ++i) {
      const double d = residual_[i] - residual_prev_[i];
      num += residual_prev_[i] * d;
      den += d * d;
    }
    if (den > 0.0) omega_ = -omega_ * num / den;
  }
  for (std::size_t i = 0; i < y_end_.size(); ++i) y_end_[i] += omega_ * residual_[i];
  std::copy(residual_.begin(), residual_.end(), residual_prev_.begin());
  roll_back();
  return false;
}

void Simulator::save_checkpoint() {
  auto& c = checkpoint_;
  std::copy(context_.x.begin(), context_.x.end(), c.x.begin());
  std::copy(context_.xd.begin(), context_.xd.end(), c.xd.begin());
  std::copy(context_.xd_next.begin(), context_.xd_next.end(), c.xd_next.begin());
  std::copy(context_.signals.begin(), context_.signals.end(), c.signals.begin());
  std::copy(context_.modes.begin(), context_.modes.end(), c.modes.begin());
  c.tick = tick_;
  c.t = t_;
  c.next_record = next_record_;
  c.row_values = rows_.size();
  c.sample_hits = stats_.sample_hits;
  c.critical_hits = stats_.critical_hits;
  c.events = stats_.events;
  c.rows = stats_.rows;
  for (auto& cb : diagram_.blocks) cb.block->save_state();
}

void Simulator::roll_back() {
  const auto& c = checkpoint_;
  std::copy(c.x.begin(), c.x.end(), context_.x.begin());
  std::copy(c.xd.begin(), c.xd.end(), context_.xd.begin());
  std::copy(c.xd_next.begin(), c.xd_next.end(), context_.xd_next.begin());
  std::copy(c.signals.begin(), c.signals.end(), context_.signals.begin());
  std::copy(c.modes.begin(), c.modes.end(), context_.modes.begin());
  tick_ = c.tick;
  t_ = c.t;
  next_record_ = c.next_record;
  rows_.resize(c.row_values);  // the rows of the rejected iterate go (shrinking never allocates)
  stats_.sample_hits = c.sample_hits;
  stats_.critical_hits = c.critical_hits;
  stats_.events = c.events;
  stats_.rows = c.rows;
  for (auto& cb : diagram_.blocks) cb.block->restore_state();
  // The integrator restarts from the checkpoint, as it did at the interval's hit.
  if (has_continuous_) {
    std::copy(context_.x.begin(), context_.x.end(), x_work_.begin());
    integrator_->reset(t_, x_work_.data());
    continuous_outputs(t_, context_.x.data());
  }
}

void Simulator::finish() {
  if (finished_) return;
  finished_ = true;
  std::string failures;
  for (auto& cb : diagram_.blocks) {
    try {
      cb.block->finish();
    } catch (const std::exception& e) {
      failures += (failures.empty() ? "" : "; ") + ("block '" + cb.id + "': " + e.what());
    }
  }
  if (integrator_) {
    const auto s = integrator_->stats();
    stats_.solver_steps = s.steps;
    stats_.rhs_evaluations = s.rhs_evaluations;
  }
  stats_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  if (!failures.empty()) throw RunError("finishing failed: " + failures);
}

SimulationResult Simulator::take_result() {
  SimulationResult r;
  r.columns = columns_;
  r.units = units_;
  r.data = std::move(rows_);
  r.stats = stats_;
  rows_.clear();
  return r;
}

SimulationResult Simulator::run() {
  std::string error;
  try {
    initialize();
    advance_to(diagram_.stop_tick);
  } catch (const RunError& e) {
    error = e.what();
  } catch (const InputError& e) {
    if (!initialized_) {
      // Refused before the first step (a co-simulation server rejecting a block): bad
      // input, not a failed run, so the caller exits 2; nothing was recorded.
      try {
        finish();
      } catch (const std::exception&) {
      }
      throw;
    }
    error = e.what();
  } catch (const std::exception& e) {
    error = std::string("a block failed at t = ") + significant(t_, 10) + " s: " + e.what();
  }
  try {
    finish();
  } catch (const std::exception& e) {
    if (error.empty()) error = e.what();
  }
  SimulationResult r = take_result();
  r.ok = error.empty();
  r.error = error;
  return r;
}

SimulationResult simulate_file(const std::filesystem::path& path, const std::vector<Override>& overrides,
                               SimulationOptions options) {
  auto diagram = compile_diagram(load_diagram(path, overrides));
  Simulator sim(*diagram, std::move(options));
  return sim.run();
}

void write_csv(const SimulationResult& result, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.string().c_str(), "w");
  if (!f) throw RunError("cannot write " + path.string());
  // Shortest round-trip text (std::to_chars) in a buffer flushed now and then: printf's
  // "%.17g" was a fifth of a whole small run.
  std::string text;
  for (std::size_t c = 0; c < result.columns.size(); ++c) text += (c ? "," : "") + csv_field(result.columns[c]);
  text += '\n';
  const std::size_t w = result.columns.size();
  bool written = true;
  for (std::size_t r = 0; r < result.rows(); ++r) {
    for (std::size_t c = 0; c < w; ++c) {
      if (c) text += ',';
      append_number(text, result.data[r * w + c]);
    }
    text += '\n';
    if (text.size() > (1u << 16)) {
      written = written && std::fwrite(text.data(), 1, text.size(), f) == text.size();
      text.clear();
    }
  }
  written = written && std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !written) throw RunError("cannot write " + path.string());
}

SimulationResult read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(ErrorLocation{path.string(), "", ""}, "cannot open the file");
  SimulationResult r;
  long row = 1;
  auto where = [&] { return ErrorLocation{path.string(), "", "line " + std::to_string(row)}; };
  std::vector<std::string> cells;
  try {
    if (!read_csv_record(in, r.columns)) throw InputError(ErrorLocation{path.string(), "", ""}, "empty CSV file");
    while (read_csv_record(in, cells)) {
      ++row;
      if (cells.size() == 1 && cells[0].empty()) continue;
      for (const auto& cell : cells) {
        char* end = nullptr;
        const double v = std::strtod(cell.c_str(), &end);
        if (end == cell.c_str() || *end != '\0') throw InputError(where(), "not a number: " + cell);
        r.data.push_back(v);
      }
      if (cells.size() != r.columns.size())
        throw InputError(where(), "expected " + std::to_string(r.columns.size()) + " values, got " + std::to_string(cells.size()));
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(where(), e.what());
  }
  return r;
}

}  // namespace aeroblocks
