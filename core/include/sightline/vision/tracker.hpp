// The Tracker (reference paper, II.C-D): features followed across frames, lost ones dropped with
// their status, new ones selected from the Harris response to top the set up.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/vision/harris.hpp"
#include "sightline/vision/selection.hpp"
#include "sightline/vision/track.hpp"

namespace sightline {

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
