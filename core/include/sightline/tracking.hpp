// Correlation tracking (reference paper, II.D): the score surfaces of eq. 3 on any backend, the peak
// and its sub-pixel position (eqs. 4-6) with the paper's checks, and a Tracker across frames.
#pragma once

#include <cstdint>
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
// element (dy + s) * (2s + 1) + (dx + s). Every window must lie inside its frame (an Error names the
// first feature that does not); track() turns such features into a status instead. Frames are
// CV_8UC1 of the same size; UMats stay on the device with the OpenCL backend.
void correlation_surfaces(cv::InputArray prev, cv::InputArray curr, std::span<const cv::Point> templates,
                          std::span<const cv::Point> searches, cv::OutputArray surfaces,
                          const CorrelationOptions& options = {});

// One feature's surface as a (2s+1) x (2s+1) CV_32FC1 matrix: element (dy + s, dx + s).
cv::Mat correlation_surface(const cv::Mat& prev, const cv::Mat& curr, cv::Point at, cv::Point predicted,
                            const CorrelationOptions& options = {});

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
};
std::string_view status_name(TrackStatus status) noexcept;

enum class SubpixelMethod {
  Biquadratic,  // the paper's: least-squares quadric over the 3x3 neighbourhood of the peak (eqs. 4-6)
  Refined,      // the quadric's peak, then translation-only Lucas-Kanade on the template (beyond the paper)
};

struct TrackOptions {
  int template_size = 11;
  int search_radius = 8;
  double min_score = 0.8;      // on the pseudo-normalised correlation, in [0, 1]
  double max_residual = 1e-3;  // residual variance of the 3x3 quadric fit (score units squared)
  SubpixelMethod subpixel = SubpixelMethod::Refined;
  Backend backend = Backend::Auto;
};

struct TrackResult {
  cv::Point2d point;       // the new position in curr (the old one when not tracked)
  TrackStatus status = TrackStatus::OutOfImage;
  float score = 0;         // best correlation score (0 when no surface was computed)
  double residual = 0;     // residual variance of the 3x3 fit
  bool ok() const noexcept { return status == TrackStatus::Tracked; }
};

// Tracks points of prev into curr. predicted (same length, or empty: the points themselves) centres
// each search. The template is the w x w window at the nearest pixel of each point; a feature's
// displacement is that window's, so sub-pixel positions carry over.
std::vector<TrackResult> track(const cv::Mat& prev, const cv::Mat& curr, std::span<const cv::Point2d> points,
                               std::span<const cv::Point2d> predicted = {}, const TrackOptions& options = {});

}  // namespace sightline
