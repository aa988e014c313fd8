// Drives one block outside any diagram, for unit tests: set inputs and state, call each
// evaluation method, read the results. Widths of inherited inputs are given explicitly.
// The buffers are a StandaloneBlock's (the same the co-simulation server steps blocks with).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/core/block.h"
#include "runtime/core/registry.h"
#include "runtime/sim/standalone_block.h"

namespace aeroblocks::testing {

class BlockHarness {
 public:
  // input_widths: for each input port, the width to use where it is kInheritWidth
  // (missing entries: 1).
  BlockHarness(const std::string& type, const nlohmann::json& params,
               std::vector<int> input_widths = {},
               std::optional<SampleTime> sample_time = std::nullopt,
               std::map<std::string, double> diagram_parameters = {});

  Block& block() { return *block_; }
  const Block& block() const { return *block_; }

  void set_time(double t) { t_ = t; }
  void set_input(int port, std::vector<double> value);
  void set_input(const std::string& port, std::vector<double> value);

  std::vector<double>& x() { return state_->continuous_state(); }
  std::vector<double>& xd() { return state_->discrete_state(); }
  std::vector<int>& modes() { return state_->modes(); }

  // Evaluates every output (integrating=false lets the block set its modes from inputs).
  std::vector<double> output(int port, bool integrating = false);
  std::vector<double> output(const std::string& port, bool integrating = false);
  std::vector<double> derivatives();
  std::vector<double> zero_crossings();
  // A located event: jump_continuous_state and on_zero_crossing from the current state.
  void on_zero_crossing(const std::vector<int>& directions);
  // Computes the next discrete state, applies it and commits (as the simulator does at a hit),
  // returning the outputs of every port as computed before the update.
  void step_discrete();

  // Integrates the continuous state with classical RK4 over [t, t + duration] with inputs
  // held (a second method against which blocks' closed forms are checked).
  void integrate(double duration, int steps);

 private:
  BlockContext context(bool integrating) { return state_->context(t_, integrating); }

  std::unique_ptr<Block> block_;
  std::unique_ptr<StandaloneBlock> state_;
  double t_ = 0.0;
};

}  // namespace aeroblocks::testing
