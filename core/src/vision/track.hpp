// track()'s internals (track.cpp) for the Tracker: its option checks and the workspace it tracks in
// frame after frame without allocating.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "fallback/correlation.hpp"
#include "sightline/tracking.hpp"

namespace sightline::detail {

// The option checks of track() (those that need no frame), naming `caller`, so that the Tracker
// checks its options where it is made.
void check_track_options(const TrackOptions& o, const char* caller);

// The first `rows` rows of `storage` (cols CV_32FC1 each), which grows (to at least twice what it
// held) only when too small: a surfaces buffer reused from frame to frame without allocating.
cv::Mat reusable_rows(cv::Mat& storage, int rows, int cols);

// What track() works in, kept by a caller that tracks frame after frame (the Tracker) so that the
// steady state allocates nothing: every buffer only grows.
struct TrackWorkspace {
  std::vector<TrackResult> results;
  std::vector<correlation_kernel::Query> queries, back_queries;
  std::vector<std::size_t> owner, back_owner;
  cv::Mat surfaces, back_surfaces;
  // When set, called on a strip's thread once its features' results are final, with their indices
  // (into points and results; the features without a search are left out): the Tracker's
  // key-template matches run there, while the strip's pixels are in cache, without a parallel call
  // of their own.
  struct ResultsReady {
    void (*call)(void* context, std::span<const std::size_t> features) = nullptr;
    void* context = nullptr;
  } results_ready;
};

// track() into ws.results (same arguments, checks and bits).
void track_into(const cv::Mat& prev, const cv::Mat& curr, std::span<const cv::Point2d> points,
                std::span<const cv::Point2d> predicted, const TrackOptions& options,
                TrackWorkspace& ws);

}  // namespace sightline::detail
