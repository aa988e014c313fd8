// fmi.input: where an input of an exported FMU enters the diagram (docs/fmi.md). A stateless
// discrete source, held between its hits like discrete.zoh: at each hit it outputs its external
// value, which the FMU binds to the input variables the importer sets (fmi2SetReal) before
// each fmi2DoStep; run in process (nothing bound) it outputs `start`. The FMU processes the
// hit at a step's start after the inputs are set (SimulationOptions::defer_end_hit).
#pragma once

#include <Eigen/Dense>

#include "runtime/core/registry.h"

namespace aeroblocks::blocks {

class FmiInput final : public Block {
 public:
  explicit FmiInput(const BlockConfig& config);
  static BlockSchema schema();

  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  bool is_rate_transition() const override { return true; }

  int width() const { return static_cast<int>(start_.size()); }
  const Eigen::VectorXd& start() const { return start_; }
  // The FMU points the block at its input values (width() doubles, alive for the run);
  // nullptr: sample `start` again.
  void bind(const double* values) { bound_ = values; }

 private:
  Eigen::VectorXd start_;
  const double* bound_ = nullptr;
};

}  // namespace aeroblocks::blocks
