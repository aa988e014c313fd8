// Drives one block outside a diagram: the co-simulation server hosts a block with it, the
// unit-test harness and the benchmarks drive one. Inputs and outputs are packed port after port
// into one flat array each (also their layout on the co-simulation wire). The diagram keeps its
// own packed buffers for all blocks (DiagramContext); this is the one-block equivalent.
// After construction no method allocates.
#pragma once

#include <span>
#include <vector>

#include "runtime/core/block.h"

namespace aeroblocks {

// Gives a block's inherited inputs their widths and lets it size its outputs and states, as
// the diagram compiler does: resolve_input_width for each kInheritWidth port, then
// on_input_widths(widths). Throws std::invalid_argument if a fixed width differs.
void resolve_input_widths(Block& block, std::span<const int> widths);

class StandaloneBlock {
 public:
  // The block's widths must be resolved. Allocates the buffers and sets the initial state
  // (initial_state()); does not call initialize().
  explicit StandaloneBlock(Block& block);

  Block& block() { return block_; }
  int total_input_width() const { return static_cast<int>(u_.size()); }
  int total_output_width() const { return static_cast<int>(y_.size()); }

  std::span<double> packed_inputs() { return u_; }
  std::span<const double> packed_outputs() const { return y_; }
  // One port's slice of the packed arrays.
  std::span<double> input(int port);
  std::span<const double> output(int port) const;

  std::vector<double>& continuous_state() { return x_; }
  std::vector<double>& discrete_state() { return xd_; }
  std::vector<int>& modes() { return modes_; }

  // The block's context at time t over these buffers (integrating: modes are read-only).
  BlockContext context(double t, bool integrating);
  // outputs() at time t from the current inputs and state.
  void evaluate_outputs(double t, bool integrating);
  // discrete_update() at time t from the current inputs and state, then applies the next
  // state and calls commit_discrete_update(), as the simulator does at a hit.
  void discrete_update(double t);

 private:
  Block& block_;
  std::vector<double> u_, y_, x_, xd_, xd_next_;
  std::vector<int> modes_;
  std::vector<const double*> u_ptr_;
  std::vector<double*> y_ptr_;
  std::vector<int> u_width_, y_width_;
};

}  // namespace aeroblocks
