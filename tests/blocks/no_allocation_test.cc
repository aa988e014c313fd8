// The evaluation methods of the primitive blocks must not allocate: the simulation loop is
// allocation-free after initialization. This file interposes the C allocator (which
// operator new and Eigen both end in) to count calls while a block is evaluated.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <set>

#include "runtime/sim/standalone_block.h"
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

// Every evaluation method of one block called on a StandaloneBlock's flat buffers (the
// co-simulation server's), with the allocation counter on.
long allocations_during_evaluation(Block& block) {
  StandaloneBlock state(block);
  std::fill(state.packed_inputs().begin(), state.packed_inputs().end(), 0.3);
  std::vector<double> xdot(state.continuous_state().size()), jumped(xdot.size());
  std::vector<double> g(block.num_zero_crossings());
  std::vector<int> directions(g.size(), 1);

  g_allocations = 0;
  g_counting = true;
  double t = 0.7;
  for (int pass = 0; pass < 3; ++pass) {
    state.evaluate_outputs(t, false);
    state.discrete_update(t);  // next-state buffer, applied, committed
    state.evaluate_outputs(t, true);
    block.derivatives(state.context(t, true), xdot);
    block.zero_crossings(state.context(t, true), g);
    block.jump_continuous_state(state.context(t, false), directions, jumped);
    block.on_zero_crossing(state.context(t, false), directions, state.modes());
    t += 0.45;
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
