// The SIMD correlation search (one Highway source compiled for every target, dispatched at run
// time). It implements fallback/correlation.hpp to the bit; see that header for the arithmetic.
#pragma once

#include <cstddef>
#include <span>

#include "fallback/correlation.hpp"

namespace sightline::correlation_kernel::simd {

// Bytes of scratch one call of surfaces() needs (each concurrent call needs its own).
std::size_t workspace_bytes(const Params& params) noexcept;

// Writes the surfaces of queries (same layout as surfaces_reference) using workspace, which holds
// at least workspace_bytes(params) bytes, 64-byte aligned. Inputs are valid (core/ checks them).
void surfaces(GrayView frame1, GrayView frame2, std::span<const Query> queries,
              const Params& params, float* out, void* workspace) noexcept;

}  // namespace sightline::correlation_kernel::simd
