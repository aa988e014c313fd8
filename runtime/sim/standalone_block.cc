#include "runtime/sim/standalone_block.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace aeroblocks {

void resolve_input_widths(Block& block, std::span<const int> widths) {
  const auto& ins = block.inputs();
  if (widths.size() != ins.size()) {
    throw std::invalid_argument("expected " + std::to_string(ins.size()) + " input widths, got " +
                                std::to_string(widths.size()));
  }
  for (std::size_t i = 0; i < ins.size(); ++i) {
    if (widths[i] < 1) {
      throw std::invalid_argument("input '" + ins[i].name + "' width " + std::to_string(widths[i]) +
                                  " is not positive");
    }
    if (ins[i].width == kInheritWidth) {
      block.resolve_input_width(static_cast<int>(i), widths[i]);
    } else if (ins[i].width != widths[i]) {
      throw std::invalid_argument("input '" + ins[i].name + "' has width " + std::to_string(ins[i].width) +
                                  ", not " + std::to_string(widths[i]));
    }
  }
  block.on_input_widths(widths);
}

StandaloneBlock::StandaloneBlock(Block& block) : block_(block) {
  std::size_t nu = 0, ny = 0;
  for (const auto& in : block.inputs()) {
    if (in.width < 1) throw std::invalid_argument("input '" + in.name + "' has no width");
    u_width_.push_back(in.width);
    nu += in.width;
  }
  for (const auto& out : block.outputs_decl()) {
    if (out.width < 0) throw std::invalid_argument("output '" + out.name + "' has no width");
    y_width_.push_back(out.width);
    ny += out.width;
  }
  u_.assign(nu, 0.0);
  y_.assign(ny, 0.0);
  std::size_t offset = 0;
  for (int w : u_width_) {
    u_ptr_.push_back(u_.data() + offset);
    offset += w;
  }
  offset = 0;
  for (int w : y_width_) {
    y_ptr_.push_back(y_.data() + offset);
    offset += w;
  }
  x_.assign(block.num_continuous_states(), 0.0);
  xd_.assign(block.num_discrete_states(), 0.0);
  xd_next_.assign(xd_.size(), 0.0);
  modes_.assign(block.num_modes(), 0);
  block.initial_state(x_, xd_, modes_);
}

BlockContext StandaloneBlock::context(double t, bool integrating) {
  BlockContext c;
  c.t = t;
  c.u = u_ptr_.data();
  c.u_width = u_width_.data();
  c.x = x_.data();
  c.nx = static_cast<int>(x_.size());
  c.xd = xd_.data();
  c.nxd = static_cast<int>(xd_.size());
  c.mode = modes_.data();
  c.nmode = static_cast<int>(modes_.size());
  c.integrating = integrating;
  return c;
}

std::span<double> StandaloneBlock::input(int port) {
  return std::span<double>(u_).subspan(static_cast<std::size_t>(u_ptr_[port] - u_.data()),
                                       static_cast<std::size_t>(u_width_[port]));
}

std::span<const double> StandaloneBlock::output(int port) const {
  return {y_ptr_[port], static_cast<std::size_t>(y_width_[port])};
}

void StandaloneBlock::evaluate_outputs(double t, bool integrating) {
  block_.outputs(context(t, integrating), BlockOutputs{y_ptr_.data(), y_width_.data()});
}

void StandaloneBlock::discrete_update(double t) {
  std::copy(xd_.begin(), xd_.end(), xd_next_.begin());
  block_.discrete_update(context(t, false), xd_next_);
  xd_.swap(xd_next_);
  block_.commit_discrete_update();
}

}  // namespace aeroblocks
