// The diagram compiler: builds the blocks of a DiagramSpec, connects their ports, resolves
// inherited widths and sample times, checks the graph (drivers, widths, algebraic loops),
// lays out the flat state and signal arrays, and orders evaluation.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/core/block.h"
#include "runtime/graph/diagram_spec.h"

namespace aeroblocks {

// A block's resolved rate.
enum class RateKind { kContinuous, kDiscrete, kConstant };

struct Rate {
  Tick period = 0;
  Tick offset = 0;
  double period_seconds = 0.0;
  double offset_seconds = 0.0;
  // The first hit at or after `tick` (hits are offset + k * period, k >= 0).
  Tick first_hit_at_or_after(Tick tick) const;
};

struct CompiledBlock {
  std::string id;
  std::unique_ptr<Block> block;
  RateKind kind = RateKind::kContinuous;
  std::uint64_t rate_mask = 0;  // discrete: the rates at whose hits it runs (bit i: rates[i])
  // Slices of the flat arrays.
  int x_offset = 0, nx = 0;
  int xd_offset = 0, nxd = 0;
  int mode_offset = 0, nmode = 0;
  int zc_offset = 0, nzc = 0;  // nzc is 0 unless the block runs at continuous rate
  std::vector<int> input_signal;   // per input port: offset of its driver in the signal array (-1: none)
  std::vector<int> input_width;
  std::vector<int> output_signal;  // per output port: offset in the signal array
  std::vector<int> output_width;
  bool feeds_continuous = false;   // a discrete/constant block whose outputs reach a continuous block
  // The scheme of its exchange with the continuous part (staggered unless it is a discrete
  // block that feeds the continuous part and the diagram or its override says otherwise).
  CouplingScheme coupling = CouplingScheme::kStaggered;
};

struct CompiledRecord {
  std::vector<std::string> names;  // one per element
  int signal = 0;                  // offset in the signal array
  int width = 0;
  std::vector<std::string> units;  // one per element, from the driving port ("" where none)
};

struct CompileOptions {
  // While a diagram is being edited, inputs may still be unconnected (and a signal they
  // would have given a width to still has none: records of it are not counted against it).
  bool allow_unconnected_inputs = false;
};

struct CompiledDiagram {
  DiagramSpec spec;
  std::vector<CompiledBlock> blocks;
  std::vector<Rate> rates;
  // Evaluation order: block indices, a block repeated when its output ports sit at
  // different depths of the feedthrough graph (its outputs() is then called again once its
  // later inputs are known; outputs are pure functions of state and inputs).
  std::vector<int> schedule;
  std::vector<CompiledRecord> records;
  std::vector<std::string> warnings;
  int signal_size = 0, nx = 0, nxd = 0, nmode = 0, nzc = 0;
  Tick start_tick = 0, stop_tick = 0;
  std::vector<std::string> signal_names;  // "block.port", per signal offset (for messages)
  // The one scheme other than staggered that some blocks use (kStaggered: none does), and
  // the rate those blocks share: its hits bound the exchange intervals.
  CouplingScheme coupling_scheme = CouplingScheme::kStaggered;
  int coupling_rate = -1;

  // Every block's rate in words, for reports.
  std::string rate_text(const CompiledBlock& b) const;
  double tick_seconds() const { return spec.time.tick; }
  double seconds(Tick t) const { return static_cast<double>(t) * spec.time.tick; }
  // Converts seconds to ticks; InputError naming `field` if not a whole number of ticks.
  Tick to_ticks(double seconds, const std::string& block, const std::string& field) const;
  int find_block(const std::string& id) const;  // -1 if absent
};

std::unique_ptr<CompiledDiagram> compile_diagram(DiagramSpec spec, const CompileOptions& options = {});

}  // namespace aeroblocks
