// Replaces the global operator new of the test binary to count allocations, so that the
// distance tests can check that queries do not allocate. Kept in its own translation unit so the
// compiler does not pair the malloc/free inside with the new/delete at call sites.

#include <atomic>
#include <cstdlib>
#include <new>

std::atomic<long> g_allocations{0};

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
