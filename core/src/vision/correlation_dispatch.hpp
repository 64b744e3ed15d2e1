// Shared by the correlation API and the tracker: checks and the backend dispatch of the surfaces.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "fallback/correlation.hpp"
#include "kernels/simd/harris_simd.hpp"
#include "sightline/backend.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"

namespace sightline::detail {

correlation_kernel::Params checked_correlation_params(int template_size, int search_radius,
                                                      const char* caller);
void check_frames(cv::Size prev, int prev_type, cv::Size curr, int curr_type, const char* caller);
// The option checks of track() and select_features() (those that need no frame), naming `caller`,
// so that the Tracker checks its options where it is made.
void check_track_options(const TrackOptions& o, const char* caller);
void check_feature_options(const FeatureOptions& o, const char* caller);
bool template_fits(cv::Point p, int half, cv::Size size) noexcept;
bool search_fits(cv::Point p, int half, int radius, cv::Size size) noexcept;
GrayView gray_view(const cv::Mat& m) noexcept;

// Surfaces of valid queries on a resolved backend (OpenCL: one launch).
void run_surfaces(Backend backend, cv::InputArray prev, cv::InputArray curr,
                  std::span<const correlation_kernel::Query> queries,
                  const correlation_kernel::Params& params, cv::OutputArray surfaces);

// The surfaces of queries on a CPU backend (Scalar or Simd), on the calling thread: each query's
// row is a function of that query alone, whatever the batch (the bits of any split are the same).
void cpu_surfaces(Backend backend, const GrayView& prev, const GrayView& curr,
                  std::span<const correlation_kernel::Query> queries,
                  const correlation_kernel::Params& params, float* surfaces);

// The first `rows` rows of `storage` (cols CV_32FC1 each), which grows (to at least twice what it
// held) only when too small: a surfaces buffer reused from frame to frame without allocating.
cv::Mat reusable_rows(cv::Mat& storage, int rows, int cols);

// harris() for a response that selection reads next: the same bits, written through the caches
// (a response over 1 MiB otherwise goes out with streaming stores, and selection reads it back from
// memory).
void harris_for_selection(const cv::Mat& src, cv::Mat& dst, const HarrisOptions& options);

// The SIMD job harris_for_selection runs for these options, after its checks, with dst made the
// response's size: for a caller that runs the strips itself (selection's candidate pass fused with
// them). nullopt, having checked nothing, unless the options select the SIMD backend without an
// ROI.
std::optional<harris_kernel::simd::Job> harris_selection_job(const cv::Mat& src, cv::Mat& dst,
                                                             const HarrisOptions& options);

// A caller's expectation, from frame to frame, of how strong the weakest pick will be. With one, a
// CPU selection first lists only the candidates at least that strong (an absolute threshold, raised
// above min_strength); when max_features of them are picked, these are exactly the full selection's
// picks (the greedy picks, strongest first, never reached a weaker candidate, and every candidate
// at least that strong was listed), else it selects again from every candidate. Each call updates
// the hint from its own picks.
struct SelectionHint {
  double strength = 0;     // 0: no expectation (the first frame, or picks that never complete)
  bool completed = false;  // whether the last call's picks completed at its hint
};

// select_features() into `picks` (the same picks; its memory reused from call to call), first at
// `hint`'s strength when one is given (the same picks either way).
void select_features_into(const cv::Mat& response, const FeatureOptions& options,
                          std::vector<Feature>& picks, SelectionHint* hint = nullptr);

// harris_for_selection(frame, response, harris) then select_features_into(response, features,
// picks, hint): the same response bits and picks, with the SIMD backend's candidate pass fused into
// the Harris strips, each strip passing over its rows while they are still in the caches. Another
// backend, or an ROI for Harris, runs the two calls. harris_ms, when given: the milliseconds of
// Harris with the fused candidate pass (the finish, and a second pass where a hint fails, follow).
void harris_and_select_into(const cv::Mat& frame, const HarrisOptions& harris,
                            const FeatureOptions& features, cv::Mat& response,
                            std::vector<Feature>& picks, SelectionHint* hint = nullptr,
                            double* harris_ms = nullptr);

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
