// Row-strip parallelism for the CPU backends (oneTBB), honouring sightline::set_num_threads().
#pragma once

#include <cstddef>
#include <functional>

namespace sightline::detail {

// Calls body(begin, end) over a partition of [0, rows) into strips of at least min_rows rows, on up to
// num_threads() threads. Returns when every strip is done; the first exception thrown is rethrown.
void parallel_strips(int rows, int min_rows, const std::function<void(int, int)>& body);

// Scratch memory owned by the calling thread, 64-byte aligned, reused across calls (grow only).
void* thread_scratch(std::size_t bytes);

}  // namespace sightline::detail
