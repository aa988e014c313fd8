#include "runtime/sim/diagram_context.h"

#include <algorithm>
#include <limits>

namespace aeroblocks {

DiagramContext::DiagramContext(CompiledDiagram& diagram) : diagram_(diagram) {
  signals.assign(diagram.signal_size, 0.0);
  x.assign(diagram.nx, 0.0);
  xd.assign(diagram.nxd, 0.0);
  xd_next.assign(diagram.nxd, 0.0);
  x_jump_.assign(diagram.nx, 0.0);
  modes.assign(diagram.nmode, 0);
  deferred_.assign(diagram.blocks.size(), 0);
  int widest = 1;
  for (const auto& cb : diagram.blocks)
    for (int w : cb.input_width) widest = std::max(widest, w);
  unconnected_.assign(widest, 0.0);
  for (const auto& cb : diagram.blocks) {
    input_begin_.push_back(static_cast<int>(input_ptr_.size()));
    for (int s : cb.input_signal) input_ptr_.push_back(s < 0 ? unconnected_.data() : signals.data() + s);
    output_begin_.push_back(static_cast<int>(output_ptr_.size()));
    for (int s : cb.output_signal) output_ptr_.push_back(signals.data() + s);
  }
  for (std::size_t b = 0; b < diagram.blocks.size(); ++b) {
    const auto& cb = diagram.blocks[b];
    if (!cb.feeds_continuous) continue;
    for (std::size_t o = 0; o < cb.output_signal.size(); ++o) {
      d2c_signals_.push_back(cb.output_signal[o]);
      d2c_signals_.push_back(cb.output_width[o]);
      d2c_block_.push_back(static_cast<int>(b));
    }
  }
  int total = 0;
  for (std::size_t k = 1; k < d2c_signals_.size(); k += 2) total += d2c_signals_[k];
  d2c_snapshot_.assign(total, 0.0);
}

void DiagramContext::set_initial_state() {
  for (auto& cb : diagram_.blocks) {
    cb.block->initial_state(std::span<double>(x.data() + cb.x_offset, cb.nx),
                            std::span<double>(xd.data() + cb.xd_offset, cb.nxd),
                            std::span<int>(modes.data() + cb.mode_offset, cb.nmode));
  }
  xd_next = xd;
}

BlockContext DiagramContext::context(int b, double t, const double* x_all, bool integrating) {
  const auto& cb = diagram_.blocks[b];
  BlockContext c;
  c.t = t;
  c.u = input_ptr_.data() + input_begin_[b];
  c.u_width = cb.input_width.data();
  c.x = x_all + cb.x_offset;
  c.nx = cb.nx;
  c.xd = xd.data() + cb.xd_offset;
  c.nxd = cb.nxd;
  c.mode = modes.data() + cb.mode_offset;
  c.nmode = cb.nmode;
  c.integrating = integrating;
  return c;
}

void DiagramContext::evaluate(int b, double t, const double* x_all, bool integrating) {
  const auto& cb = diagram_.blocks[b];
  const BlockOutputs out{output_ptr_.data() + output_begin_[b], cb.output_width.data()};
  cb.block->outputs(context(b, t, x_all, integrating), out);
}

void DiagramContext::outputs_all(double t, const double* x_all) {
  for (int b : diagram_.schedule) evaluate(b, t, x_all, false);
}

void DiagramContext::outputs_continuous(double t, const double* x_all, bool unfrozen) {
  for (int b : diagram_.schedule)
    if (diagram_.blocks[b].kind == RateKind::kContinuous) evaluate(b, t, x_all, !unfrozen);
}

void DiagramContext::outputs_at_hit(double t, const double* x_all, std::uint64_t mask) {
  for (int b : diagram_.schedule) {
    const auto& cb = diagram_.blocks[b];
    if (cb.kind == RateKind::kContinuous) evaluate(b, t, x_all, true);
    else if (due(cb, mask)) evaluate(b, t, x_all, false);
  }
}

void DiagramContext::derivatives(double t, const double* x_all, double* xdot) {
  for (std::size_t b = 0; b < diagram_.blocks.size(); ++b) {
    const auto& cb = diagram_.blocks[b];
    if (cb.nx == 0) continue;
    cb.block->derivatives(context(static_cast<int>(b), t, x_all, true), std::span<double>(xdot + cb.x_offset, cb.nx));
  }
}

void DiagramContext::zero_crossings(double t, const double* x_all, double* g) {
  for (std::size_t b = 0; b < diagram_.blocks.size(); ++b) {
    const auto& cb = diagram_.blocks[b];
    if (cb.nzc == 0) continue;
    cb.block->zero_crossings(context(static_cast<int>(b), t, x_all, true), std::span<double>(g + cb.zc_offset, cb.nzc));
  }
}

void DiagramContext::on_zero_crossings(double t, const int* directions) {
  std::copy(x.begin(), x.end(), x_jump_.begin());
  for (std::size_t b = 0; b < diagram_.blocks.size(); ++b) {
    const auto& cb = diagram_.blocks[b];
    if (cb.nzc == 0) continue;
    const int* dirs = directions + cb.zc_offset;
    if (std::none_of(dirs, dirs + cb.nzc, [](int d) { return d != 0; })) continue;
    // Both read the state at the event (x); jumps go to a separate buffer, modes are the
    // block's own.
    const BlockContext ctx = context(static_cast<int>(b), t, x.data(), false);
    const std::span<const int> crossed(dirs, cb.nzc);
    if (cb.nx > 0) cb.block->jump_continuous_state(ctx, crossed, std::span<double>(x_jump_.data() + cb.x_offset, cb.nx));
    cb.block->on_zero_crossing(ctx, crossed, std::span<int>(modes.data() + cb.mode_offset, cb.nmode));
  }
  std::copy(x_jump_.begin(), x_jump_.end(), x.begin());
}

void DiagramContext::discrete_update(double t, std::uint64_t mask) {
  compute_discrete_update(t, mask);
  apply_discrete_update(mask);
}

void DiagramContext::compute_discrete_update(double t, std::uint64_t mask) {
  // Every due block reads the state before the hit and writes a separate buffer, so the
  // order of the blocks cannot matter; the buffers are then applied together.
  for (std::size_t b = 0; b < diagram_.blocks.size(); ++b) {
    auto& cb = diagram_.blocks[b];
    if (!due(cb, mask) || deferred_[b]) continue;
    cb.block->discrete_update(context(static_cast<int>(b), t, x.data(), false),
                              std::span<double>(xd_next.data() + cb.xd_offset, cb.nxd));
  }
}

void DiagramContext::apply_discrete_update(std::uint64_t mask) {
  for (std::size_t b = 0; b < diagram_.blocks.size(); ++b) {
    auto& cb = diagram_.blocks[b];
    if (!due(cb, mask) || deferred_[b]) continue;
    std::copy_n(xd_next.data() + cb.xd_offset, cb.nxd, xd.data() + cb.xd_offset);
    cb.block->commit_discrete_update();
  }
}

void DiagramContext::update_at_interval_end(double t, const std::vector<char>& member) {
  for (std::size_t b = 0; b < diagram_.blocks.size(); ++b) {
    if (!member[b]) continue;
    auto& cb = diagram_.blocks[b];
    BlockContext c = context(static_cast<int>(b), t, x.data(), false);
    c.inputs_at_interval_end = true;
    cb.block->discrete_update(c, std::span<double>(xd_next.data() + cb.xd_offset, cb.nxd));
  }
  for (std::size_t b = 0; b < diagram_.blocks.size(); ++b) {
    if (!member[b]) continue;
    auto& cb = diagram_.blocks[b];
    std::copy_n(xd_next.data() + cb.xd_offset, cb.nxd, xd.data() + cb.xd_offset);
    cb.block->commit_discrete_update();
  }
}

void DiagramContext::outputs_of(double t, const double* x_all, const std::vector<char>& member, bool integrating) {
  for (int b : diagram_.schedule)
    if (member[b]) evaluate(b, t, x_all, integrating);
}

void DiagramContext::snapshot_discrete_to_continuous(std::uint64_t mask) {
  double* out = d2c_snapshot_.data();
  for (std::size_t k = 0; k < d2c_block_.size(); ++k) {
    const int off = d2c_signals_[2 * k], w = d2c_signals_[2 * k + 1];
    std::copy_n(signals.data() + off, w, out);
    out += w;
  }
}

bool DiagramContext::discrete_to_continuous_changed(std::uint64_t mask) const {
  const double* in = d2c_snapshot_.data();
  for (std::size_t k = 0; k < d2c_block_.size(); ++k) {
    const int off = d2c_signals_[2 * k], w = d2c_signals_[2 * k + 1];
    if (due(diagram_.blocks[d2c_block_[k]], mask) && !std::equal(in, in + w, signals.data() + off)) return true;
    in += w;
  }
  return false;
}

std::uint64_t DiagramContext::due_at(Tick tick) const {
  std::uint64_t mask = 0;
  for (std::size_t r = 0; r < diagram_.rates.size(); ++r) {
    const auto& rate = diagram_.rates[r];
    if (tick >= rate.offset && (tick - rate.offset) % rate.period == 0) mask |= std::uint64_t{1} << r;
  }
  return mask;
}

Tick DiagramContext::next_hit_after(Tick tick) const {
  Tick next = std::numeric_limits<Tick>::max();
  for (const auto& rate : diagram_.rates) next = std::min(next, rate.first_hit_at_or_after(tick + 1));
  return next;
}

}  // namespace aeroblocks
