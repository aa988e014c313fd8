// fmi.cosim: an FMI 2.0 co-simulation FMU as a discrete block (docs/blocks.md, docs/fmi.md).
// At each hit t_k it outputs the FMU's outputs at t_k (held until the next hit), then sets the
// FMU's inputs to u(t_k) and calls fmi2DoStep(t_k, period), whose outputs it keeps as its
// discrete state for the hit t_k+1: the signals a zero-order hold sampling the FMU would show. The FMU is unzipped, checked and
// loaded when the block is built (a bad FMU is bad input), instantiated in initialize().
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "fmi/fmu_import.h"
#include "runtime/core/registry.h"

namespace aeroblocks::fmi {

class FmiCosimBlock final : public Block {
 public:
  explicit FmiCosimBlock(const BlockConfig& config);
  ~FmiCosimBlock() override;
  static BlockSchema schema();

  void initialize() override;
  void initial_state(std::span<double> x0, std::span<double> xd0, std::span<int> modes0) const override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  void finish() override;
  bool can_snapshot(std::string* why) const override {
    *why = "an FMU's state lives in its own library (this block does not use fmi2GetFMUstate)";
    return false;
  }

  // For the logger callback: the FMU's last message.
  void logged(const std::string& message) { last_message_ = message; }

 private:
  [[noreturn]] void fail(const std::string& function, int status) const;
  void release();

  std::string id_, file_;
  std::string fmu_path_;
  std::unique_ptr<LoadedFmu> fmu_;
  std::vector<fmi2ValueReference> input_refs_, output_refs_, parameter_refs_;
  std::vector<double> parameter_values_;
  double period_ = 0.0, offset_ = 0.0;
  std::vector<double> initial_outputs_;
  fmi2Component instance_ = nullptr;
  std::string last_message_;
  std::unique_ptr<fmi2CallbackFunctions> callbacks_;
};

}  // namespace aeroblocks::fmi
