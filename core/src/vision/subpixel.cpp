#include "vision/subpixel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "kernels/simd/peak_simd.hpp"

namespace sightline::detail {

QuadricFit fit_quadric(const float s[9]) {
  // The 3 x 3 grid is an orthogonal design for x, y and x y, so b, c, e are plain projections; a,
  // d, f solve the 3 x 3 normal equations of 1, x^2, y^2 (sums 9, 6, 6, 6, 4), in closed form.
  double s0 = 0, sx = 0, sy = 0, sxy = 0, sxx = 0, syy = 0;
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x) {
      const double v = s[(y + 1) * 3 + (x + 1)];
      s0 += v;
      sx += x * v;
      sy += y * v;
      sxy += x * y * v;
      sxx += x * x * v;
      syy += y * y * v;
    }
  QuadricFit q{};
  q.b = sx / 6;
  q.c = sy / 6;
  q.e = sxy / 4;
  q.d = sxx / 2 - s0 / 3;
  q.f = syy / 2 - s0 / 3;
  q.a = (5 * s0 - 3 * (sxx + syy)) / 9;
  const double det = 4 * q.d * q.f - q.e * q.e;
  q.maximum = q.d < 0 && det > 0;
  if (det != 0) q.offset = {(q.e * q.c - 2 * q.f * q.b) / det, (q.e * q.b - 2 * q.d * q.c) / det};
  double sum_sq = 0;
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x) {
      const double model = q.a + q.b * x + q.c * y + q.d * x * x + q.e * x * y + q.f * y * y;
      const double r = s[(y + 1) * 3 + (x + 1)] - model;
      sum_sq += r * r;
    }
  q.residual = sum_sq / 3;
  return q;
}

cv::Point second_peak(const float* surface, int s, int px, int py) {
  const int side = 2 * s + 1;
  const peak_kernel::Exclusion box{px - kAmbiguityExclusion, py - kAmbiguityExclusion,
                                   px + kAmbiguityExclusion, py + kAmbiguityExclusion};
  const int at = peak_kernel::simd::first_maximum(surface, side, box);
  return at < 0 ? cv::Point(-1, -1) : cv::Point(at % side, at / side);
}

namespace {

// The score at a second peak of second_peak()'s, 0 for none.
float score_at(const float* surface, int s, cv::Point at) {
  return at.x < 0 ? 0.0f : std::max(0.0f, surface[at.y * (2 * s + 1) + at.x]);
}

}  // namespace

float second_peak_score(const float* surface, int s, int px, int py) {
  return score_at(surface, s, second_peak(surface, s, px, py));
}

bool ambiguous(float best, float second, double max_ambiguity) {
  if (!(max_ambiguity > 0)) return false;
  // (1 - best) / (1 - second) > max_ambiguity without the division: 1 - score is the windows'
  // squared difference over their energy, so this is a ratio test on the two matches' SSDs (Lowe's,
  // squared). Equal scores are a ratio of 1 (also when both are 1, where the quotient is 0 / 0).
  const double miss_best = 1.0 - best, miss_second = 1.0 - second;
  return miss_best > max_ambiguity * miss_second || (second >= best && max_ambiguity < 1);
}

PeakResult find_peak(const float* surface, int s, const TrackOptions& o) {
  const int side = 2 * s + 1;
  const int best =
      peak_kernel::simd::first_maximum(surface, side, {});  // the first of equal scores wins
  PeakResult r{};
  r.peak = {best % side - s, best / side - s};
  r.offset = r.peak;
  r.score = surface[best];
  const int px = best % side, py = best / side;
  if (px == 0 || py == 0 || px == side - 1 || py == side - 1) {
    r.status = TrackStatus::PeakOnBorder;
    return r;
  }
  if (r.score < o.min_score) {
    r.status = TrackStatus::LowScore;
    return r;
  }
  float n[9];
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x) n[(y + 1) * 3 + (x + 1)] = surface[(py + y) * side + (px + x)];
  const QuadricFit q = fit_quadric(n);
  r.residual = q.residual;
  if (!q.maximum) {
    r.status = TrackStatus::NotAMaximum;
    return r;
  }
  if (std::abs(q.offset.x) > 1 || std::abs(q.offset.y) > 1) {
    r.status = TrackStatus::SubpixelJump;
    return r;
  }
  r.offset = cv::Point2d(r.peak) + q.offset;
  if (q.residual > o.max_residual) {
    r.status = TrackStatus::BadFit;
    return r;
  }
  r.second_at = second_peak(surface, s, px, py);
  r.second_searched = true;
  r.second = score_at(surface, s, r.second_at);
  r.status =
      ambiguous(r.score, r.second, o.max_ambiguity) ? TrackStatus::Ambiguous : TrackStatus::Tracked;
  return r;
}

}  // namespace sightline::detail
