// track(): surfaces on the chosen backend, then one shared peak search, fit and refinement.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "fallback/correlation.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"
#include "tracking/correlation_dispatch.hpp"
#include "tracking/subpixel.hpp"

namespace sightline {
namespace {

constexpr std::array<std::string_view, 10> kStatusNames = {
    "tracked", "out_of_image", "peak_on_border", "low_score", "not_a_maximum", "subpixel_jump", "bad_fit",
    "invalid_input", "ambiguous", "inconsistent"};

double bilinear(const cv::Mat& img, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const std::uint8_t* r0 = img.ptr<std::uint8_t>(y0);
  const std::uint8_t* r1 = img.ptr<std::uint8_t>(y0 + 1);
  const double top = r0[x0] + fx * (r0[x0 + 1] - r0[x0]);
  const double bottom = r1[x0] + fx * (r1[x0 + 1] - r1[x0]);
  return top + fy * (bottom - top);
}

// Beyond the paper: translation-only inverse-compositional Lucas-Kanade of the template against
// curr, started at the quadric's peak, with the windows' means removed (a brightness offset between
// frames does not bias it). The quadric alone is biased towards whole pixels ("pixel locking");
// this removes most of that bias. Returns false (keeping `displacement`) when the template has too
// little texture to refine or an iteration would leave the image.
bool refine_lucas_kanade(const cv::Mat& prev, const cv::Mat& curr, cv::Point centre, int half,
                         cv::Point2d& displacement) {
  const int inner = half - 1;  // central differences need the template's own border pixels
  if (inner < 1) return false;
  const int n = (2 * inner + 1) * (2 * inner + 1);
  std::vector<double> t(n), gx(n), gy(n);
  double hxx = 0, hxy = 0, hyy = 0, t_mean = 0;
  int i = 0;
  for (int v = -inner; v <= inner; ++v) {
    const std::uint8_t* row = prev.ptr<std::uint8_t>(centre.y + v) + centre.x;
    const std::uint8_t* up = prev.ptr<std::uint8_t>(centre.y + v - 1) + centre.x;
    const std::uint8_t* down = prev.ptr<std::uint8_t>(centre.y + v + 1) + centre.x;
    for (int u = -inner; u <= inner; ++u, ++i) {
      t[i] = row[u];
      gx[i] = 0.5 * (row[u + 1] - row[u - 1]);
      gy[i] = 0.5 * (down[u] - up[u]);
      hxx += gx[i] * gx[i];
      hxy += gx[i] * gy[i];
      hyy += gy[i] * gy[i];
      t_mean += t[i];
    }
  }
  t_mean /= n;
  const double det = hxx * hyy - hxy * hxy;
  const double trace = hxx + hyy;
  // Too little texture in some direction: det / trace^2 (about the ratio of the smaller eigenvalue of
  // H to the larger when it is small; 1/4 when they are equal) under 1%.
  if (!(det > 0) || det < 1e-2 * trace * trace) return false;
  cv::Point2d d = displacement;
  std::vector<double> w(n);
  for (int iteration = 0; iteration < 10; ++iteration) {
    const double ox = centre.x + d.x, oy = centre.y + d.y;
    if (ox - inner < 0 || oy - inner < 0 || ox + inner + 1 >= curr.cols || oy + inner + 1 >= curr.rows) return false;
    double w_mean = 0;
    i = 0;
    for (int v = -inner; v <= inner; ++v)
      for (int u = -inner; u <= inner; ++u, ++i) {
        w[i] = bilinear(curr, ox + u, oy + v);
        w_mean += w[i];
      }
    w_mean /= n;
    double bx = 0, by = 0;
    for (i = 0; i < n; ++i) {
      const double e = (w[i] - w_mean) - (t[i] - t_mean);
      bx += gx[i] * e;
      by += gy[i] * e;
    }
    const double step_x = (hyy * bx - hxy * by) / det, step_y = (hxx * by - hxy * bx) / det;
    d.x -= step_x;
    d.y -= step_y;
    if (std::abs(step_x) < 1e-3 && std::abs(step_y) < 1e-3) break;
  }
  displacement = d;
  return true;
}

// One feature's match from its surface: the shared peak search and fit, then the chosen sub-pixel
// method. displacement is the template window's, from `from` (the template's frame) into `to`.
struct Match {
  detail::PeakResult peak;
  TrackStatus status;
  cv::Point2d displacement;
};

// keep_quadric: when the refinement runs more than a pixel from the quadric's peak, keep the
// quadric's position instead of failing (the backward pass only asks where the match returns to).
Match match_from_surface(const float* surface, const correlation_kernel::Query& q, const cv::Mat& from,
                         const cv::Mat& to, int half, int search_radius, const TrackOptions& o,
                         bool keep_quadric = false) {
  Match m{detail::find_peak(surface, search_radius, o), TrackStatus::Tracked, {}};
  m.status = m.peak.status;
  if (m.status != TrackStatus::Tracked) return m;
  m.displacement = {q.search_x - q.template_x + m.peak.offset.x, q.search_y - q.template_y + m.peak.offset.y};
  if (o.subpixel == SubpixelMethod::Refined) {
    const cv::Point2d quadric = m.displacement;
    if (refine_lucas_kanade(from, to, {q.template_x, q.template_y}, half, m.displacement) &&
        (std::abs(m.displacement.x - quadric.x) > 1 || std::abs(m.displacement.y - quadric.y) > 1)) {
      if (keep_quadric)
        m.displacement = quadric;
      else
        m.status = TrackStatus::SubpixelJump;
    }
  }
  return m;
}

// The nearest centre to c whose search area fits in an image of this size (c itself when it fits);
// false when no centre fits.
bool fitting_search_centre(cv::Point& c, int half, int radius, cv::Size size) {
  const int margin = half + radius;
  if (2 * margin >= size.width || 2 * margin >= size.height) return false;
  c.x = std::clamp(c.x, margin, size.width - 1 - margin);
  c.y = std::clamp(c.y, margin, size.height - 1 - margin);
  return true;
}

// Forward-backward check (beyond the paper): each tracked feature's window at its new position in
// curr is searched for again in prev, around where the feature started, with the same peak search
// and sub-pixel method; a match that does not come back within max_forward_backward pixels (or
// fails the paper's checks on the way back) is Inconsistent. One batched run_surfaces call.
void check_forward_backward(Backend backend, const cv::Mat& prev, const cv::Mat& curr,
                            std::span<const cv::Point2d> points, const correlation_kernel::Params& params,
                            const TrackOptions& o, std::vector<TrackResult>& results) {
  const int half = params.template_size / 2;
  std::vector<correlation_kernel::Query> queries;
  std::vector<std::size_t> owner;
  for (std::size_t i = 0; i < results.size(); ++i) {
    TrackResult& r = results[i];
    if (!r.ok()) continue;
    const cv::Point t(cvRound(r.point.x), cvRound(r.point.y));
    // Near the border the search is moved inwards: it still holds the start when the feature is at
    // least one pixel plus the template's half inside the search's reach.
    cv::Point c(cvRound(points[i].x), cvRound(points[i].y));
    if (!detail::template_fits(t, half, curr.size()) ||
        !fitting_search_centre(c, half, params.search_radius, prev.size())) {
      r.status = TrackStatus::Inconsistent;
      r.point = points[i];
      continue;
    }
    queries.push_back({t.x, t.y, c.x, c.y});
    owner.push_back(i);
  }
  if (queries.empty()) return;
  cv::Mat surfaces;
  detail::run_surfaces(backend, curr, prev, queries, params, surfaces);
  TrackOptions back = o;
  back.max_ambiguity = 0;  // the way back only has to return to the start; see tracking.hpp
  for (std::size_t k = 0; k < queries.size(); ++k) {
    TrackResult& r = results[owner[k]];
    const cv::Point2d start = points[owner[k]];
    const Match m = match_from_surface(surfaces.ptr<float>(static_cast<int>(k)), queries[k], curr, prev, half,
                                       params.search_radius, back, /*keep_quadric=*/true);
    const cv::Point2d returned = r.point + m.displacement;
    if (m.status != TrackStatus::Tracked ||
        std::hypot(returned.x - start.x, returned.y - start.y) > o.max_forward_backward) {
      r.status = TrackStatus::Inconsistent;
      r.point = start;
    }
  }
}

}  // namespace

std::string_view status_name(TrackStatus status) noexcept {
  const auto i = static_cast<std::size_t>(status);
  return i < kStatusNames.size() ? kStatusNames[i] : "unknown";
}

std::vector<TrackResult> track(const cv::Mat& prev, const cv::Mat& curr, std::span<const cv::Point2d> points,
                               std::span<const cv::Point2d> predicted, const TrackOptions& o) {
  const char* who = "track";
  const correlation_kernel::Params params = detail::checked_correlation_params(o.template_size, o.search_radius, who);
  detail::check_frames(prev.size(), prev.type(), curr.size(), curr.type(), who);
  if (!predicted.empty() && predicted.size() != points.size()) {
    throw Error(std::string(who) + ": predicted must be empty or as long as points (" +
                std::to_string(predicted.size()) + " and " + std::to_string(points.size()) + ")");
  }
  if (!std::isfinite(o.min_score)) throw Error(std::string(who) + ": min_score must be finite");
  if (!(o.max_residual >= 0)) throw Error(std::string(who) + ": max_residual must be >= 0");
  if (!(o.max_ambiguity >= 0) || !std::isfinite(o.max_ambiguity))
    throw Error(std::string(who) + ": max_ambiguity must be finite and >= 0 (0 turns the check off), got " +
                std::to_string(o.max_ambiguity));
  if (!(o.max_forward_backward >= 0) || !std::isfinite(o.max_forward_backward))
    throw Error(std::string(who) + ": max_forward_backward must be finite and >= 0 (0 turns the check off), got " +
                std::to_string(o.max_forward_backward));
  const Backend backend = resolve_backend(o.backend);

  const int half = params.template_size / 2;
  std::vector<TrackResult> results(points.size());
  std::vector<correlation_kernel::Query> queries;
  std::vector<std::size_t> owner;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2d p = points[i], q = predicted.empty() ? p : predicted[i];
    results[i].point = p;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(q.x) || !std::isfinite(q.y) ||
        std::abs(p.x) > 1e9 || std::abs(p.y) > 1e9 || std::abs(q.x) > 1e9 || std::abs(q.y) > 1e9) {
      results[i].status = TrackStatus::InvalidInput;
      continue;
    }
    const cv::Point t(cvRound(p.x), cvRound(p.y)), s(cvRound(q.x), cvRound(q.y));
    if (!detail::template_fits(t, half, prev.size()) || !detail::search_fits(s, half, params.search_radius, curr.size())) {
      results[i].status = TrackStatus::OutOfImage;
      continue;
    }
    queries.push_back({t.x, t.y, s.x, s.y});
    owner.push_back(i);
  }
  if (queries.empty()) return results;

  try {
    cv::Mat surfaces;
    detail::run_surfaces(backend, prev, curr, queries, params, surfaces);
    for (std::size_t k = 0; k < queries.size(); ++k) {
      const Match m = match_from_surface(surfaces.ptr<float>(static_cast<int>(k)), queries[k], prev, curr, half,
                                         params.search_radius, o);
      TrackResult& r = results[owner[k]];
      r.status = m.status;
      r.score = m.peak.score;
      r.residual = m.peak.residual;
      if (m.status == TrackStatus::Tracked) r.point = points[owner[k]] + m.displacement;
    }
    if (o.max_forward_backward > 0) check_forward_backward(backend, prev, curr, points, params, o, results);
  } catch (const cv::Exception& e) {
    throw Error(std::string(who) + ": OpenCV error: " + e.what());
  }
  return results;
}

}  // namespace sightline
