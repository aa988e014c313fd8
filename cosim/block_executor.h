// Drives one block outside a diagram: the co-simulation server's stepper (and the in-process
// reference in tests). Inputs and outputs are packed port after port into one flat array each,
// which is also their layout on the wire. After construction no method allocates.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "runtime/core/block.h"

namespace aeroblocks::cosim {

// Gives a block's inherited inputs their widths and lets it size its outputs and states, as
// the diagram compiler does: resolve_input_width for each kInheritWidth port, then
// on_input_widths(widths). Throws std::invalid_argument if a fixed width differs.
void resolve_input_widths(Block& block, std::span<const int> widths);

class BlockExecutor {
 public:
  // The block's widths must be resolved. Allocates the buffers and sets the initial state
  // (initial_state()); does not call initialize().
  explicit BlockExecutor(Block& block);

  Block& block() { return block_; }
  int total_input_width() const { return static_cast<int>(u_.size()); }
  int total_output_width() const { return static_cast<int>(y_.size()); }

  std::span<double> packed_inputs() { return u_; }
  std::span<const double> packed_outputs() const { return y_; }
  std::span<double> discrete_state() { return xd_; }
  std::span<int> modes() { return modes_; }

  // outputs() at time t from the current inputs and state.
  void evaluate_outputs(double t, bool integrating);
  // discrete_update() at time t from the current inputs and state, then applies the next
  // state and calls commit_discrete_update(), as the simulator does at a hit.
  void discrete_update(double t);

 private:
  BlockContext context(double t, bool integrating);

  Block& block_;
  std::vector<double> u_, y_, x_, xd_, xd_next_;
  std::vector<int> modes_;
  std::vector<const double*> u_ptr_;
  std::vector<double*> y_ptr_;
  std::vector<int> u_width_, y_width_;
};

}  // namespace aeroblocks::cosim
