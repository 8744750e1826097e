#include "support/allocation_counter.h"
#include "support/sanitizers.h"

#include <atomic>
#include <cstddef>

// Heap allocations are counted by interposing glibc's malloc family (Eigen
// allocates with malloc, not operator new, so replacing operator new would miss
// it). The interposers forward to glibc's own allocator, so the heap stays one.
// Sanitizers interpose malloc themselves: there the allocation test is skipped.
#if !SEABED_UNDER_MALLOC_SANITIZER && defined(__GLIBC__)
#define SEABED_COUNT_ALLOCATIONS 1
#else
#define SEABED_COUNT_ALLOCATIONS 0
#endif

#if SEABED_COUNT_ALLOCATIONS
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
void note_allocation() {
  if (g_count_allocations.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void __libc_free(void* pointer);

void* malloc(std::size_t size) noexcept {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  note_allocation();
  return __libc_realloc(pointer, size);
}
void free(void* pointer) noexcept { __libc_free(pointer); }
}
#endif


namespace seabed::testing {

bool AllocationCounter::available() { return SEABED_COUNT_ALLOCATIONS != 0; }

#if SEABED_COUNT_ALLOCATIONS
AllocationCounter::AllocationCounter() {
  g_allocations.store(0);
  g_count_allocations.store(true);
}
AllocationCounter::~AllocationCounter() { g_count_allocations.store(false); }
long AllocationCounter::stop() {
  g_count_allocations.store(false);
  return g_allocations.load();
}
#else
AllocationCounter::AllocationCounter() = default;
AllocationCounter::~AllocationCounter() = default;
long AllocationCounter::stop() { return -1; }
#endif

}  // namespace seabed::testing
