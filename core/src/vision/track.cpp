// track(): surfaces on the chosen backend, then one shared peak search, fit and refinement.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "fallback/correlation.hpp"
#include "parallel.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"
#include "vision/correlation.hpp"
#include "vision/refine.hpp"
#include "vision/subpixel.hpp"
#include "vision/track.hpp"

namespace sightline {
namespace {

using detail::gray_view;
using detail::refine_translation;
using detail::Refinement;
using detail::template_patch;
using detail::TemplatePatch;

constexpr std::array<std::string_view, 10> kStatusNames = {
    "tracked",       "out_of_image", "peak_on_border", "low_score", "not_a_maximum",
    "subpixel_jump", "bad_fit",      "invalid_input",  "ambiguous", "inconsistent"};

// One feature's match from its surface: the shared peak search and fit, then the chosen sub-pixel
// method. displacement is the template window's, from `from` (the template's frame) into `to`.
struct Match {
  detail::PeakResult peak;
  TrackStatus status;
  cv::Point2d displacement;
  const float* surface;
};

// The Refined method (beyond the paper): Lucas-Kanade from the quadric's peak, or from the integer
// peak where the quadric is no maximum, jumps or fits badly (those checks judge the quadric as a
// sub-pixel estimator, which the refinement replaces; such a match is kept only when the refined
// windows correlate, zero-mean, at least kMinRescuedZncc: under a translation they do up to the
// 8-bit rounding and the aliasing of sharp edges, 0.95-1 on photographs, while at occlusions and
// other motion the surface's odd shape was the paper's evidence of a wrong match). Then the
// ambiguity test like with like (below). A refinement that cannot run (too little texture, the
// window leaves the frame) keeps the paper's result and statuses; one that ends more than a pixel
// from the integer peak is a SubpixelJump.
constexpr float kMinRescuedZncc = 0.95f;

// The peak search, fit and refinement of this many features make one task for a thread.
constexpr int kFeaturesPerStrip = 16;

void refine_match(Match& m, const correlation_kernel::Query& q, const cv::Mat& from,
                  const cv::Mat& to, int half, int search_radius, const TrackOptions& o) {
  const TrackStatus paper = m.status;
  const bool quadric_failed = paper == TrackStatus::NotAMaximum ||
                              paper == TrackStatus::SubpixelJump || paper == TrackStatus::BadFit;
  if (paper != TrackStatus::Tracked && paper != TrackStatus::Ambiguous && !quadric_failed) return;
  const cv::Point2d integer(q.search_x - q.template_x + m.peak.peak.x,
                            q.search_y - q.template_y + m.peak.peak.y);
  const cv::Point2d start = quadric_failed ? integer : m.displacement;
  detail::PatchStorage storage;
  const cv::Point centre(q.template_x, q.template_y);
  const TemplatePatch patch = template_patch(gray_view(from), centre, 2 * half + 1, storage);
  cv::Point2d d = start;
  const Refinement r = refine_translation(patch, gray_view(to), centre, d);
  if (!r.ok) return;
  if (std::abs(d.x - integer.x) > 1 || std::abs(d.y - integer.y) > 1) {
    m.status = TrackStatus::SubpixelJump;
    return;
  }
  if (quadric_failed && r.zncc < kMinRescuedZncc) return;
  m.displacement = d;
  // The ambiguity test, like with like: where the integer scores find a rival, the rival is refined
  // too and the refined scores decide. A rival that the refinement pulls back into the best match
  // stays a rival: its window matched nearly as well more than two pixels away, a basin too wide to
  // localise the feature under any change of appearance (exempting those made the closed loop's
  // near features worse: median error 0.84 m against 0.58 m at 50-100 m on the short flight).
  const int px = m.peak.peak.x + search_radius, py = m.peak.peak.y + search_radius;
  const cv::Point rival = m.peak.second_searched
                              ? m.peak.second_at
                              : detail::second_peak(m.surface, search_radius, px, py);
  const float second =
      rival.x < 0 ? 0.0f : std::max(0.0f, m.surface[rival.y * (2 * search_radius + 1) + rival.x]);
  m.status = TrackStatus::Tracked;
  if (!detail::ambiguous(m.peak.score, second, o.max_ambiguity)) return;
  cv::Point2d d2(q.search_x - q.template_x + rival.x - search_radius,
                 q.search_y - q.template_y + rival.y - search_radius);
  const Refinement r2 = refine_translation(patch, gray_view(to), centre, d2);
  if (!r2.ok || detail::ambiguous(r.score, r2.score, o.max_ambiguity))
    m.status = TrackStatus::Ambiguous;
}

// backward: the forward-backward check's way back, which only asks where the match returns to,
// well within its max_forward_backward of a pixel: with the Refined method the quadric's peak, or
// the integer peak where the quadric fails (as the forward refinement starts from), without
// refining.
Match match_from_surface(const float* surface, const correlation_kernel::Query& q,
                         const cv::Mat& from, const cv::Mat& to, int half, int search_radius,
                         const TrackOptions& o, bool backward = false) {
  Match m{detail::find_peak(surface, search_radius, o), TrackStatus::Tracked, {}, surface};
  m.status = m.peak.status;
  m.displacement = {q.search_x - q.template_x + m.peak.offset.x,
                    q.search_y - q.template_y + m.peak.offset.y};
  if (o.subpixel != SubpixelMethod::Refined) return m;
  if (!backward) {
    refine_match(m, q, from, to, half, search_radius, o);
  } else if (m.status == TrackStatus::NotAMaximum || m.status == TrackStatus::SubpixelJump ||
             m.status == TrackStatus::BadFit) {
    m.displacement = cv::Point2d(q.search_x - q.template_x + m.peak.peak.x,
                                 q.search_y - q.template_y + m.peak.peak.y);
    m.status = TrackStatus::Tracked;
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
// fails the paper's checks on the way back) is Inconsistent. Each feature's way back depends on its
// own forward match alone, in two steps:
//
// The search back of a tracked feature (its result r, its start), or false when none can be made
// (r is then Inconsistent).
bool back_query(TrackResult& r, cv::Point2d start, const correlation_kernel::Params& params,
                cv::Size size, correlation_kernel::Query& q) {
  const int half = params.template_size / 2;
  const cv::Point t(cvRound(r.point.x), cvRound(r.point.y));
  // Near the border the search is moved inwards: it still holds the start when the feature is at
  // least one pixel plus the template's half inside the search's reach.
  cv::Point c(cvRound(start.x), cvRound(start.y));
  if (!detail::template_fits(t, half, size) ||
      !fitting_search_centre(c, half, params.search_radius, size)) {
    r.status = TrackStatus::Inconsistent;
    r.point = start;
    return false;
  }
  q = {t.x, t.y, c.x, c.y};
  return true;
}

// The verdict from the way back's surface.
void judge_back(TrackResult& r, cv::Point2d start, const float* surface,
                const correlation_kernel::Query& q, const cv::Mat& prev, const cv::Mat& curr,
                const correlation_kernel::Params& params, const TrackOptions& back,
                double max_forward_backward) {
  const Match m = match_from_surface(surface, q, curr, prev, params.template_size / 2,
                                     params.search_radius, back,
                                     /*backward=*/true);
  const cv::Point2d returned = r.point + m.displacement;
  if (m.status != TrackStatus::Tracked ||
      std::hypot(returned.x - start.x, returned.y - start.y) > max_forward_backward) {
    r.status = TrackStatus::Inconsistent;
    r.point = start;
  }
}

// The way back only has to return to the start (see tracking.hpp): no ambiguity test.
TrackOptions back_options(const TrackOptions& o) {
  TrackOptions back = o;
  back.max_ambiguity = 0;
  return back;
}

// The check of every tracked feature at once, in one batched run_surfaces call (the OpenCL path).
void check_forward_backward(Backend backend, const cv::Mat& prev, const cv::Mat& curr,
                            std::span<const cv::Point2d> points,
                            const correlation_kernel::Params& params, const TrackOptions& o,
                            detail::TrackWorkspace& ws) {
  std::vector<TrackResult>& results = ws.results;
  std::vector<correlation_kernel::Query>& queries = ws.back_queries;
  std::vector<std::size_t>& owner = ws.back_owner;
  queries.clear();
  owner.clear();
  for (std::size_t i = 0; i < results.size(); ++i) {
    correlation_kernel::Query q;
    if (results[i].ok() && back_query(results[i], points[i], params, prev.size(), q)) {
      queries.push_back(q);
      owner.push_back(i);
    }
  }
  if (queries.empty()) return;
  cv::Mat surfaces = detail::reusable_rows(ws.back_surfaces, static_cast<int>(queries.size()),
                                           static_cast<int>(params.surface_size()));
  detail::run_surfaces(backend, curr, prev, queries, params, surfaces);
  const TrackOptions back = back_options(o);
  detail::parallel_strips(
      static_cast<int>(queries.size()), kFeaturesPerStrip, [&](int begin, int end) {
        for (int k = begin; k < end; ++k)
          judge_back(results[owner[k]], points[owner[k]], surfaces.ptr<float>(k), queries[k], prev,
                     curr, params, back, o.max_forward_backward);
      });
}

}  // namespace

std::string_view status_name(TrackStatus status) noexcept {
  const auto i = static_cast<std::size_t>(status);
  return i < kStatusNames.size() ? kStatusNames[i] : "unknown";
}

void detail::check_track_options(const TrackOptions& o, const char* who) {
  (void)detail::checked_correlation_params(o.template_size, o.search_radius, who);
  if (!std::isfinite(o.min_score)) throw Error(std::string(who) + ": min_score must be finite");
  if (!(o.max_residual >= 0)) throw Error(std::string(who) + ": max_residual must be >= 0");
  if (!(o.max_ambiguity >= 0) || !std::isfinite(o.max_ambiguity))
    throw Error(std::string(who) +
                ": max_ambiguity must be finite and >= 0 (0 turns the check off), got " +
                std::to_string(o.max_ambiguity));
  if (!(o.max_forward_backward >= 0) || !std::isfinite(o.max_forward_backward))
    throw Error(std::string(who) +
                ": max_forward_backward must be finite and >= 0 (0 turns the check off), got " +
                std::to_string(o.max_forward_backward));
}

cv::Mat detail::reusable_rows(cv::Mat& storage, int rows, int cols) {
  if (storage.rows < rows || storage.cols != cols || storage.type() != CV_32FC1)
    storage.create(std::max(rows, 2 * (storage.cols == cols ? storage.rows : 0)), cols, CV_32FC1);
  return storage.rowRange(0, rows);
}

void detail::track_into(const cv::Mat& prev, const cv::Mat& curr,
                        std::span<const cv::Point2d> points, std::span<const cv::Point2d> predicted,
                        const TrackOptions& o, TrackWorkspace& ws) {
  const char* who = "track";
  detail::check_track_options(o, who);
  const correlation_kernel::Params params =
      detail::checked_correlation_params(o.template_size, o.search_radius, who);
  detail::check_frames(prev.size(), prev.type(), curr.size(), curr.type(), who);
  if (!predicted.empty() && predicted.size() != points.size()) {
    throw Error(std::string(who) + ": predicted must be empty or as long as points (" +
                std::to_string(predicted.size()) + " and " + std::to_string(points.size()) + ")");
  }
  const Backend backend = resolve_backend(o.backend);

  const int half = params.template_size / 2;
  std::vector<TrackResult>& results = ws.results;
  std::vector<correlation_kernel::Query>& queries = ws.queries;
  std::vector<std::size_t>& owner = ws.owner;
  results.assign(points.size(), TrackResult{});
  queries.clear();
  owner.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2d p = points[i], q = predicted.empty() ? p : predicted[i];
    results[i].point = p;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(q.x) || !std::isfinite(q.y) ||
        std::abs(p.x) > 1e9 || std::abs(p.y) > 1e9 || std::abs(q.x) > 1e9 || std::abs(q.y) > 1e9) {
      results[i].status = TrackStatus::InvalidInput;
      continue;
    }
    const cv::Point t(cvRound(p.x), cvRound(p.y)), s(cvRound(q.x), cvRound(q.y));
    if (!detail::template_fits(t, half, prev.size()) ||
        !detail::search_fits(s, half, params.search_radius, curr.size())) {
      results[i].status = TrackStatus::OutOfImage;
      continue;
    }
    queries.push_back({t.x, t.y, s.x, s.y});
    owner.push_back(i);
  }
  if (queries.empty()) return;

  const auto take_match = [&](int k, const float* surface) {
    const Match m =
        match_from_surface(surface, queries[k], prev, curr, half, params.search_radius, o);
    TrackResult& r = results[owner[k]];
    r.status = m.status;
    r.score = m.peak.score;
    r.residual = m.peak.residual;
    if (m.status == TrackStatus::Tracked) r.point = points[owner[k]] + m.displacement;
  };
  const bool forward_backward = o.max_forward_backward > 0;
  try {
    const int count = static_cast<int>(queries.size());
    const int cols = static_cast<int>(params.surface_size());
    cv::Mat surfaces = reusable_rows(ws.surfaces, count, cols);
    if (backend == Backend::OpenCL) {
      // One launch for every surface, then one for every way back.
      detail::run_surfaces(backend, prev, curr, queries, params, surfaces);
      detail::parallel_strips(count, kFeaturesPerStrip, [&](int begin, int end) {
        for (int k = begin; k < end; ++k) take_match(k, surfaces.ptr<float>(k));
      });
      if (forward_backward) check_forward_backward(backend, prev, curr, points, params, o, ws);
      if (ws.results_ready.call) {
        detail::parallel_strips(count, kFeaturesPerStrip, [&](int begin, int end) {
          ws.results_ready.call(ws.results_ready.context,
                                {owner.data() + begin, static_cast<std::size_t>(end - begin)});
        });
      }
      return;
    }
    // On the CPU each strip of features goes the whole way at once (surfaces, matches, the way back
    // and its verdicts) while its windows are in cache, in one parallel pass: features are
    // independent, so the bits are those of any other split.
    cv::Mat back_surfaces = reusable_rows(ws.back_surfaces, count, cols);
    ws.back_queries.resize(queries.size());
    ws.back_owner.resize(queries.size());
    const TrackOptions back = back_options(o);
    const GrayView v1 = gray_view(prev), v2 = gray_view(curr);
    // The way back of features [begin, end), whose forward matches are made.
    const auto way_back = [&](int begin, int end) {
      int n = begin;  // the strip's ways back, compacted into its own rows
      for (int k = begin; k < end; ++k) {
        TrackResult& r = results[owner[k]];
        if (r.ok() && back_query(r, points[owner[k]], params, prev.size(), ws.back_queries[n]))
          ws.back_owner[n++] = owner[k];
      }
      if (n == begin) return;
      cpu_surfaces(backend, v2, v1,
                   {ws.back_queries.data() + begin, static_cast<std::size_t>(n - begin)}, params,
                   back_surfaces.ptr<float>(begin));
      for (int k = begin; k < n; ++k)
        judge_back(results[ws.back_owner[k]], points[ws.back_owner[k]], back_surfaces.ptr<float>(k),
                   ws.back_queries[k], prev, curr, params, back, o.max_forward_backward);
    };
    detail::parallel_strips(count, kFeaturesPerStrip, [&](int begin, int end) {
      const std::span<const correlation_kernel::Query> strip(queries.data() + begin,
                                                             static_cast<std::size_t>(end - begin));
      cpu_surfaces(backend, v1, v2, strip, params, surfaces.ptr<float>(begin));
      for (int k = begin; k < end; ++k) take_match(k, surfaces.ptr<float>(k));
      if (forward_backward) way_back(begin, end);
      if (ws.results_ready.call)
        ws.results_ready.call(ws.results_ready.context,
                              {owner.data() + begin, static_cast<std::size_t>(end - begin)});
    });
  } catch (const cv::Exception& e) {
    throw Error(std::string(who) + ": OpenCV error: " + e.what());
  }
}

std::vector<TrackResult> track(const cv::Mat& prev, const cv::Mat& curr,
                               std::span<const cv::Point2d> points,
                               std::span<const cv::Point2d> predicted, const TrackOptions& o) {
  detail::TrackWorkspace ws;
  detail::track_into(prev, curr, points, predicted, o, ws);
  return std::move(ws.results);
}

}  // namespace sightline
