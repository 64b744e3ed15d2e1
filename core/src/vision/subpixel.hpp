// The peak of a correlation surface and its sub-pixel position (reference paper, eqs. 4-6): one
// piece of code after every backend's surface, so every backend yields identical tracks.
#pragma once

#include <opencv2/core.hpp>

#include "sightline/tracking.hpp"

namespace sightline::detail {

// The least-squares quadric f(x, y) = a + b x + c y + d x^2 + e x y + f y^2 over the 3 x 3
// neighbourhood (x, y in {-1, 0, 1}) of the integer peak (eq. 4), its stationary point (eqs. 5-6)
// and the residual variance sum((s - f)^2) / (9 - 6), the paper's quality of the fit.
struct QuadricFit {
  double a, b, c, d, e, f;
  cv::Point2d offset;  // stationary point relative to the centre pixel
  bool maximum;        // negative definite: d < 0 and 4 d f - e^2 > 0
  double residual;
};
QuadricFit fit_quadric(const float neighbourhood[9]);

struct PeakResult {
  TrackStatus
      status;  // Tracked, PeakOnBorder, LowScore, NotAMaximum, SubpixelJump, BadFit or Ambiguous
  cv::Point peak;      // integer offset (dx, dy) of the best score
  cv::Point2d offset;  // sub-pixel offset of the peak (dx, dy)
  float score;
  float second;  // the best score outside the exclusion around the peak (0 until it is needed)
  double residual;
  cv::Point second_at{-1, -1};   // where `second` lies (column, row of the surface), once searched
  bool second_searched = false;  // whether the ambiguity test searched it
};

// Half-width of the neighbourhood of the best score that the second-best search leaves out: the
// main lobe of the correlation peak (5 x 5).
inline constexpr int kAmbiguityExclusion = 2;

// Where the highest score of the surface outside the exclusion box around (px, py) lies (column,
// row; the first of equal scores in row-major order), or (-1, -1) when the box covers the whole
// surface. The scans of these functions are fallback/peak.hpp's kernel (its SIMD form, exact on
// every target).
cv::Point second_peak(const float* surface, int search_radius, int px, int py);

// The highest score of the surface outside the (2 kAmbiguityExclusion + 1)^2 box centred on the
// best score at column px, row py (0 when the box covers the whole surface).
float second_peak_score(const float* surface, int search_radius, int px, int py);

// The ambiguity test: (1 - best) / (1 - second) > max_ambiguity; never when max_ambiguity is 0.
bool ambiguous(float best, float second, double max_ambiguity);

// The highest score (ties: first in row-major order) of a (2s+1)^2 surface, then the checks in the
// paper's order: interior to the search area, minimum score, quadric maximum, within one pixel,
// fit; then (beyond the paper) the ambiguity test against the second-best peak.
PeakResult find_peak(const float* surface, int search_radius, const TrackOptions& options);

}  // namespace sightline::detail
