#include "allocation_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>

#include <execinfo.h>
#include <unistd.h>

// glibc's own entry points, which the interposed ones forward to.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {

std::atomic<std::uint64_t> counted{0};
std::atomic<int> scopes{0};
// SIGHTLINE_ALLOCATION_TRACE=1: each counted allocation's call stack goes to stderr (then, for
// example, `grep -A4 -- ---- | sort | uniq -c` finds where they come from).
const bool trace = std::getenv("SIGHTLINE_ALLOCATION_TRACE") != nullptr;
thread_local bool tracing = false;  // backtrace() may allocate the first time

void count() noexcept {
  if (scopes.load(std::memory_order_relaxed) == 0) return;
  counted.fetch_add(1, std::memory_order_relaxed);
  if (trace && !tracing) {
    tracing = true;
    void* frames[32];
    const int n = backtrace(frames, 32);
    if (write(STDERR_FILENO, "----\n", 5) == 5) backtrace_symbols_fd(frames, n, STDERR_FILENO);
    tracing = false;
  }
}

}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  count();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}

namespace sightline::bench {

std::uint64_t allocations() noexcept { return counted.load(std::memory_order_relaxed); }

AllocationScope::AllocationScope() noexcept : start_(allocations()) {
  scopes.fetch_add(1, std::memory_order_relaxed);
}
AllocationScope::~AllocationScope() { scopes.fetch_sub(1, std::memory_order_relaxed); }

}  // namespace sightline::bench
