// Feature selection's candidate pass (reference paper, II.C): the contract every backend
// implements.
//
// The pass runs over a strip of response rows [y_begin, y_end) (any rows of the response) and
// yields
//   finite      whether every value of those rows (all columns) is finite: a non-finite value
//               anywhere in the response is an error, as cv::checkRange(response) made it;
//   peak        the relative threshold's reference: max(+0, the largest value in the strip's part
//               of the area that is at least its row's pass level max(floor(y), smallest positive
//               float)); see below why that is as good as the largest value;
//   candidates  the 3 x 3 local maxima of the area's part of the strip, in row-major order:
//               pixels with v > 0, v >= floor(y) and every neighbour inside the image
//                 earlier in row-major order (the row above, the left one)  strictly weaker: n < v
//                 later   in row-major order (the right one, the row below) no stronger:     n <= v
//               so a plateau yields its first pixel only.
// peak and the candidates are specified only when finite is true: otherwise the caller throws.
//
// floor(y) = row_floor(thresholds, peak of the strip's area rows before y): the absolute threshold,
// raised row by row to the relative threshold of the peak seen so far. That peak never exceeds the
// area's, so every pixel it drops fails the final threshold T = max(min_strength, relative * P, 0)
// too (P the area's largest value): the relative threshold, applied after the pass on the
// candidates (in core/), gives the same features whatever the strips, while the weak local maxima
// (most of them) never become candidates. With relative = 0 the list is the same for every split
// of the rows into strips.
//
// The peak skips pixels below their row's pass level (so that accelerated backends look no further
// at most pixels), and T is still the same with the merged strips' peak P' in place of P. Suppose
// P' < P: the largest value P > 0 was skipped, P < floor(y) for its row, i.e. P < t =
// max(min_strength, relative * p, 0) with p <= P' the peak before that row. t = relative * p is
// impossible (P would be below p <= P'), so P < min_strength, and then relative * P' <= relative *
// P <= P < min_strength: T = max(min_strength, 0) either way (products by relative in [0, 1] round
// monotonically).
//
// There is no floating-point arithmetic on pixels: comparisons only, so every backend agrees to the
// bit; the floor's one product (relative * peak, float64) is this header's row_floor().
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "fallback/kernel_types.hpp"

namespace sightline::selection_kernel {

// A read-only float32 image view; stride in bytes.
struct FloatView {
  const float* data = nullptr;
  std::ptrdiff_t stride = 0;
  int width = 0, height = 0;
  const float* row(int y) const noexcept {
    return reinterpret_cast<const float*>(reinterpret_cast<const char*>(data) + y * stride);
  }
};

// Candidates as three arrays (x, y, unweighted value), so that SIMD code stores them directly.
struct CandidateBuffer {
  std::int32_t* x = nullptr;
  std::int32_t* y = nullptr;
  float* value = nullptr;
};

struct StripResult {
  std::size_t count = 0;  // candidates written
  float peak = 0;         // max(+0, largest area value of the strip); +0, never -0
  bool finite = true;
};

// Two king-adjacent pixels are never both candidates (the later one needs the earlier one strictly
// weaker, the earlier one needs the later one no stronger), so each 2 x 2 block holds at most one:
// a strip of `rows` rows of an area `width` wide has at most this many candidates.
constexpr std::size_t max_candidates(int width, int rows) noexcept {
  return static_cast<std::size_t>((width + 1) / 2) * static_cast<std::size_t>((rows + 1) / 2);
}

// Backends may store whole vectors past the last candidate (compress-store): every buffer array
// must hold max_candidates(...) + kBufferSlack elements.
inline constexpr std::size_t kBufferSlack = 64;

// The float `floor` for which (v >= floor) == ((double)v >= max(threshold, 0)) for every float v:
// the least float not below the double threshold (+inf when no finite float reaches it).
inline float candidate_floor(double threshold) noexcept {
  const double t = threshold > 0 ? threshold : 0.0;
  if (!(t <= std::numeric_limits<float>::max())) return std::numeric_limits<float>::infinity();
  float f = static_cast<float>(t);
  if (static_cast<double>(f) < t) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

struct Thresholds {
  double min_strength = 0;  // absolute, finite
  double relative = 0;      // fraction of the peak, in [0, 1]
};

// The floor of a row, given the peak (>= +0) of the strip's area rows before it.
inline float row_floor(const Thresholds& t, float peak_before) noexcept {
  return candidate_floor(std::max(t.min_strength, t.relative * static_cast<double>(peak_before)));
}

// The level below which a pixel can be neither a candidate nor the peak, for a row's floor.
inline float pass_level(float floor) noexcept {
  return std::max(floor, std::numeric_limits<float>::denorm_min());
}

// The reference pass over response rows [y_begin, y_end); `area` (the rectangle where features may
// be chosen) inside the response, possibly empty. Writes the candidates from out's start.
StripResult candidates_reference(FloatView response, Rect area, int y_begin, int y_end,
                                 const Thresholds& thresholds, CandidateBuffer out) noexcept;

// The one pixel's test, shared by the reference and the edges of the accelerated backends.
// row is the pixel's row, above / below its neighbours (nullptr outside the image).
inline bool is_candidate(const float* above, const float* row, const float* below, int x, int width,
                         float floor) noexcept {
  const float v = row[x];
  if (!(v > 0) || !(v >= floor)) return false;
  const bool left = x > 0, right = x + 1 < width;
  if (above && ((left && above[x - 1] >= v) || above[x] >= v || (right && above[x + 1] >= v)))
    return false;
  if (left && row[x - 1] >= v) return false;
  if (right && row[x + 1] > v) return false;
  if (below && ((left && below[x - 1] > v) || below[x] > v || (right && below[x + 1] > v)))
    return false;
  return true;
}

}  // namespace sightline::selection_kernel
