// The evaluation methods of the primitive blocks must not allocate: the simulation loop is
// allocation-free after initialization. This file interposes the C allocator (which
// operator new and Eigen both end in) to count calls while a block is evaluated.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <set>

#include "tests/blocks/block_test_util.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

// glibc's own entry points, which the replacements forward to.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) noexcept {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  note_allocation();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}

namespace aeroblocks {
namespace {

// Flat arrays for one block, laid out as the simulator does, and every evaluation method
// called on them with the allocation counter on.
long allocations_during_evaluation(Block& block) {
  std::vector<std::vector<double>> u;
  std::vector<const double*> u_ptr;
  std::vector<int> u_width;
  for (const auto& in : block.inputs()) {
    u.emplace_back(in.width, 0.3);
    u_width.push_back(in.width);
  }
  for (auto& v : u) u_ptr.push_back(v.data());
  std::vector<std::vector<double>> y;
  std::vector<double*> y_ptr;
  std::vector<int> y_width;
  for (const auto& out : block.outputs_decl()) {
    y.emplace_back(out.width, 0.0);
    y_width.push_back(out.width);
  }
  for (auto& v : y) y_ptr.push_back(v.data());
  std::vector<double> x(block.num_continuous_states()), xdot(x.size());
  std::vector<double> xd(block.num_discrete_states()), xd_next(xd.size());
  std::vector<int> modes(block.num_modes());
  block.initial_state(x, xd, modes);
  std::vector<double> g(block.num_zero_crossings());
  std::vector<int> directions(g.size(), 1);

  BlockContext ctx;
  ctx.t = 0.7;
  ctx.u = u_ptr.data();
  ctx.u_width = u_width.data();
  ctx.x = x.data();
  ctx.nx = static_cast<int>(x.size());
  ctx.xd = xd.data();
  ctx.nxd = static_cast<int>(xd.size());
  ctx.mode = modes.data();
  ctx.nmode = static_cast<int>(modes.size());
  const BlockOutputs outs{y_ptr.data(), y_width.data()};

  g_allocations = 0;
  g_counting = true;
  for (int pass = 0; pass < 3; ++pass) {
    ctx.integrating = false;
    block.outputs(ctx, outs);
    block.discrete_update(ctx, xd_next);
    block.commit_discrete_update();
    ctx.integrating = true;
    block.outputs(ctx, outs);
    block.derivatives(ctx, xdot);
    block.zero_crossings(ctx, g);
    block.on_zero_crossing(ctx, directions, modes);
    ctx.t += 0.45;
  }
  g_counting = false;
  return g_allocations.load();
}

TEST(NoAllocation, CounterSeesOperatorNewAndEigen) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<double>(100);
  Eigen::MatrixXd m(20, 20);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 3);  // the vector object, its buffer, the matrix
  EXPECT_EQ(m.size(), 400);
}

TEST(NoAllocation, PrimitiveBlocksEvaluateWithoutAllocating) {
  const std::set<std::string> families = {"source", "math", "continuous", "nonlinear", "discrete", "sink"};
  int checked = 0;
  for (const auto& type : BlockRegistry::global().types()) {
    if (!families.count(type.substr(0, type.find('.')))) continue;
    SCOPED_TRACE(type);
    auto h = testing::example_harness(type);
    EXPECT_EQ(allocations_during_evaluation(h->block()), 0);
    ++checked;
  }
  EXPECT_GE(checked, 27);
  // Wider and larger cases: vector signals and a bigger state space.
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(12, 12), b = Eigen::MatrixXd::Random(12, 3);
  const Eigen::MatrixXd c = Eigen::MatrixXd::Random(4, 12), d = Eigen::MatrixXd::Random(4, 3);
  auto rows = [](const Eigen::MatrixXd& m) {
    nlohmann::json out = nlohmann::json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(m(r, k));
      out.push_back(row);
    }
    return out;
  };
  const nlohmann::json ss = {{"A", rows(a)}, {"B", rows(b)}, {"C", rows(c)}, {"D", rows(d)}};
  testing::BlockHarness css("continuous.state_space", ss);
  EXPECT_EQ(allocations_during_evaluation(css.block()), 0);
  testing::BlockHarness dss("discrete.state_space", ss, {}, SampleTime::discrete(0.01));
  EXPECT_EQ(allocations_during_evaluation(dss.block()), 0);
  testing::BlockHarness gain("math.gain", {{"k", rows(c)}});
  EXPECT_EQ(allocations_during_evaluation(gain.block()), 0);
  testing::BlockHarness sat("nonlinear.saturation", nlohmann::json::object(), {7});
  EXPECT_EQ(allocations_during_evaluation(sat.block()), 0);
}

}  // namespace
}  // namespace aeroblocks
