// Correlation tracking (reference paper, II.D): the score surfaces of eq. 3 on any backend, and
// track(): the peak and its sub-pixel position (eqs. 4-6) with the paper's checks and beyond.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/backend.hpp"

namespace sightline {

struct CorrelationOptions {
  int template_size = 11;  // w: odd, 3..31
  int search_radius = 8;   // s: 1..32
  Backend backend = Backend::Auto;
};

// The score surfaces of a batch of features (all of a frame pair in one call; one OpenCL launch):
// the w x w window of prev around templates[i] scored at every offset within s of searches[i] in
// curr. surfaces becomes templates.size() rows of (2s+1)^2 CV_32FC1 scores, row-major by offset:
// element (dy + s) * (2s + 1) + (dx + s). Every window must lie inside its frame (an Error names
// the first feature that does not); track() turns such features into a status instead. Frames are
// CV_8UC1 of the same size; UMats stay on the device with the OpenCL backend.
void correlation_surfaces(cv::InputArray prev, cv::InputArray curr,
                          std::span<const cv::Point> templates, std::span<const cv::Point> searches,
                          cv::OutputArray surfaces, const CorrelationOptions& options = {});

// One feature's surface as a (2s+1) x (2s+1) CV_32FC1 matrix: element (dy + s, dx + s).
cv::Mat correlation_surface(const cv::Mat& prev, const cv::Mat& curr, cv::Point at,
                            cv::Point predicted, const CorrelationOptions& options = {});

// What became of a feature. Stable names (status_name) are shared with Python.
enum class TrackStatus : std::uint8_t {
  Tracked,       // found: every check passed
  OutOfImage,    // template or search area does not fit in its frame (near the border or outside)
  PeakOnBorder,  // best score on the edge of the search area: the true peak may lie beyond it
  LowScore,      // best score under min_score
  NotAMaximum,   // the fitted quadric is not negative definite (a saddle or a ridge)
  SubpixelJump,  // the sub-pixel peak lies more than a pixel from the integer peak
  BadFit,        // residual variance of the fit over max_residual
  InvalidInput,  // non-finite position or prediction
  Ambiguous,     // a second peak of the surface scores nearly as well as the best (max_ambiguity)
  Inconsistent,  // tracked back from curr to prev, the match does not return to where it started
};
std::string_view status_name(TrackStatus status) noexcept;

// How track() finds a match's position between pixels, starting from the integer peak of its
// surface: one piece of code after every backend's surfaces. The accuracy of each method on
// photographs (held by tests/python/test_tracking.py) and its cost are measured in bench/README.md
// ("Sub-pixel refinement and drift").
enum class SubpixelMethod {
  Biquadratic,  // the paper's: least-squares quadric over the 3x3 neighbourhood of the peak (eqs.
                // 4-6)
  // Beyond the paper: from the quadric's peak (the integer peak where the quadric is no maximum,
  // jumps or fits badly; then kept when the refined windows' zero-mean correlation is >= 0.95),
  // translation-only Lucas-Kanade of the whole template with Lanczos-3 interpolation of curr and
  // the windows' mean difference removed; the ambiguity test then compares refined scores with
  // refined scores. Identical bits on every backend, SIMD target and thread count.
  Refined,
};

struct TrackOptions {
  int template_size = 11;
  int search_radius = 8;
  double min_score = 0.8;      // on the pseudo-normalised correlation, in [0, 1]
  double max_residual = 1e-3;  // residual variance of the 3x3 quadric fit (score units squared)
  SubpixelMethod subpixel = SubpixelMethod::Refined;
  // Rejection of wrong correlations (beyond the paper, on by default; 0 turns a check off). Both
  // run after the paper's checks, in the shared code after the backend's surfaces (identical on
  // every backend), and only on features that passed them. Ambiguity: "second" is the best score
  // anywhere in the surface outside the 5 x 5 neighbourhood of the best (the main lobe); Ambiguous
  // when (1 - best) / (1 - second) > max_ambiguity (1 - score is the windows' squared difference
  // over their energy, so this is a ratio test on the SSDs). With Refined, where the integer scores
  // flag a rival, the rival is refined too and the refined scores decide: on smooth texture the
  // integer peak's misalignment alone made 2-9% of correct matches "ambiguous" (photographs).
  double max_ambiguity = 0.4;
  // Forward-backward consistency: the window at the new position (rounded) in curr is searched for
  // in prev around the rounded start (moved inwards where that search would not fit), with the same
  // peak search (Refined: the quadric's peak, or the integer peak where the quadric fails);
  // Inconsistent when the way back fails the paper's checks or lands more than max_forward_backward
  // pixels from the start. One more batched surface call (the way back is not refined: the
  // quadric's or the integer peak answers within the pixel asked). bench/README.md ("Figures
  // formerly in the headers") gives its cost and what share of wrong and correct tracks the two
  // checks catch and lose.
  double max_forward_backward = 1.0;
  Backend backend = Backend::Auto;
};

struct TrackResult {
  cv::Point2d point;  // the new position in curr (the old one when not tracked)
  TrackStatus status = TrackStatus::OutOfImage;
  float score = 0;      // best correlation score (0 when no surface was computed)
  double residual = 0;  // residual variance of the 3x3 fit
  bool ok() const noexcept { return status == TrackStatus::Tracked; }
};

// Tracks points of prev into curr. predicted (same length, or empty: the points themselves) centres
// each search. The template is the w x w window at the nearest pixel of each point; a feature's
// displacement is that window's, so sub-pixel positions carry over.
std::vector<TrackResult> track(const cv::Mat& prev, const cv::Mat& curr,
                               std::span<const cv::Point2d> points,
                               std::span<const cv::Point2d> predicted = {},
                               const TrackOptions& options = {});

}  // namespace sightline
