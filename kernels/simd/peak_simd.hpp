// The SIMD peak search of a correlation surface (one Highway source compiled for every target,
// dispatched at run time). It implements fallback/peak.hpp to the bit; see that header.
#pragma once

#include "fallback/peak.hpp"

namespace sightline::peak_kernel::simd {

// first_maximum_reference's contract.
int first_maximum(const float* surface, int side, Exclusion exclusion) noexcept;

}  // namespace sightline::peak_kernel::simd
