// Counts heap allocations made on a thread while its g_counting is set (the simulation loop
// and therefore the RemoteBlock's steps must not allocate).
#include <cstdlib>
#include <new>

namespace aeroblocks::cosim::testing {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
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
