// Correlation tracking (reference paper, II.D): the score surfaces of eq. 3 on any backend, the
// peak and its sub-pixel position (eqs. 4-6) with the paper's checks, and a Tracker across frames.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/backend.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"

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

// One feature followed across frames.
struct Track {
  int id = 0;                        // unique within a Tracker, increasing
  std::vector<cv::Point2d> history;  // positions, oldest first (at most max_history of them)
  int first_frame = 0;               // the Tracker's index of the frame history.front() was seen in
  cv::Mat window;                    // the w x w window (CV_8UC1) searched for in the next frame
  // The key template (drift correction): the frame-to-frame match is corrected by matching the
  // template of the frame the track was keyed in against the new frame, so that the sub-pixel
  // error of each frame does not add up; the key is renewed when that match fails or disagrees.
  cv::Mat key_window;     // (w+2) x (w+2) pixels around the key pixel (the ring: its gradient)
  cv::Point2d key_point;  // the track's position in the key frame (key pixel: its rounding)
  int key_frame = 0;      // the Tracker's index of the key frame
  int age = 0;            // frames it has been tracked through (0 when just found)
  float score = 0;        // correlation score of the last match (0 when just found)
  cv::Point2d position() const { return history.back(); }
  // history[i] was seen in frame first_frame + i (the history has no gaps); the last one in:
  int last_frame() const { return first_frame + static_cast<int>(history.size()) - 1; }
};

// A track that ended in the last update, and why.
struct LostTrack {
  Track track;
  TrackStatus status;
};

struct TrackerOptions {
  TrackOptions tracking;    // template size, search radius, checks, sub-pixel method, backend
  HarrisOptions harris;     // the response new features are selected from
  FeatureOptions features;  // selection of new features (max_features is ignored)
  int target_count = 150;   // top up with new features when fewer tracks remain
  int max_history = 64;     // positions kept per track (>= 1)
  // Pixels (either axis) the key template's match may move a track from the frame-to-frame match;
  // beyond it the track is re-keyed in the new frame (its appearance changed, or the match
  // slipped).
  double max_key_correction = 0.5;
};

// Wall-clock milliseconds the last update spent in each stage (for reports; results never depend on
// it). On the SIMD backend selection's candidate pass runs inside the Harris strips, and counts in
// harris_ms; select_ms is then the rest of the top-up (the picks, and a second pass where the hint
// fails).
struct TrackerTimings {
  double harris_ms = 0, select_ms = 0, track_ms = 0;
};

namespace detail {
struct TrackerWorkspace;
// The buffers a Tracker reuses from frame to frame. They hold no state: a copy of a Tracker starts
// with empty ones of its own (which fill, allocating, over its first updates).
class TrackerScratch {
 public:
  TrackerScratch();
  TrackerScratch(const TrackerScratch&);
  TrackerScratch(TrackerScratch&&) noexcept;
  TrackerScratch& operator=(const TrackerScratch&) noexcept;
  TrackerScratch& operator=(TrackerScratch&&) noexcept;
  ~TrackerScratch();
  TrackerWorkspace& get();  // made on first use

 private:
  std::unique_ptr<TrackerWorkspace> workspace_;
};
}  // namespace detail

// Follows features frame to frame: tracks the live set, drops lost ones with their status, and tops
// the set up with new features away from existing tracks when it falls under the target count.
// Each tracked position is then corrected by the track's key template (Track::key_window): matched
// against the new frame from the frame-to-frame position (Refined: Lucas-Kanade, taken when the
// windows' zero-mean correlation is >= 0.98; Biquadratic: the reference correlation within radius 2
// and the paper's fit) and taken when within 0.5 px of it; otherwise the track is re-keyed in the
// new frame. A track's error is thus that of one match between its key frame and the current frame,
// however many frames lie between, instead of the sum of every frame-to-frame match's error
// (bench/README.md, "Sub-pixel refinement and drift", measures both).
//
// Frame after frame on a CPU backend, an update allocates no memory once the track set and the
// buffers have grown to the scene's needs (lost tracks' memory serves new ones; bench/README.md
// counts it). It copies the frame once, into a buffer of its own; a frame written into
// next_frame() is taken without that copy.
class Tracker {
 public:
  explicit Tracker(TrackerOptions options = {});

  // The next frame (CV_8UC1, the size of the first). The prediction of each live track's position
  // is its position mapped by `homography` (previous-frame pixels to this frame's, e.g. the
  // rotation-only K R K^-1 while the vehicle banks), or its position when none is given.
  const std::vector<Track>& update(const cv::Mat& frame,
                                   const std::optional<cv::Matx33d>& homography = std::nullopt);
  // The same with an explicit prediction per live track, in the order of tracks().
  const std::vector<Track>& update(const cv::Mat& frame, std::span<const cv::Point2d> predicted);

  // Ends the tracks with these ids (e.g. ones a later stage found inconsistent); unknown ids are
  // ignored.
  void drop(std::span<const int> ids);

  const std::vector<Track>& tracks() const noexcept { return tracks_; }
  const std::vector<LostTrack>& lost() const noexcept { return lost_; }  // in the last update
  const TrackerOptions& options() const noexcept { return options_; }
  // The index of the last frame given to update(), counted from 0 (-1 before the first).
  int frame_index() const noexcept { return frame_index_; }
  const TrackerTimings& timings() const noexcept { return timings_; }
  void reset();

  // A buffer the size and type of the frames so far (empty before the first), which the Tracker
  // does not read: write the next frame into it (cv::cvtColor(bgr, tracker.next_frame(),
  // cv::COLOR_BGR2GRAY)) and pass it to update(), which then keeps it as the previous frame without
  // copying it. Valid until that update; a frame passed in any other way is copied.
  cv::Mat& next_frame();

 private:
  const std::vector<Track>& advance(const cv::Mat& frame, std::span<const cv::Point2d> predicted);
  void top_up(const cv::Mat& frame);
  void refresh_windows(const cv::Mat& frame);
  Track new_track();
  void retire(Track&& track);
  std::size_t history_room() const noexcept;
  std::size_t spare_limit() const noexcept;

  TrackerOptions options_;
  cv::Mat previous_, next_;  // next_: next_frame()'s buffer (the frame before previous_, once)
  std::vector<Track> tracks_;
  std::vector<LostTrack> lost_;
  int next_id_ = 0;
  int frame_index_ = -1;
  TrackerTimings timings_;
  detail::TrackerScratch scratch_;
};

}  // namespace sightline
