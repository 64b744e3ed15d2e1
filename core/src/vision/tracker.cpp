#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "fallback/correlation.hpp"
#include "fallback/harris.hpp"
#include "parallel.hpp"
#include "sightline/parameters.hpp"
#include "sightline/stopwatch.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"
#include "vision/correlation.hpp"
#include "vision/refine.hpp"
#include "vision/selection.hpp"
#include "vision/subpixel.hpp"
#include "vision/track.hpp"

namespace sightline {

namespace detail {

struct TrackerWorkspace {
  TrackWorkspace track;
  std::vector<cv::Point2d> points, predicted;
  cv::Mat response;  // the top-up's Harris response
  std::vector<Feature> candidates;
  SelectionHint selection_hint;  // how strong the top-up's weakest pick was: it changes the time,
                                 // not the picks
  // The top-up's grid of track positions: a linked list per cell (head per cell, next per point).
  std::vector<int> cell_head, cell_next;
  std::vector<cv::Point2d> cell_points;
  std::vector<char> key_verdict;  // per track, from its key-template match: a KeyVerdict
  std::vector<cv::Point2d>
      key_position;          // per track: where its key template put it (KeyVerdict::Corrected)
  std::vector<Track> spare;  // ended tracks, whose memory new tracks take over
  std::vector<cv::Mat> spare_windows, spare_keys;  // pixel buffers nobody else holds
};

TrackerScratch::TrackerScratch() = default;
TrackerScratch::TrackerScratch(const TrackerScratch&) {}
TrackerScratch::TrackerScratch(TrackerScratch&& other) noexcept
    : workspace_(std::move(other.workspace_)) {}
TrackerScratch& TrackerScratch::operator=(const TrackerScratch&) noexcept { return *this; }
TrackerScratch& TrackerScratch::operator=(TrackerScratch&& other) noexcept {
  workspace_ = std::move(other.workspace_);
  return *this;
}
TrackerScratch::~TrackerScratch() = default;
TrackerWorkspace& TrackerScratch::get() {
  if (!workspace_) workspace_ = std::make_unique<TrackerWorkspace>();
  return *workspace_;
}

}  // namespace detail

namespace {

// Whether m's pixels are its own and held by nothing else (a copy of a Track, a NumPy view), so
// that they may be overwritten in place.
bool sole_owner(const cv::Mat& m) noexcept {
  return m.u != nullptr && m.u->refcount == 1 && m.data == m.datastart;
}

// Makes m a side x side CV_8UC1 buffer that nothing else holds, to be overwritten: its own pixels
// when so, else a spare buffer, else new memory (old pixels stay with whoever else holds them).
void own_buffer(cv::Mat& m, int side, std::vector<cv::Mat>& spares) {
  const auto fits = [side](const cv::Mat& b) {
    return b.rows == side && b.cols == side && b.type() == CV_8UC1 && sole_owner(b);
  };
  if (fits(m)) return;
  m.release();
  while (!spares.empty()) {
    m = std::move(spares.back());
    spares.pop_back();
    if (fits(m)) return;
    m.release();
  }
  m.create(side, side, CV_8UC1);
}

// Empties m, keeping its buffer among the (at most `limit`) spares when nothing else holds it.
void spare_buffer(cv::Mat& m, std::vector<cv::Mat>& spares, std::size_t limit) {
  if (sole_owner(m) && spares.size() < limit)
    spares.push_back(std::exchange(m, cv::Mat()));
  else
    m.release();
}

// The key template's match may move a track by at most TrackerOptions::max_key_correction from the
// frame-to-frame match, and its zero-mean correlation after the refinement must reach kMinKeyZncc;
// otherwise the track is re-keyed in the new frame (its appearance changed, or the match slipped).
constexpr float kMinKeyZncc = 0.98f;
// The biquadratic method searches for the key template within this radius of the frame-to-frame
// match.
constexpr int kKeySearchRadius = 2;

// The track's position in `frame` by its key template, refined from `position` (the frame-to-frame
// match); false when the match fails the method's checks. Reads only the track and frame.
bool key_match(const Track& t, const cv::Mat& frame, const TrackOptions& o, cv::Point2d& position) {
  const int w = t.key_window.rows - 2, half = w / 2;
  const cv::Point key_pixel(cvRound(t.key_point.x), cvRound(t.key_point.y));
  const GrayView key{t.key_window.ptr<std::uint8_t>(),
                     static_cast<std::ptrdiff_t>(t.key_window.step), t.key_window.cols,
                     t.key_window.rows};
  const GrayView view = detail::gray_view(frame);
  if (o.subpixel == SubpixelMethod::Refined) {
    cv::Point2d d = position - t.key_point;
    const detail::Refinement r =
        detail::refine_translation({key.data, key.stride, w}, view, key_pixel, d);
    if (!r.ok || r.zncc < kMinKeyZncc) return false;
    position = t.key_point + d;
    return true;
  }
  const cv::Point search(cvRound(position.x), cvRound(position.y));
  if (!detail::search_fits(search, half, kKeySearchRadius, frame.size())) return false;
  const correlation_kernel::Params params{w, kKeySearchRadius};
  const correlation_kernel::Query query{half + 1, half + 1, search.x, search.y};
  float surface[(2 * kKeySearchRadius + 1) * (2 * kKeySearchRadius + 1)];
  correlation_kernel::surfaces_reference(key, view, {&query, 1}, params, surface);
  const detail::PeakResult peak = detail::find_peak(surface, kKeySearchRadius, o);
  if (peak.status != TrackStatus::Tracked) return false;
  position = t.key_point + cv::Point2d(search - key_pixel) + peak.offset;
  return true;
}

// What the key template made of a track tracked into this frame: no match was made (no key, or
// one from the last frame), a match corrected its position, or the match failed or disagreed with
// the frame-to-frame one and the key is dropped (refresh_windows re-keys the track in this frame).
enum KeyVerdict : char { kNoKeyMatch = 0, kCorrected = 1, kRekey = 2 };

// The key-template matches of the tracks, run from track_into's strips as their results become
// final.
struct KeyMatches {
  const std::vector<Track>& tracks;
  const std::vector<TrackResult>& results;
  const cv::Mat& frame;
  const TrackOptions& options;
  double max_correction;
  int frame_index;
  detail::TrackerWorkspace& ws;

  static void run(void* self, std::span<const std::size_t> features) {
    static_cast<KeyMatches*>(self)->match(features);
  }
  void match(std::span<const std::size_t> features) const {
    for (const std::size_t i : features) {
      const Track& t = tracks[i];
      if (!results[i].ok() || t.key_window.empty() || t.key_frame >= frame_index - 1) continue;
      const cv::Point2d tracked = results[i].point;
      cv::Point2d p = tracked;
      if (key_match(t, frame, options, p) && std::abs(p.x - tracked.x) <= max_correction &&
          std::abs(p.y - tracked.y) <= max_correction) {
        ws.key_verdict[i] = kCorrected;
        ws.key_position[i] = p;
      } else {
        ws.key_verdict[i] = kRekey;
      }
    }
  }
};

}  // namespace

Tracker::Tracker(TrackerOptions options) : options_(options) {
  // Every option is checked here, so that a bad one fails where the Tracker is made and names it
  // (track() and select_features() would find some only at the second frame).
  detail::check_track_options(options_.tracking, "Tracker");
  detail::check_feature_options(options_.features, "Tracker");
  if (options_.harris.block_size < harris_kernel::kMinBlockSize ||
      options_.harris.block_size > harris_kernel::kMaxBlockSize ||
      options_.harris.block_size % 2 == 0)
    throw Error("Tracker: block_size must be odd and in 3..15, got " +
                std::to_string(options_.harris.block_size));
  if (options_.target_count < 0)
    throw Error("Tracker: target_count must be >= 0, got " + std::to_string(options_.target_count));
  check_parameter(tracking_parameter("max_key_correction"), options_.max_key_correction, "Tracker");
  if (options_.max_history < 1)
    throw Error("Tracker: max_history must be >= 1, got " + std::to_string(options_.max_history));
  // |R| <= 1 + 4 |k| (the scale divides out the window sums), so below 1e30 the response the
  // selection needs is finite; harris() itself takes any finite k and rounds to +-inf.
  if (!std::isfinite(options_.harris.k))
    throw Error("Tracker: k must be finite, got " + std::to_string(options_.harris.k));
  if (!(std::abs(options_.harris.k) <= 1e30))
    throw Error("Tracker: k (the Harris constant) must be within +-1e30, got " +
                std::to_string(options_.harris.k));
  // Room for the whole track set (up to a bound): cv::Mat's move may throw, so a vector of Tracks
  // that grows copies them, and every history copied that way (capacity = size) would allocate
  // again as it grows back.
  const std::size_t room = static_cast<std::size_t>(std::min(options_.target_count, 4096));
  tracks_.reserve(room);
  lost_.reserve(room);
  // Memory for as many ended tracks as live ones: tracks that end stay readable in lost() until the
  // next update, so however many end in one update, new tracks have memory to take over.
  detail::TrackerWorkspace& ws = scratch_.get();
  const int w = options_.tracking.template_size;
  ws.spare.reserve(spare_limit());
  ws.spare_windows.reserve(spare_limit());
  ws.spare_keys.reserve(spare_limit());
  for (std::size_t i = 0; i < 2 * room; ++i) {
    Track t;
    t.history.reserve(history_room());
    ws.spare.push_back(std::move(t));
    ws.spare_windows.emplace_back(w, w, CV_8UC1);
    ws.spare_keys.emplace_back(w + 2, w + 2, CV_8UC1);
  }
}

std::size_t Tracker::spare_limit() const noexcept {
  return 2 * static_cast<std::size_t>(std::min(options_.target_count, 4096)) + 16;
}

std::size_t Tracker::history_room() const noexcept {
  // The whole history (beyond 1024 positions it grows as it goes).
  return static_cast<std::size_t>(std::min(options_.max_history, 1023)) + 1;
}

void Tracker::reset() {
  previous_.release();
  next_.release();
  tracks_.clear();
  lost_.clear();
  frame_index_ = -1;
}

cv::Mat& Tracker::next_frame() {
  if (!previous_.empty()) next_.create(previous_.size(), CV_8UC1);
  return next_;
}

// A track to fill in: an ended one's memory (history, window buffer) when there is one.
Track Tracker::new_track() {
  detail::TrackerWorkspace& ws = scratch_.get();
  Track t;
  if (!ws.spare.empty()) {
    t = std::move(ws.spare.back());
    ws.spare.pop_back();
  }
  t.history.clear();
  t.history.reserve(history_room());  // a recycled track has it already
  spare_buffer(t.key_window, ws.spare_keys, spare_limit());
  t.key_point = {};
  t.key_frame = 0;
  t.age = 0;
  t.score = 0;
  t.id = next_id_++;
  t.first_frame = frame_index_;
  return t;
}

// Keeps an ended track's memory for new_track (a bounded number of them).
void Tracker::retire(Track&& track) {
  detail::TrackerWorkspace& ws = scratch_.get();
  if (ws.spare.size() < spare_limit()) ws.spare.push_back(std::move(track));
}

const std::vector<Track>& Tracker::update(const cv::Mat& frame,
                                          const std::optional<cv::Matx33d>& homography) {
  std::vector<cv::Point2d>& predicted = scratch_.get().predicted;
  predicted.clear();
  if (homography) {
    const cv::Matx33d& h = *homography;
    for (int i = 0; i < 9; ++i)
      if (!std::isfinite(h.val[i]))
        throw Error("Tracker.update: homography has a non-finite element");
    for (const Track& t : tracks_) {
      const cv::Vec3d p = h * cv::Vec3d(t.position().x, t.position().y, 1.0);
      // A point mapped to or behind infinity cannot be predicted: keep it where it was (the
      // tracker then reports whatever the search finds there).
      predicted.push_back(p[2] > 1e-12 ? cv::Point2d(p[0] / p[2], p[1] / p[2]) : t.position());
    }
  }
  return advance(frame, predicted);
}

const std::vector<Track>& Tracker::update(const cv::Mat& frame,
                                          std::span<const cv::Point2d> predicted) {
  if (predicted.size() != tracks_.size()) {
    throw Error("Tracker.update: predicted has " + std::to_string(predicted.size()) +
                " positions for " + std::to_string(tracks_.size()) + " tracks");
  }
  return advance(frame, predicted);
}

const std::vector<Track>& Tracker::advance(const cv::Mat& frame,
                                           std::span<const cv::Point2d> predicted) {
  if (frame.empty()) throw Error("Tracker.update: frame is empty");
  if (frame.type() != CV_8UC1)
    throw Error("Tracker.update: frame must be CV_8UC1, got " + cv::typeToString(frame.type()));
  if (!previous_.empty() && frame.size() != previous_.size()) {
    throw Error("Tracker.update: frame is " + std::to_string(frame.cols) + "x" +
                std::to_string(frame.rows) + ", the earlier frames " +
                std::to_string(previous_.cols) + "x" + std::to_string(previous_.rows));
  }
  detail::TrackerWorkspace& ws = scratch_.get();
  // The tracks that ended in the last update are no longer reported: new tracks take their memory.
  for (LostTrack& l : lost_) retire(std::move(l.track));
  lost_.clear();
  ++frame_index_;
  timings_ = {};
  const Stopwatch watch;
  if (!previous_.empty() && !tracks_.empty()) {
    ws.points.clear();
    for (const Track& t : tracks_) ws.points.push_back(t.position());
    // Each tracked track is matched again from its key template where its result is final, in the
    // same strips: a match that fails or disagrees with the frame-to-frame one drops the key.
    ws.key_verdict.assign(tracks_.size(), kNoKeyMatch);
    ws.key_position.resize(tracks_.size());
    KeyMatches key_matches{tracks_,
                           ws.track.results,
                           frame,
                           options_.tracking,
                           options_.max_key_correction,
                           frame_index_,
                           ws};
    ws.track.results_ready = {&KeyMatches::run, &key_matches};
    try {
      detail::track_into(previous_, frame, ws.points, predicted, options_.tracking, ws.track);
    } catch (...) {
      ws.track.results_ready = {};
      throw;
    }
    ws.track.results_ready = {};
    const std::vector<TrackResult>& results = ws.track.results;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
      Track& t = tracks_[i];
      if (!results[i].ok()) {
        lost_.push_back({std::move(t), results[i].status});
        continue;
      }
      t.history.push_back(ws.key_verdict[i] == kCorrected ? ws.key_position[i] : results[i].point);
      // A dropped key (refresh_windows re-keys the track): copies of the track keep the old pixels.
      if (ws.key_verdict[i] == kRekey) spare_buffer(t.key_window, ws.spare_keys, spare_limit());
      if (static_cast<int>(t.history.size()) > options_.max_history) {
        t.history.erase(t.history.begin());
        ++t.first_frame;
      }
      ++t.age;
      t.score = results[i].score;
      if (kept != i) tracks_[kept] = std::move(t);
      ++kept;
    }
    tracks_.resize(kept);
  }
  timings_.track_ms = watch.ms();
  if (static_cast<int>(tracks_.size()) < options_.target_count) top_up(frame);
  if (!next_.empty() && frame.data == next_.data && frame.size() == next_.size() &&
      frame.step == next_.step) {
    std::swap(previous_,
              next_);  // written into next_frame(): kept without a copy (`frame` is next_ now)
  } else {
    frame.copyTo(previous_);  // into the same memory every frame (previous_ is never shared)
  }
  refresh_windows(previous_);
  return tracks_;
}

void Tracker::drop(std::span<const int> ids) {
  if (ids.empty()) return;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (std::find(ids.begin(), ids.end(), tracks_[i].id) != ids.end()) {
      retire(std::move(tracks_[i]));
    } else {
      if (kept != i) tracks_[kept] = std::move(tracks_[i]);
      ++kept;
    }
  }
  tracks_.resize(kept);
}

void Tracker::top_up(const cv::Mat& frame) {
  HarrisOptions h = options_.harris;
  h.backend = options_.tracking.backend;
  FeatureOptions f = options_.features;
  const int wanted = options_.target_count - static_cast<int>(tracks_.size());
  // Ask for more than needed: some candidates fall beside existing tracks and are skipped.
  f.max_features = wanted + static_cast<int>(tracks_.size());
  detail::TrackerWorkspace& ws = scratch_.get();
  Stopwatch watch;
  f.backend =
      options_.tracking.backend;  // the candidate pass runs where tracking does, like harris
  // Harris's time includes the candidate pass where it is fused into the Harris strips (SIMD).
  detail::harris_and_select_into(frame, h, f, ws.response, ws.candidates, &ws.selection_hint,
                                 &timings_.harris_ms);
  timings_.select_ms = watch.lap() - timings_.harris_ms;
  const std::vector<Feature>& candidates = ws.candidates;
  // The tracks' positions in cells at least min_distance wide (and at most the frame's side): a
  // candidate can only be beside tracks in the 3 x 3 cells around its own, so the top-up is linear
  // in candidates plus tracks (a scan of every track per candidate was quadratic).
  const long long side = std::max(frame.cols, frame.rows);
  const int cell = static_cast<int>(std::min<long long>(std::max(f.min_distance, 1), side));
  const int grid_w = frame.cols / cell + 1, grid_h = frame.rows / cell + 1;
  const auto cell_of = [&](double v, int n) {
    return static_cast<int>(std::clamp(std::floor(v / cell), 0.0, static_cast<double>(n - 1)));
  };
  ws.cell_head.assign(static_cast<std::size_t>(grid_w) * grid_h, -1);
  ws.cell_next.clear();
  ws.cell_points.clear();
  const auto insert = [&](cv::Point2d p) {
    int& head = ws.cell_head[static_cast<std::size_t>(cell_of(p.y, grid_h)) * grid_w +
                             cell_of(p.x, grid_w)];
    ws.cell_next.push_back(head);
    head = static_cast<int>(ws.cell_points.size());
    ws.cell_points.push_back(p);
  };
  for (const Track& t : tracks_) insert(t.position());
  const auto beside = [&](const Feature& c) {
    const int gx = cell_of(c.x, grid_w), gy = cell_of(c.y, grid_h);
    for (int y = std::max(0, gy - 1); y <= std::min(grid_h - 1, gy + 1); ++y)
      for (int x = std::max(0, gx - 1); x <= std::min(grid_w - 1, gx + 1); ++x)
        for (int i = ws.cell_head[static_cast<std::size_t>(y) * grid_w + x]; i >= 0;
             i = ws.cell_next[static_cast<std::size_t>(i)]) {
          const cv::Point2d& p = ws.cell_points[static_cast<std::size_t>(i)];
          if (std::max(std::abs(p.x - c.x), std::abs(p.y - c.y)) <= f.min_distance) return true;
        }
    return false;
  };
  int added = 0;
  for (const Feature& c : candidates) {
    if (added == wanted) break;
    if (beside(c)) continue;
    Track t = new_track();
    t.history.emplace_back(c.x, c.y);
    insert(t.position());
    tracks_.push_back(std::move(t));
    ++added;
  }
  timings_.select_ms += watch.ms();
}

void Tracker::refresh_windows(const cv::Mat& frame) {
  const int w = options_.tracking.template_size, half = w / 2;
  detail::TrackerWorkspace& ws = scratch_.get();
  for (Track& t : tracks_) {
    if (t.key_window.empty()) {
      detail::PatchStorage storage;
      const cv::Point c(cvRound(t.position().x), cvRound(t.position().y));
      if (detail::template_fits(c, half, frame.size())) {
        const detail::TemplatePatch patch =
            detail::template_patch(detail::gray_view(frame), c, w, storage);
        own_buffer(t.key_window, w + 2, ws.spare_keys);
        cv::Mat(w + 2, w + 2, CV_8UC1, const_cast<std::uint8_t*>(patch.data), patch.stride)
            .copyTo(t.key_window);
        t.key_point = t.position();
        t.key_frame = frame_index_;
      }
    }
    const cv::Point c(cvRound(t.position().x), cvRound(t.position().y));
    const cv::Rect r(c.x - half, c.y - half, w, w);
    if ((r & cv::Rect(0, 0, frame.cols, frame.rows)) == r) {
      own_buffer(t.window, w, ws.spare_windows);
      frame(r).copyTo(t.window);
    } else {
      spare_buffer(t.window, ws.spare_windows,
                   spare_limit());  // the next update reports it out of the image
    }
  }
}

}  // namespace sightline
