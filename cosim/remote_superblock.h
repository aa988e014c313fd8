// A superblock served remotely (docs/cosim.md, "Remote superblocks"): the body of a superblock
// with "remote" runs as one block, both as the client's local declaration (ports, widths, rate)
// and in `aeroblocks serve`, which builds it from the registry like any other block and steps
// it with StandaloneBlock. The block compiles its body (an inline diagram, sent whole in the
// handshake as its "body" parameter) and runs it at each call in a DiagramContext of its own:
// outputs of every inner block in the body's schedule from the state before the hit, then the
// discrete updates.
//
// Only bodies without continuous states or zero crossings and with at most one discrete rate
// (constant and inherited blocks beside it) qualify; others are refused when the widths are
// known, i.e. while the client compiles its diagram, before anything connects.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "runtime/core/block.h"
#include "runtime/core/registry.h"
#include "runtime/graph/compiler.h"
#include "runtime/sim/diagram_context.h"

namespace aeroblocks::cosim {

// Adds the block type kRemoteSuperblockType (runtime/graph/superblock.h) to the registry
// (once; install_remote_blocks() calls it).
void register_remote_superblock_block();

class RemoteSuperblockBody final : public Block {
 public:
  static BlockSchema schema();
  explicit RemoteSuperblockBody(const BlockConfig& config);
  ~RemoteSuperblockBody() override;

  // Compiles the body with these input widths, sizes the outputs and takes the body's rate.
  void on_input_widths(std::span<const int> widths) override;
  void initialize() override;
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override;
  void discrete_update(const BlockContext& ctx, std::span<double> xd_next) override;
  void commit_discrete_update() override;
  void finish() override;
  // The hash (protocol.h's parameter_hash) of every inner block's resolved numeric parameters,
  // values read from reference data included: the handshake compares the two sides' (the
  // body's text alone cannot show that their data files differ). Known once widths are.
  const std::string& body_hash() const { return body_hash_; }
  bool can_snapshot(std::string* why) const override {
    *why = "a remote superblock's state lives in its server";
    return false;
  }

 private:
  [[noreturn]] void refuse(const std::string& inner, const std::string& message) const;
  // Writes the inputs into the port sources' signals and evaluates every inner block.
  void evaluate(double t, const double* const* u, bool integrating) const;

  std::string id_, file_, body_hash_;
  nlohmann::ordered_json body_;
  ParamEnvironment env_;
  std::vector<std::string> input_names_, output_names_;
  std::vector<std::vector<std::string>> input_targets_;  // per input port: inner "block.port"s
  std::vector<std::string> output_sources_;              // per output port: inner "block.port"

  std::unique_ptr<CompiledDiagram> diagram_;
  // The body's values (signals, discrete state, modes) and its evaluation; outputs() is const
  // for the outer block, not for the body it runs.
  std::unique_ptr<DiagramContext> context_;
  std::vector<int> port_source_;   // per input port: its source block's index
  std::vector<char> skip_;         // per block: a port source (not evaluated)
  std::vector<char> evaluated_;    // per block: not a port source (what each call evaluates)
  std::vector<int> output_signal_;  // per output port: offset in the body's signals
  mutable std::vector<double> last_u_;  // the inputs of the last evaluation
};

}  // namespace aeroblocks::cosim
