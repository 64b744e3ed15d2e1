// The peak search of a correlation surface (reference paper, II.D: the best score, then the checks
// of core/src/vision/subpixel.hpp): the contract every implementation of the scan repeats.
//
// A surface is side x side scores in row-major order. first_maximum returns the row-major index of
// the first cell holding the surface's highest value among the cells outside an exclusion box (the
// second-best search leaves out the main lobe of the best one), or -1 when the box covers every
// cell. "First" makes ties exact: comparisons only, no arithmetic, so every implementation returns
// the same index. Values must not be NaN (correlation scores lie in [0, 1]); +0 and -0 are equal.
#pragma once

namespace sightline::peak_kernel {

// The cells [x0, x1] x [y0, y1] (inclusive, clipped to the surface); x0 > x1 or y0 > y1 is no box.
struct Exclusion {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
};

// The plain reference: one pass, the first strictly higher value wins.
int first_maximum_reference(const float* surface, int side, Exclusion exclusion) noexcept;

}  // namespace sightline::peak_kernel
