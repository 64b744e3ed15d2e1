// Row-strip parallelism over the library's threads (oneTBB), honouring sightline::set_num_threads().
// Public so that layers above the core (the simulator's renderer) share the same threads.
#pragma once

#include <functional>

namespace sightline {

// Calls body(begin, end) over a partition of [0, rows) into strips of at least min_rows rows, on up to
// num_threads() threads. Returns when every strip is done; the first exception thrown is rethrown.
void parallel_strips(int rows, int min_rows, const std::function<void(int, int)>& body);

}  // namespace sightline
