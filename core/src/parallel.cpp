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

// A thread's scratch memory: it only grows, so that strips frame after frame allocate nothing.
struct Scratch {
  struct Deleter {
    void operator()(std::byte* p) const { ::operator delete[](p, std::align_val_t{64}); }
  };
  std::unique_ptr<std::byte[], Deleter> buffer;
  std::size_t capacity = 0;
  // At least 1 MiB: every strip of a 640 x 480 frame fits.
  static constexpr std::size_t kFloor = std::size_t{1} << 20;
  void* get(std::size_t bytes) {
    if (bytes > capacity) {
      // At least double: a scratch grows a few times, early, whichever strips it happens to take
      // first.
      const std::size_t grown = std::max({bytes, 2 * capacity, kFloor});
      buffer.reset(static_cast<std::byte*>(::operator new[](grown, std::align_val_t{64})));
      capacity = grown;
    }
    return buffer.get();
  }
};

// The scratch of the arena slot whose strip this thread is running (null outside parallel_strips'
// strips). Scratch belongs to the slot, not to the OS thread: under load TBB may hand a slot to a
// worker thread that never ran a strip, and a thread's own first scratch would be an allocation in
// the middle of a steady state (seen in CI, in the allocation test with two threads).
thread_local Scratch* slot_scratch = nullptr;

// A TBB arena and its slots' scratch. Each call holds the one it runs in: set_num_threads() from
// another thread replaces the shared one for later calls without destroying it under this call.
struct ArenaSlots {
  tbb::task_arena arena;
  std::unique_ptr<Scratch[]> scratch;  // one per slot of `arena`
  explicit ArenaSlots(int n)
      : arena(n), scratch(std::make_unique<Scratch[]>(static_cast<std::size_t>(n))) {
    // Every slot's floor now: a slot whose worker runs its first strip late (a loaded machine can
    // keep it from the arena for a hundred frames) then still allocates nothing.
    for (int i = 0; i < n; ++i) scratch[static_cast<std::size_t>(i)].get(Scratch::kFloor);
  }
};

struct Arena {
  std::mutex mutex;
  int threads = 0;
  std::shared_ptr<ArenaSlots> current;
  std::shared_ptr<ArenaSlots> get(int n) {
    std::lock_guard lock(mutex);
    if (!current || threads != n) {
      current = std::make_shared<ArenaSlots>(n);
      threads = n;
    }
    return current;
  }
};

Arena& shared_arena() {
  static Arena a;
  return a;
}

// Points slot_scratch at this thread's slot for the strips it runs, and back afterwards.
class SlotScratch {
 public:
  SlotScratch(Scratch* slots, int count) : previous_(slot_scratch) {
    const int slot = tbb::this_task_arena::current_thread_index();
    slot_scratch = slot >= 0 && slot < count ? &slots[slot] : nullptr;
  }
  ~SlotScratch() { slot_scratch = previous_; }
  SlotScratch(const SlotScratch&) = delete;
  SlotScratch& operator=(const SlotScratch&) = delete;

 private:
  Scratch* previous_;
};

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
  detail::parallel_strips_of(rows, detail::strip_count(rows, min_rows), body);
}

void detail::parallel_strips_of(int rows, int strips, StripBody body) {
  if (rows <= 0) return;
  strips = std::clamp(strips, 1, rows);
  const int threads = num_threads();
  if (strips == 1) {
    body(0, rows);
    return;
  }
  // More strips than cores is allowed (and tested: the bits must not depend on the split), but the
  // arena never asks TBB for more workers than the machine has.
  const int slots = std::min(threads, hardware_threads());
  const std::shared_ptr<ArenaSlots> arena = shared_arena().get(slots);
  Scratch* const scratch = arena->scratch.get();
  auto run = [&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, strips, 1),
        [&](const tbb::blocked_range<int>& r) {
          const SlotScratch own(scratch, slots);
          for (int s = r.begin(); s != r.end(); ++s) {
            const int begin = static_cast<int>(static_cast<long long>(rows) * s / strips);
            const int end = static_cast<int>(static_cast<long long>(rows) * (s + 1) / strips);
            body(begin, end);
          }
        },
        tbb::simple_partitioner());
  };
  arena->arena.execute(run);
}

namespace detail {

void* thread_scratch(std::size_t bytes) {
  if (slot_scratch) return slot_scratch->get(bytes);
  thread_local Scratch own;  // outside a strip: the calling thread's own
  return own.get(bytes);
}

}  // namespace detail
}  // namespace sightline
