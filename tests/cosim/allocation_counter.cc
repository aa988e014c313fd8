// Counts heap allocations in every thread of the process while g_counting is set: the
// simulation loop, hence the RemoteBlock's steps, and the server's steps must not allocate.
#include <atomic>
#include <cstdlib>
#include <new>

namespace aeroblocks::cosim::testing {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace aeroblocks::cosim::testing

using aeroblocks::cosim::testing::g_allocations;
using aeroblocks::cosim::testing::g_counting;

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
