// The values of one simulation of a compiled diagram (Drake's Context): the signal array,
// the continuous, discrete and mode state, and the per-block pointer tables that let every
// block read its inputs in place. The evaluation functions walk the compiled schedule; none
// of them allocates.
#pragma once

#include <cstdint>
#include <vector>

#include "runtime/graph/compiler.h"

namespace aeroblocks {

class DiagramContext {
 public:
  explicit DiagramContext(CompiledDiagram& diagram);

  // Initial continuous, discrete and mode state from every block.
  void set_initial_state();

  // Outputs of every block (initialization); blocks set their modes from values.
  void outputs_all(double t, const double* x);
  // Outputs of the continuous-rate blocks with modes frozen (inside the solver) or, with
  // unfrozen = true, letting them set their modes (after a discontinuity).
  void outputs_continuous(double t, const double* x, bool unfrozen = false);
  // At a sample hit: continuous blocks (modes frozen) and the discrete blocks due.
  void outputs_at_hit(double t, const double* x, std::uint64_t due);
  void derivatives(double t, const double* x, double* xdot);
  void zero_crossings(double t, const double* x, double* g);
  // At a located event at t (directions per crossing function, 0: none): every block with a
  // crossing switches its modes (on_zero_crossing) and may jump its continuous state
  // (jump_continuous_state), both from the state at t; the jumps are then applied together,
  // so the order of the blocks cannot matter. Updates `x` and `modes` in place.
  void on_zero_crossings(double t, const int* directions);
  // Every due block computes its next state from the current one; then all are applied.
  // Blocks marked deferred are left out (the strong coupling scheme updates them at the end
  // of their interval instead, with update_at_interval_end).
  void discrete_update(double t, std::uint64_t due);
  // Its two halves, for a block that runs a diagram inside its own discrete_update and
  // commit_discrete_update (the remote superblock body): the next states of the due blocks
  // into xd_next, then applied and committed.
  void compute_discrete_update(double t, std::uint64_t due);
  void apply_discrete_update(std::uint64_t due);
  void set_update_deferred(int block, bool deferred) { deferred_[block] = deferred; }
  // The strong scheme's update of the blocks in `member` (a flag per block) over the interval
  // ending at t, from the inputs at t (BlockContext::inputs_at_interval_end); all applied
  // together and committed. Then outputs_of() recomputes their outputs at t.
  void update_at_interval_end(double t, const std::vector<char>& member);
  // Outputs of the blocks in `member`, in schedule order; `integrating` as in BlockContext.
  void outputs_of(double t, const double* x, const std::vector<char>& member, bool integrating = false);

  // The discrete outputs that reach the continuous part, copied so that a hit can tell
  // whether it changed them (a discontinuity for the solver) or not.
  void snapshot_discrete_to_continuous(std::uint64_t due);
  bool discrete_to_continuous_changed(std::uint64_t due) const;

  // Bitmask of the rates hit at `tick`.
  std::uint64_t due_at(Tick tick) const;
  // The next hit strictly after `tick` over every rate (INT64_MAX if there is no rate).
  Tick next_hit_after(Tick tick) const;

  const CompiledDiagram& diagram() const { return diagram_; }
  CompiledDiagram& diagram() { return diagram_; }

  std::vector<double> signals;
  std::vector<double> x;
  std::vector<double> xd;
  std::vector<double> xd_next;
  std::vector<int> modes;

 private:
  BlockContext context(int b, double t, const double* x_all, bool integrating);
  void evaluate(int b, double t, const double* x_all, bool integrating);
  bool due(const CompiledBlock& cb, std::uint64_t mask) const {
    return cb.kind == RateKind::kDiscrete && (cb.rate_mask & mask) != 0;
  }

  CompiledDiagram& diagram_;
  std::vector<const double*> input_ptr_;  // flattened: block b's inputs from input_begin_[b]
  std::vector<int> input_begin_;
  std::vector<double*> output_ptr_;
  std::vector<int> output_begin_;
  std::vector<double> unconnected_;  // zeros read by unconnected inputs (editing only)
  std::vector<int> d2c_signals_;     // (offset, width) pairs of discrete outputs feeding the continuous part
  std::vector<int> d2c_block_;
  std::vector<double> d2c_snapshot_;
  std::vector<double> x_jump_;  // continuous state after an event's jumps
  std::vector<char> deferred_;  // per block: left out of discrete_update (strong coupling)
};

}  // namespace aeroblocks
