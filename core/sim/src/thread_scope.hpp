// Sets the library's thread count for a run and restores it when the run ends. Private to the
// simulator.
#pragma once

#include "sightline/backend.hpp"

namespace sightline::sim::detail {

struct ThreadScope {
  int previous;
  explicit ThreadScope(int threads) : previous(num_threads()) { set_num_threads(threads); }
  ~ThreadScope() { set_num_threads(previous); }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;
};

}  // namespace sightline::sim::detail
