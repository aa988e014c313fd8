// Linearization of a whole diagram about an operating point:
//   dx/dt = A dx + B du,   dy = C dx + D du
// over the continuous states only, by central finite differences of the diagram's
// continuous right-hand side (DiagramContext::derivatives after outputs_continuous), with
// every block's modes frozen at the operating point.
//
// Inputs are output ports of source blocks (blocks without inputs or states): the source is
// replaced by an external signal u0 + du, u0 its value at the operating point. Outputs are any
// continuous-rate signals.
//
// Discrete blocks: a discrete block whose outputs reach the continuous part makes the model
// sampled-data, with no continuous-time A. The default refuses such a diagram and names the
// blocks; DiscretePolicy::kHold instead holds their outputs at their values after
// initialization (the loop is then open at those blocks). Discrete blocks that reach no
// continuous block do not affect A, B, C, D and are ignored.
#pragma once

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

#include "runtime/graph/compiler.h"
#include "runtime/sim/diagram_context.h"

namespace aeroblocks::analysis {

enum class OperatingPoint {
  kInitial,      // the initial state, after initialization (outputs of every block at t0)
  kEquilibrium,  // x with dx/dt = 0 near the initial state (Newton, minimum-norm steps)
};
enum class DiscretePolicy { kRefuse, kHold };

struct LinearizeOptions {
  std::vector<std::string> inputs;   // "block.port" of source blocks
  std::vector<std::string> outputs;  // "block.port"
  OperatingPoint about = OperatingPoint::kInitial;
  DiscretePolicy discrete = DiscretePolicy::kRefuse;
  // Central-difference step for state j and input j: relative_step * max(|value|, 1).
  double relative_step = 1e-6;
};

struct LinearModel {
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> state_names;   // "wing.x[0]"
  std::vector<std::string> state_labels;  // a recorded signal equal to the state ("theta"), or ""
  std::vector<std::string> input_names;   // "flap.y[2]"
  std::vector<std::string> output_names;  // "wing.q[1]"
  Eigen::VectorXd x0, u0, y0;             // the operating point
  double t0 = 0.0;
  std::string about;                      // "initial state" / "equilibrium"
  std::vector<std::string> held_discrete; // blocks held constant (DiscretePolicy::kHold)
  std::string file;

  nlohmann::ordered_json to_json() const;
};

// Repeated linearizations of one compiled diagram (its layout fixed at construction).
class Linearizer {
 public:
  Linearizer(std::unique_ptr<CompiledDiagram> diagram, LinearizeOptions options);
  ~Linearizer();

  // The full model (A, B, C, D, names, operating point).
  LinearModel linearize();
  // A only (the fast path for sweeps).
  Eigen::MatrixXd state_matrix();

  int num_states() const { return diagram_->nx; }
  const CompiledDiagram& diagram() const { return *diagram_; }

 private:
  struct Port {
    std::string name;
    int block = -1;
    int signal = 0;
    int width = 0;
  };
  void prepare_operating_point();
  // xdot (and y when non-null) at (x, u) with frozen modes.
  void evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& xdot, Eigen::VectorXd* y);
  Eigen::MatrixXd jacobian_x(const Eigen::VectorXd& x, const Eigen::VectorXd& u);
  Port find_port(const std::string& text, bool as_input) const;
  void find_equilibrium();
  std::vector<std::string> state_labels();

  std::unique_ptr<CompiledDiagram> diagram_;
  LinearizeOptions options_;
  std::unique_ptr<DiagramContext> context_;
  std::vector<Port> inputs_, outputs_;
  int nu_ = 0, ny_ = 0;
  Eigen::VectorXd x0_, u0_;
  std::vector<std::string> held_;
  bool prepared_ = false;
};

// Compiles `spec` and linearizes it.
LinearModel linearize(DiagramSpec spec, const LinearizeOptions& options = {});

// Names of the continuous states: "<block id>.x[<i>]" in state order.
std::vector<std::string> state_names(const CompiledDiagram& diagram);

}  // namespace aeroblocks::analysis
