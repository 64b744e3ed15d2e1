#include "parallel.hpp"

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <new>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "sightline/backend.hpp"

namespace sightline {
namespace {

int hardware_threads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

std::atomic<int> requested_threads{0};  // 0: all hardware threads

// Several strips per thread: a worker that wakes late still finds strips left to take, instead of
// the calling thread doing all of them (2 strips on 2 cores often ran on one).
constexpr int kStripsPerThread = 4;

struct Arena {
  std::mutex mutex;
  int threads = 0;
  std::unique_ptr<tbb::task_arena> arena;
  tbb::task_arena& get(int n) {
    std::lock_guard lock(mutex);
    if (!arena || threads != n) {
      arena = std::make_unique<tbb::task_arena>(n);
      threads = n;
    }
    return *arena;
  }
};

Arena& shared_arena() {
  static Arena a;
  return a;
}

}  // namespace

void set_num_threads(int n) { requested_threads.store(n > 0 ? n : 0); }

int num_threads() {
  const int n = requested_threads.load();
  return n > 0 ? n : hardware_threads();
}

namespace detail {

int strip_count(int rows, int min_rows) {
  const int threads = num_threads();
  return threads == 1 ? 1 : std::clamp(rows / std::max(1, min_rows), 1, kStripsPerThread * threads);
}

}  // namespace detail

void parallel_strips(int rows, int min_rows, StripBody body) {
  if (rows <= 0) return;
  const int threads = num_threads();
  const int strips = detail::strip_count(rows, min_rows);
  if (strips == 1) {
    body(0, rows);
    return;
  }
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, strips, 1), [&](const tbb::blocked_range<int>& r) {
      for (int s = r.begin(); s != r.end(); ++s) {
        const int begin = static_cast<int>(static_cast<long long>(rows) * s / strips);
        const int end = static_cast<int>(static_cast<long long>(rows) * (s + 1) / strips);
        body(begin, end);
      }
    }, tbb::simple_partitioner());
  };
  // More strips than cores is allowed (and tested: the bits must not depend on the split), but the
  // arena never asks TBB for more workers than the machine has.
  shared_arena().get(std::min(threads, hardware_threads())).execute(run);
}

namespace detail {

void* thread_scratch(std::size_t bytes) {
  struct Deleter {
    void operator()(std::byte* p) const { ::operator delete[](p, std::align_val_t{64}); }
  };
  thread_local std::unique_ptr<std::byte[], Deleter> buffer;
  thread_local std::size_t capacity = 0;
  if (bytes > capacity) {
    // At least 1 MiB (every strip of a 640 x 480 frame fits) and at least double: a thread's scratch
    // grows a few times, early, whichever strips it happens to take first.
    constexpr std::size_t kFloor = std::size_t{1} << 20;
    const std::size_t grown = std::max({bytes, 2 * capacity, kFloor});
    buffer.reset(static_cast<std::byte*>(::operator new[](grown, std::align_val_t{64})));
    capacity = grown;
  }
  return buffer.get();
}

}  // namespace detail
}  // namespace sightline
