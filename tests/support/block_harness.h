// Drives one block outside any diagram, for unit tests: set inputs and state, call each
// evaluation method, read the results. Widths of inherited inputs are given explicitly.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/core/block.h"
#include "runtime/core/registry.h"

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

  std::vector<double>& x() { return x_; }
  std::vector<double>& xd() { return xd_; }
  std::vector<int>& modes() { return modes_; }

  // Evaluates every output (integrating=false lets the block set its modes from inputs).
  std::vector<double> output(int port, bool integrating = false);
  std::vector<double> output(const std::string& port, bool integrating = false);
  std::vector<double> derivatives();
  std::vector<double> zero_crossings();
  void on_zero_crossing(const std::vector<int>& directions);
  // Computes the next discrete state, applies it and commits (as the simulator does at a hit),
  // returning the outputs of every port as computed before the update.
  void step_discrete();

  // Integrates the continuous state with classical RK4 over [t, t + duration] with inputs
  // held (a second method against which blocks' closed forms are checked).
  void integrate(double duration, int steps);

 private:
  BlockContext context(bool integrating);
  void evaluate_outputs(bool integrating);

  std::unique_ptr<Block> block_;
  double t_ = 0.0;
  std::vector<std::vector<double>> u_;
  std::vector<const double*> u_ptr_;
  std::vector<int> u_width_;
  std::vector<std::vector<double>> y_;
  std::vector<double*> y_ptr_;
  std::vector<int> y_width_;
  std::vector<double> x_, xd_;
  std::vector<int> modes_;
};

}  // namespace aeroblocks::testing
