// Row-strip parallelism for the CPU backends (oneTBB), honouring sightline::set_num_threads().
#pragma once

#include <cstddef>

#include "sightline/parallel.hpp"

namespace sightline::detail {

using sightline::parallel_strips;

// How many strips parallel_strips(rows, min_rows, ...) makes at the current thread count; each is
// rows / count rows, rounded down or up.
int strip_count(int rows, int min_rows);

// parallel_strips() into exactly `strips` strips (clamped to 1..rows), for a caller that sized
// per-strip memory by strip_count() (which another thread's set_num_threads() may change
// meanwhile).
void parallel_strips_of(int rows, int strips, StripBody body);

// Scratch memory, 64-byte aligned, reused across calls (grow only, by at least doubling, from 1
// MiB): inside a strip of parallel_strips() that of the arena slot running it (whichever OS thread
// holds the slot), elsewhere the calling thread's own.
void* thread_scratch(std::size_t bytes);

}  // namespace sightline::detail
