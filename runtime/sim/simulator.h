// The hybrid simulator: one loop over sample hits, continuous integration between them.
//
// Timing contract (each sentence is backed by a test in tests/runtime/simulator_test.cc, the
// coupling ones in tests/runtime/coupling_test.cc; docs/semantics.md explains the reasons):
//
//   initialize():
//     x, xd, modes <- every block's initial state
//     t <- start;  outputs of every block at t (modes set from values)
//     if start is a sample hit: do_hit(start)
//     record(start)
//     if start is a hit of the coupled rate: begin_interval()
//   advance_to(stop):
//     while t < stop:
//       t_hit <- min(next sample hit after t, stop)      // integer ticks: offset + k*period
//       integrate x' = f(t, x, u) from t to t_hit with modes frozen, the coupled outputs
//       (if any) taken as y_k + (t - t_k)/T (y_end - y_k); on the way
//         - at each zero crossing t_z: switch modes (on_zero_crossing) and jump states
//           (jump_continuous_state), both from the state at t_z and applied together;
//           restart the solver from the new state; (when recording every step) record(t_z)
//         - at each recording instant t_r < t_hit: record(t_r), from dense output (no restart)
//       t <- t_hit
//       if strong and t ends the interval: end_interval(); if not converged: continue
//       if t is a sample hit: do_hit(t)
//       if t is a recording instant (or recording every step): record(t)
//       if t is a hit of the coupled rate: begin_interval()
//   begin_interval():                                   // second-order and strong only
//     y_k <- the coupled blocks' outputs;  y_end <- 2 y_k - y_k-1 (y_k at the first interval)
//     strong: checkpoint x, xd, modes, signals, recorder position, every block's save_state()
//   end_interval():                                     // strong only
//     the coupled blocks update over [t_k, t] from their inputs at t, then their outputs y~
//     if |y~ - y_end| <= tolerance |y~|: converged (their state stands; do_hit(t) follows and
//       does not update them again)
//     else if max_iterations reached: fail (rows before t_k kept)
//     else y_end += omega (y~ - y_end) (Aitken), restore the checkpoint (rows after it dropped,
//       blocks' restore_state(), the solver restarted at t_k)
//   recording instants: output.period, else every step plus the default grid
//     (default_record_period: (stop - start) / 1000 rounded down to 1, 2 or 5 x 10^k s)
//   do_hit(t):
//     outputs of continuous blocks and of due discrete blocks, in topological order, from
//       the state before the hit: y_k = g(x_d[k], u_k)
//     every due block computes x_d[k+1] = f(x_d[k], u_k) into a separate buffer
//     all next states are applied together, then committed (strong: the coupled blocks'
//       updates are left to end_interval)
//     if a due discrete output that reaches a continuous block changed, or the coupled rate
//       is due under second-order or strong: the solver restarts at t (a "critical" hit);
//       otherwise it continues with its history
//   record(t): the recorded signals as they are after everything that happened at t
//
// A failure (solver error, NaN or Inf in the state, a block's error) ends the run: run()
// returns ok = false with the message, and every row recorded before it is kept.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "runtime/graph/compiler.h"
#include "runtime/sim/diagram_context.h"
#include "runtime/solver/integrator.h"

namespace aeroblocks {

struct SimulationStats {
  long sample_hits = 0;
  long critical_hits = 0;  // hits that restarted the solver
  long events = 0;         // located zero crossings
  long solver_steps = 0;
  long rhs_evaluations = 0;
  long rows = 0;
  double wall_seconds = 0.0;
  std::string method;      // the integration method actually used
  // Coupling (docs/semantics.md, "Coupling schemes"): the scheme besides staggered that the
  // diagram uses ("staggered" when none), and under strong the exchange intervals converged,
  // the iterations they took in all, the most in one, and the largest final relative
  // residual; per interval, its iterations and final residual (in time order).
  std::string coupling = "staggered";
  long coupling_intervals = 0;
  long coupling_iterations = 0;
  int coupling_max_iterations = 0;
  double coupling_max_residual = 0.0;
  std::vector<int> coupling_iterations_per_interval;
  std::vector<double> coupling_residual_per_interval;
};

struct SimulationResult {
  std::vector<std::string> columns;  // "t" first
  std::vector<std::string> units;    // per column, as the blocks declare them ("" unknown); may be empty
  std::vector<double> data;          // row-major, columns.size() per row
  bool ok = true;
  std::string error;
  SimulationStats stats;

  std::size_t rows() const { return columns.empty() ? 0 : data.size() / columns.size(); }
  double at(std::size_t row, std::size_t column) const { return data[row * columns.size() + column]; }
  int column(const std::string& name) const;  // -1 if absent
  std::vector<double> series(const std::string& name) const;
};

struct SimulationOptions {
  // Called now and then (about 10 times a second of wall time) with the simulated time.
  std::function<void(double t, double stop)> progress;
  // Co-simulation slave (an exported FMU): the sample hit at the end of advance_to(end), and
  // the one at the start in initialize(), are left pending and processed at the start of the
  // next advance_to, so that inputs set between two calls are those that hit sees. The
  // signals after advance_to(end) are those just before the hit at end. Not with strong
  // coupling (its intervals end at hits).
  bool defer_end_hit = false;
};

class Simulator final : private OdeSystem {
 public:
  explicit Simulator(CompiledDiagram& diagram, SimulationOptions options = {});
  ~Simulator() override;

  // The whole run: initialize(), advance_to(stop), finish(). Never throws for a failed run.
  SimulationResult run();

  // Step-wise use (tests, co-simulation, analysis). These throw RunError on failure.
  void initialize();
  void advance_to(Tick tick);
  void finish();
  SimulationResult take_result();

  double time() const { return t_; }
  Tick tick() const { return tick_; }
  DiagramContext& context() { return context_; }
  const SimulationStats& stats() const { return stats_; }

 private:
  // OdeSystem: the continuous part for the integrator.
  int size() const override { return std::max(diagram_.nx, 1); }
  int num_roots() const override { return diagram_.nzc; }
  int rhs(double t, const double* x, double* xdot) override;
  int roots(double t, const double* x, double* g) override;
  std::span<const int> modes() const override { return context_.modes; }
  bool affine_in_state() const override { return affine_; }

  void integrate_to(Tick hit);
  // Everything after integrating to a hit: its discrete updates, record, coupling interval.
  // False when the strong scheme rolled the interval back.
  bool complete_step();
  void do_hit(std::uint64_t due);
  // Coupling (docs/semantics.md): continuous outputs with the coupled blocks' outputs set to
  // their value over the exchange interval at t; the interval's start (after its hit is
  // recorded), and under strong its end: true when converged, else rolled back to the start.
  void continuous_outputs(double t, const double* x, bool unfrozen = false);
  void apply_coupled_inputs(double t);
  void begin_exchange_interval();
  bool end_exchange_interval();
  void save_checkpoint();
  void roll_back();
  void handle_event();
  void record(double t);
  void check_finite(double t) const;
  void rethrow_block_failure();
  void maybe_report_progress();

  CompiledDiagram& diagram_;
  SimulationOptions options_;
  DiagramContext context_;
  std::unique_ptr<ContinuousIntegrator> integrator_;
  bool has_continuous_ = false;
  bool affine_ = false;  // every continuous block LTI with modes frozen
  double t_ = 0.0;
  Tick tick_ = 0;
  Tick record_period_ = 0;  // the recording grid, in ticks (> 0)
  bool record_steps_ = false;  // also every solver step, hit and event (no output.period)
  Tick next_record_ = 0;
  std::vector<double> x_work_;    // state returned by the integrator (size >= 1)
  std::vector<int> directions_;
  std::vector<double> rows_;
  std::size_t row_width_ = 1;
  std::vector<std::string> columns_;
  std::vector<std::string> units_;
  SimulationStats stats_;
  std::exception_ptr block_failure_;
  std::chrono::steady_clock::time_point started_, last_progress_;

  // Coupling state, all sized in the constructor (nothing allocates per interval).
  CouplingScheme coupling_ = CouplingScheme::kStaggered;
  std::uint64_t coupling_mask_ = 0;    // the coupled blocks' rate
  Tick coupling_period_ = 0;
  std::vector<char> coupled_;          // per block: under coupling_
  std::vector<int> coupled_signals_;   // (offset, width) pairs: the coupled blocks' outputs
  std::vector<double> y_prev_, y_start_, y_end_, y_trial_, residual_, residual_prev_;
  bool interval_active_ = false;
  bool have_start_ = false;
  double interval_t0_ = 0.0, interval_length_ = 0.0;
  Tick interval_end_ = 0;
  int iteration_ = 0;
  double omega_ = 0.0;
  struct Checkpoint {
    std::vector<double> x, xd, xd_next, signals;
    std::vector<int> modes;
    Tick tick = 0, next_record = 0;
    double t = 0.0;
    std::size_t row_values = 0;
    long sample_hits = 0, critical_hits = 0, events = 0, rows = 0;
  } checkpoint_;
  bool initialized_ = false;
  bool hit_pending_ = false;  // defer_end_hit: complete_step() not yet run at tick_
  bool integrator_started_ = false;
  bool finished_ = false;
};

// The recording grid of a diagram without output.period, in ticks: the largest 1, 2 or 5 times
// a power of ten seconds that is whole ticks and at most (stop - start) / 1000.
inline constexpr long kDefaultRecordIntervals = 1000;
Tick default_record_period(Tick span, double tick);

// Loads, compiles and runs a diagram file. Throws InputError for a bad diagram; a failed run
// comes back with ok = false.
SimulationResult simulate_file(const std::filesystem::path& path, const std::vector<Override>& overrides = {},
                               SimulationOptions options = {});

// CSV (RFC 4180, runtime/sim/csv.h): header "t,<names>", one row per recorded instant, each
// number the shortest text that reads back exactly (std::to_chars).
void write_csv(const SimulationResult& result, const std::filesystem::path& path);
SimulationResult read_csv(const std::filesystem::path& path);

}  // namespace aeroblocks
