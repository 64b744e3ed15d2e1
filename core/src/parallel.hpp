// Row-strip parallelism for the CPU backends (oneTBB), honouring sightline::set_num_threads().
#pragma once

#include <cstddef>

#include "sightline/parallel.hpp"

namespace sightline::detail {

using sightline::parallel_strips;

// Scratch memory owned by the calling thread, 64-byte aligned, reused across calls (grow only).
void* thread_scratch(std::size_t bytes);

}  // namespace sightline::detail
