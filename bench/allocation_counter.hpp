// Counts the heap allocations a stretch of code makes, on every thread: malloc, calloc, realloc,
// posix_memalign, aligned_alloc and memalign are interposed (glibc; operator new and OpenCV's
// fastMalloc both end there) and forwarded to glibc's own allocator. Link allocation_counter.cpp
// into the executable itself (never into a library, nor beside a sanitizer, which interposes them
// too).
#pragma once

#include <cstdint>

namespace sightline::bench {

// Allocations counted since the program started, while counting was on (all threads).
std::uint64_t allocations() noexcept;

// Counts while alive; count() is what it has seen so far.
class AllocationScope {
 public:
  AllocationScope() noexcept;
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  std::uint64_t count() const noexcept { return allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace sightline::bench
