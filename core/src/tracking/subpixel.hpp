// The peak of a correlation surface and its sub-pixel position (reference paper, eqs. 4-6): one piece
// of code after every backend's surface, so every backend yields identical tracks.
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
  TrackStatus status;  // Tracked, PeakOnBorder, LowScore, NotAMaximum, SubpixelJump or BadFit
  cv::Point peak;      // integer offset (dx, dy) of the best score
  cv::Point2d offset;  // sub-pixel offset of the peak (dx, dy)
  float score;
  double residual;
};

// The highest score (ties: first in row-major order) of a (2s+1)^2 surface, then the checks in the
// paper's order: interior to the search area, minimum score, quadric maximum, within one pixel, fit.
PeakResult find_peak(const float* surface, int search_radius, const TrackOptions& options);

}  // namespace sightline::detail
