// track(): surfaces on the chosen backend, then one shared peak search, fit and refinement.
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

  cv::Mat surfaces;
  try {
    detail::run_surfaces(backend, prev, curr, queries, params, surfaces);
  } catch (const cv::Exception& e) {
    throw Error(std::string(who) + ": OpenCV error: " + e.what());
  }
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const detail::PeakResult peak = detail::find_peak(surfaces.ptr<float>(static_cast<int>(k)), params.search_radius, o);
    TrackResult& r = results[owner[k]];
    r.status = peak.status;
    r.score = peak.score;
    r.residual = peak.residual;
    if (peak.status != TrackStatus::Tracked) continue;
    const correlation_kernel::Query& q = queries[k];
    cv::Point2d displacement(q.search_x - q.template_x + peak.offset.x, q.search_y - q.template_y + peak.offset.y);
    if (o.subpixel == SubpixelMethod::Refined) {
      const cv::Point2d quadric = displacement;
      if (refine_lucas_kanade(prev, curr, {q.template_x, q.template_y}, half, displacement) &&
          (std::abs(displacement.x - quadric.x) > 1 || std::abs(displacement.y - quadric.y) > 1)) {
        r.status = TrackStatus::SubpixelJump;
        continue;
      }
    }
    r.point = points[owner[k]] + displacement;
  }
  return results;
}

}  // namespace sightline
