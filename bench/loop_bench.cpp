// The vision front end of the closed loop, alone: Harris, selection, tracking, localisation and
// clustering into cylinders, on frames the simulator rendered of the default scenario (the paper's
// 80 m building approached head on), beside the same front end built from OpenCV calls, in the same
// run. One benchmark iteration is the whole sequence from a fresh state; `fps` is frames per
// second.
//
// The OpenCV-built front ends find corners with goodFeaturesToTrack (Harris detector, the same
// count, spacing and margin as the Tracker) and follow them either with calcOpticalFlowPyrLK (11 x
// 11, 3 levels, 30 iterations, eps 0.01, seeded with the same rotation-homography prediction) or
// with matchTemplate (the paper's correlation: TM_CCORR_NORMED over the same search area, minimum
// score 0.8, a parabola through the peak for the sub-pixel position). OpenCV has no triangulation
// over a track's history nor clustering, so both front ends hand their tracks to the same
// FeatureLocalizer, cluster() and bounding_cylinders(): the difference between the rows is
// detection and tracking.
//
// Before timing, each case checks that it localised features on the building and found its
// cylinder; the counters report how many features were located and how many cylinders the last
// frame held, so the rows are seen to do comparable work.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "allocation_counter.hpp"
#include "sightline/backend.hpp"
#include "sightline/geometry.hpp"
#include "sightline/pipeline.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/sim/scenario.hpp"
#include "sightline/terrain.hpp"
#include "sightline/tracking.hpp"

namespace {

using namespace sightline;

// 5 s of the default approach: from 80 m to 15 m before the west face, at the scenario's 13 m/s,
// 40 m and 30 fps, with the gentle yaw and roll weave of a vehicle holding its course in light
// turbulence (so the rotation-homography prediction matters). This is the stretch where the face
// fills the view and both front ends keep their full 150 tracks; farther out, the building's
// silhouette corners hold the frame's strongest responses and the relative threshold
// (min_relative_strength 0.01, goodFeaturesToTrack's qualityLevel) leaves only a few texture
// corners to either detector, so the rows would compare different amounts of work.
struct Sequence {
  sim::Scenario scenario;
  Terrain terrain;
  std::vector<cv::Mat> frames;
  std::vector<Pose> poses;
};

const Sequence& sequence() {
  static const Sequence seq = [] {
    sim::Scenario scenario = sim::default_scenario();
    Terrain terrain = sim::make_terrain(scenario);
    Sequence s{std::move(scenario), std::move(terrain), {}, {}};
    const sim::Renderer renderer(s.scenario);
    const double rate = s.scenario.camera.frame_rate, speed = s.scenario.vehicle.airspeed;
    const int count = static_cast<int>(std::lround(5.0 * rate));
    constexpr double kDegree = std::numbers::pi / 180;
    for (int i = 0; i < count; ++i) {
      const double t = i / rate;
      Pose pose;
      pose.position =
          Eigen::Vector3d(0.0, -40.0 - 80.0 + speed * t, -s.scenario.vehicle.start.altitude);
      pose.yaw = std::numbers::pi / 2 + kDegree * std::sin(2 * std::numbers::pi * t / 3.0);
      pose.roll = 2.0 * kDegree * std::sin(2 * std::numbers::pi * t / 2.2);
      s.poses.push_back(pose);
      s.frames.push_back(renderer.render(pose, static_cast<std::uint64_t>(i)).image);
    }
    return s;
  }();
  return seq;
}

struct FrontEndResult {
  double tracks = 0;      // live tracks per frame, on average
  int located = 0;        // localisations over the sequence
  int map_points = 0;     // in the map after the last frame
  int cylinders = 0;      // after the last frame
  double mapping_ms = 0;  // per frame in localisation, clustering and cylinders
};

// What both kinds of front end report about the mapping they feed (the Mapper of
// sightline/pipeline.hpp).
void count_mapping(const MapUpdate& map, std::size_t tracks, std::size_t frames,
                   FrontEndResult& r) {
  r.tracks += static_cast<double>(tracks) / static_cast<double>(frames);
  r.located += static_cast<int>(map.located.size());
  r.map_points = static_cast<int>(map.points.size());
  r.cylinders = static_cast<int>(map.cylinders.size());
  r.mapping_ms += (map.locate_ms + map.cluster_ms) / static_cast<double>(frames);
  benchmark::DoNotOptimize(map.cylinders.data());
}

std::optional<cv::Matx33d> prediction(const Sequence& s, int frame) {
  if (frame == 0) return std::nullopt;
  return rotation_homography(s.scenario.camera.camera, s.poses[frame - 1], s.poses[frame],
                             s.scenario.camera.gimbal);
}

// Sightline: the FramePipeline without waypoints (Tracker: Harris, selection, correlation search
// with its checks; then the Mapper), fed the poses the frames were rendered from.
struct SightlineTimes {
  double harris_ms = 0, select_ms = 0, track_ms = 0;
  double allocations =
      0;  // per frame in the whole pipeline's calls, after the first second (steady state)
};

// Frames before this one are the warm-up: the tracker fills its set and its workspaces grow.
int steady_from(const Sequence& s) { return static_cast<int>(s.frames.size()) / 5; }

PipelineConfig pipeline_config(const Sequence& s, Backend backend) {
  PipelineConfig c;
  c.camera = s.scenario.camera.camera;
  c.gimbal = s.scenario.camera.gimbal;
  c.spec = s.scenario.pipeline;
  c.backend = backend;
  return c;
}

FrontEndResult run_sightline(const Sequence& s, Backend backend, SightlineTimes* times = nullptr) {
  FramePipeline pipeline(pipeline_config(s, backend), &s.terrain);
  FrontEndResult r;
  const double rate = s.scenario.camera.frame_rate;
  for (int frame = 0; frame < static_cast<int>(s.frames.size()); ++frame) {
    const double time = frame / rate;
    if (times && frame >= steady_from(s)) {
      const bench::AllocationScope allocations;
      pipeline.process(s.frames[frame], time, s.poses[frame]);
      times->allocations += static_cast<double>(allocations.count());
    } else {
      pipeline.process(s.frames[frame], time, s.poses[frame]);
    }
    const FrameResult& result = pipeline.last();
    count_mapping(result.map, result.tracks.size() + result.map.rejected.size(), s.frames.size(),
                  r);
    if (times) {
      times->harris_ms += result.times.harris;
      times->select_ms += result.times.select;
      times->track_ms += result.times.track;
    }
  }
  return r;
}

// The OpenCV-built front end. Tracks are kept as sightline::Track (id, history, first frame) so the
// shared mapping can read them; a feature is dropped when it comes within the Tracker's margin of
// the edge, as the Tracker's are.
enum class OpenCvTracking { PyrLK, MatchTemplate };

class OpenCvFrontEnd {
 public:
  OpenCvFrontEnd(const Sequence& s, OpenCvTracking method)
      : seq_(s), method_(method), options_(s.scenario.pipeline.tracker) {}

  FrontEndResult run(double* allocations_per_frame = nullptr) {
    const sim::Scenario& scenario = seq_.scenario;
    Mapper mapper(scenario.camera.camera, scenario.camera.gimbal, scenario.pipeline, &seq_.terrain);
    FrontEndResult result;
    double allocations = 0;
    for (int frame = 0; frame < static_cast<int>(seq_.frames.size()); ++frame) {
      const cv::Mat& image = seq_.frames[frame];
      {
        const bench::AllocationScope counting;
        if (frame > 0) advance(image, frame);
        top_up(image, frame);
        if (frame >= steady_from(seq_)) allocations += static_cast<double>(counting.count());
      }
      const MapUpdate& map =
          mapper.update(frame, frame / scenario.camera.frame_rate, seq_.poses[frame], tracks_);
      count_mapping(map, tracks_.size(), seq_.frames.size(), result);
      std::erase_if(tracks_, [&](const Track& t) {
        return std::ranges::find(map.rejected, t.id) != map.rejected.end();
      });
      previous_ = image;
    }
    if (allocations_per_frame)
      *allocations_per_frame =
          allocations / (static_cast<double>(seq_.frames.size()) - steady_from(seq_));
    return result;
  }

 private:
  bool inside(cv::Point2d p) const {
    const int m = options_.features.margin;
    const cv::Size size = seq_.frames.front().size();
    return p.x >= m && p.y >= m && p.x <= size.width - 1 - m && p.y <= size.height - 1 - m;
  }

  void advance(const cv::Mat& image, int frame) {
    points_.clear();
    predicted_.clear();
    for (const Track& t : tracks_) points_.emplace_back(t.position());
    if (const auto h = prediction(seq_, frame); h && !points_.empty())
      cv::perspectiveTransform(points_, predicted_, cv::Matx33f(*h));
    else
      predicted_ = points_;
    std::vector<bool> ok(tracks_.size(), false);
    if (method_ == OpenCvTracking::PyrLK) {
      if (!points_.empty()) {
        next_ = predicted_;
        cv::calcOpticalFlowPyrLK(
            previous_, image, points_, next_, status_, error_, cv::Size(11, 11), 3,
            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01),
            cv::OPTFLOW_USE_INITIAL_FLOW);
        for (std::size_t i = 0; i < tracks_.size(); ++i) ok[i] = status_[i] != 0;
      }
    } else {
      next_.assign(points_.size(), {});
      for (std::size_t i = 0; i < tracks_.size(); ++i)
        ok[i] = match(image, points_[i], predicted_[i], next_[i]);
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
      const cv::Point2d p(next_[i]);
      if (!ok[i] || !inside(p)) continue;
      if (kept != i) tracks_[kept] = std::move(tracks_[i]);
      Track& t = tracks_[kept++];
      t.history.push_back(p);
      if (static_cast<int>(t.history.size()) > options_.max_history) {
        t.history.erase(t.history.begin());
        ++t.first_frame;
      }
    }
    tracks_.resize(kept);
  }

  // The paper's correlation through OpenCV: the template at the nearest pixel of `from` in the
  // previous frame, searched for within the search radius of `predicted`.
  bool match(const cv::Mat& image, cv::Point2f from, cv::Point2f predicted, cv::Point2f& to) const {
    const int w = options_.tracking.template_size, r = options_.tracking.search_radius, h = w / 2;
    const cv::Point f(cvRound(from.x), cvRound(from.y)),
        c(cvRound(predicted.x), cvRound(predicted.y));
    const cv::Rect templ(f.x - h, f.y - h, w, w),
        area(c.x - h - r, c.y - h - r, w + 2 * r, w + 2 * r);
    const cv::Rect frame(0, 0, image.cols, image.rows);
    if ((templ & frame) != templ || (area & frame) != area) return false;
    cv::Mat scores;
    cv::matchTemplate(image(area), previous_(templ), scores, cv::TM_CCORR_NORMED);
    double best = 0;
    cv::Point peak;
    cv::minMaxLoc(scores, nullptr, &best, nullptr, &peak);
    if (best < options_.tracking.min_score || peak.x == 0 || peak.y == 0 ||
        peak.x == scores.cols - 1 || peak.y == scores.rows - 1)
      return false;
    const auto vertex = [](float a, float b, float c) {
      const float d = a - 2 * b + c;
      return d < 0 ? 0.5f * (a - c) / d : 0.0f;
    };
    const float dx = vertex(scores.at<float>(peak.y, peak.x - 1), scores.at<float>(peak.y, peak.x),
                            scores.at<float>(peak.y, peak.x + 1));
    const float dy = vertex(scores.at<float>(peak.y - 1, peak.x), scores.at<float>(peak.y, peak.x),
                            scores.at<float>(peak.y + 1, peak.x));
    const cv::Point2f offset(from.x - static_cast<float>(f.x), from.y - static_cast<float>(f.y));
    to = cv::Point2f(static_cast<float>(c.x - r + peak.x) + dx,
                     static_cast<float>(c.y - r + peak.y) + dy) +
         offset;
    return true;
  }

  void top_up(const cv::Mat& image, int frame) {
    const int target = options_.target_count;
    if (static_cast<int>(tracks_.size()) >= target) return;
    const FeatureOptions& f = options_.features;
    mask_.create(image.size(), CV_8UC1);
    mask_.setTo(0);
    mask_(cv::Rect(f.margin, f.margin, image.cols - 2 * f.margin, image.rows - 2 * f.margin))
        .setTo(255);
    for (const Track& t : tracks_) {
      const cv::Point p(cvRound(t.position().x), cvRound(t.position().y));
      cv::rectangle(mask_, p - cv::Point(f.min_distance, f.min_distance),
                    p + cv::Point(f.min_distance, f.min_distance), 0, cv::FILLED);
    }
    cv::goodFeaturesToTrack(image, corners_, target - static_cast<int>(tracks_.size()),
                            f.min_relative_strength, f.min_distance, mask_,
                            options_.harris.block_size, true, options_.harris.k);
    for (const cv::Point2f& p : corners_) {
      Track t;
      t.id = next_id_++;
      t.first_frame = frame;
      t.history.emplace_back(p);
      tracks_.push_back(std::move(t));
    }
  }

  const Sequence& seq_;
  OpenCvTracking method_;
  TrackerOptions options_;
  std::vector<Track> tracks_;
  cv::Mat previous_, mask_;
  std::vector<cv::Point2f> points_, predicted_, next_, corners_;
  std::vector<unsigned char> status_;
  std::vector<float> error_;
  int next_id_ = 0;
};

void report(benchmark::State& state, const FrontEndResult& r, std::size_t frames) {
  state.counters["fps"] = benchmark::Counter(static_cast<double>(frames),
                                             benchmark::Counter::kIsIterationInvariantRate);
  state.counters["tracks"] = r.tracks;
  state.counters["mapping_ms"] = r.mapping_ms;
  state.counters["located"] = r.located;
  state.counters["map"] = r.map_points;
  state.counters["cylinders"] = r.cylinders;
}

bool plausible(const FrontEndResult& r) { return r.located > 100 && r.map_points >= 5; }

void BM_sightline(benchmark::State& state, Backend backend, int threads) {
  set_num_threads(threads);
  cv::setNumThreads(threads);
  const Sequence& s = sequence();
  SightlineTimes times;
  FrontEndResult r = run_sightline(s, backend, &times);
  if (!plausible(r)) {
    report(state, r, s.frames.size());
    state.SkipWithError("the front end did not map the building");
  }
  for (auto _ : state) r = run_sightline(s, backend);
  const double n = static_cast<double>(s.frames.size());
  state.counters["harris_ms"] = times.harris_ms / n;
  state.counters["select_ms"] = times.select_ms / n;
  state.counters["track_ms"] = times.track_ms / n;
  state.counters["allocs"] = times.allocations / (n - steady_from(s));
  report(state, r, s.frames.size());
  set_num_threads(0);
  cv::setNumThreads(-1);
}

void BM_opencv(benchmark::State& state, OpenCvTracking method, int threads) {
  set_num_threads(threads);
  cv::setNumThreads(threads);
  const Sequence& s = sequence();
  double allocations = 0;
  FrontEndResult r = OpenCvFrontEnd(s, method).run(&allocations);
  if (!plausible(r)) state.SkipWithError("the OpenCV front end did not map the building");
  for (auto _ : state) r = OpenCvFrontEnd(s, method).run();
  state.counters["allocs"] = allocations;
  report(state, r, s.frames.size());
  set_num_threads(0);
  cv::setNumThreads(-1);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  for (const int threads : {1, 2}) {
    const std::string tail = "/threads:" + std::to_string(threads);
    for (const Backend b : available_backends()) {
      if (b == Backend::Auto || (b == Backend::OpenCL && threads > 1)) continue;
      benchmark::RegisterBenchmark(
          ("frontend/sightline_" + std::string(backend_name(b)) + tail).c_str(), BM_sightline, b,
          threads)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
    benchmark::RegisterBenchmark(("frontend/opencv_pyrlk" + tail).c_str(), BM_opencv,
                                 OpenCvTracking::PyrLK, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("frontend/opencv_matchtemplate" + tail).c_str(), BM_opencv,
                                 OpenCvTracking::MatchTemplate, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
