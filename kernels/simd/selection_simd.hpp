// The SIMD candidate pass of feature selection (one Highway source compiled for every target,
// dispatched at run time). It implements fallback/selection.hpp to the bit; see that header.
#pragma once

#include "fallback/selection.hpp"

namespace sightline::selection_kernel::simd {

// candidates_reference's contract: rows [y_begin, y_end) of response, candidates in area, written
// to out (each array with max_candidates(area.width, y_end - y_begin) + kBufferSlack elements).
StripResult candidates(FloatView response, Rect area, int y_begin, int y_end,
                       const Thresholds& thresholds, CandidateBuffer out) noexcept;

}  // namespace sightline::selection_kernel::simd
