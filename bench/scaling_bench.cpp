// How the front end's cost grows. Harris and feature selection against the frame size (320x240 to
// 3840x2160, SIMD, 1 thread), beside cv::cornerHarris and the OpenCV-built selection
// (goodFeaturesToTrack with the Harris detector) in the same run; tracking against the number of
// features (50 to 2000 at 1920x1080), refined and biquadratic, beside calcOpticalFlowPyrLK
// (11 x 11, level 0) on the same points. Harris and selection should be linear in pixels, tracking
// linear in features (times the search area); bench/plot_scaling.py draws the log-log plot.
//
// Each case checks its output once before it times: Harris against the scalar reference bit for
// bit, the selection's count, the tracks' success rate on a known shift.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "bench_common.hpp"
#include "sightline/backend.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"
#include "sightline/tracking.hpp"

namespace {

using namespace sightline;

constexpr int kSizes[][2] = {{320, 240}, {640, 480}, {1280, 720}, {1920, 1080}, {3840, 2160}};
constexpr int kFeatureCounts[] = {50, 100, 200, 500, 1000, 2000};
constexpr int kSelectCount = 200;  // features asked of the selection at every size

HarrisOptions simd_harris() {
  HarrisOptions o;
  o.backend = Backend::Simd;
  return o;
}

void one_thread() {
  set_num_threads(1);
  cv::setNumThreads(1);
}
void default_threads() {
  set_num_threads(0);
  cv::setNumThreads(-1);
}

void pixels(benchmark::State& state, int w, int h) {
  state.SetItemsProcessed(state.iterations() * static_cast<long>(w) * h);
  state.counters["pixels"] = static_cast<double>(w) * h;
}

void BM_harris(benchmark::State& state, int w, int h) {
  one_thread();
  const bench::Case& c = bench::test_case(w, h);
  if (const std::string e = bench::check_bit_exact(c, harris(c.image, simd_harris())); !e.empty())
    state.SkipWithError(e.c_str());
  cv::Mat out;  // reused, as cornerHarris's is: a fresh 33 MB output would time page faults
  for (auto _ : state) {
    harris(c.image, out, simd_harris());
    benchmark::DoNotOptimize(out.data);
  }
  pixels(state, w, h);
  default_threads();
}

void BM_corner_harris(benchmark::State& state, int w, int h) {
  one_thread();
  const bench::Case& c = bench::test_case(w, h);
  cv::Mat out;
  for (auto _ : state) {
    cv::cornerHarris(c.image, out, 3, 3, 0.04, cv::BORDER_REFLECT_101);
    benchmark::DoNotOptimize(out.data);
  }
  pixels(state, w, h);
  default_threads();
}

// Selection alone, on a response computed once.
void BM_select(benchmark::State& state, int w, int h) {
  one_thread();
  const bench::Case& c = bench::test_case(w, h);
  FeatureOptions o;
  o.max_features = kSelectCount;
  if (select_features(c.reference, o).empty()) state.SkipWithError("no features");
  for (auto _ : state) benchmark::DoNotOptimize(select_features(c.reference, o));
  pixels(state, w, h);
  default_threads();
}

// OpenCV's Harris-based selection: its own response, dilation, threshold, sort and spacing.
void BM_good_features(benchmark::State& state, int w, int h) {
  one_thread();
  const bench::Case& c = bench::test_case(w, h);
  std::vector<cv::Point2f> corners;
  for (auto _ : state) {
    cv::goodFeaturesToTrack(c.image, corners, kSelectCount, 0.01, 8, cv::noArray(), 3, true, 0.04);
    benchmark::DoNotOptimize(corners.data());
  }
  pixels(state, w, h);
  default_threads();
}

// The frame pair for tracking: the test image and the same shifted by (1.6, -0.9) pixels.
struct Pair {
  cv::Mat prev, curr;
  std::vector<cv::Point2d> points;  // the strongest 2000 features of prev
};
const Pair& pair() {
  static const Pair p = [] {
    Pair q;
    q.prev = bench::make_test_image(1920, 1080);
    const cv::Matx23d shift(1, 0, 1.6, 0, 1, -0.9);
    cv::warpAffine(q.prev, q.curr, shift, q.prev.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    FeatureOptions o;
    o.max_features = kFeatureCounts[std::size(kFeatureCounts) - 1];
    o.min_relative_strength = 0;  // every corner the spacing allows, not only the frame's strongest
    for (const Feature& f : select_features(harris(q.prev), o)) q.points.emplace_back(f.x, f.y);
    return q;
  }();
  return p;
}

void BM_track(benchmark::State& state, SubpixelMethod method, int n) {
  one_thread();
  const Pair& p = pair();
  if (p.points.size() < static_cast<std::size_t>(n)) state.SkipWithError("too few features");
  const std::vector<cv::Point2d> points(
      p.points.begin(), p.points.begin() + std::min<std::size_t>(n, p.points.size()));
  TrackOptions o;
  o.subpixel = method;
  o.backend = Backend::Simd;
  int ok = 0;
  for (const TrackResult& r : track(p.prev, p.curr, points, {}, o)) ok += r.ok();
  if (ok < static_cast<int>(points.size()) / 2)
    state.SkipWithError("fewer than half the features tracked");
  for (auto _ : state) benchmark::DoNotOptimize(track(p.prev, p.curr, points, {}, o));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(points.size()));
  state.counters["features"] = static_cast<double>(points.size());
  state.counters["tracked"] = ok;
  default_threads();
}

void BM_pyrlk(benchmark::State& state, int n) {
  one_thread();
  const Pair& p = pair();
  if (p.points.size() < static_cast<std::size_t>(n)) state.SkipWithError("too few features");
  std::vector<cv::Point2f> points(p.points.begin(),
                                  p.points.begin() + std::min<std::size_t>(n, p.points.size())),
      next;
  std::vector<unsigned char> status;
  std::vector<float> error;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  // Once untimed: OpenCV's first call in a process sets itself up (tens of milliseconds).
  cv::calcOpticalFlowPyrLK(p.prev, p.curr, points, next, status, error, cv::Size(11, 11), 0,
                           criteria);
  for (auto _ : state) {
    cv::calcOpticalFlowPyrLK(p.prev, p.curr, points, next, status, error, cv::Size(11, 11), 0,
                             criteria);
    benchmark::DoNotOptimize(next.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(points.size()));
  state.counters["features"] = static_cast<double>(points.size());
  default_threads();
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  for (const auto& [w, h] : kSizes) {
    const std::string size = "/" + std::to_string(w) + "x" + std::to_string(h);
    benchmark::RegisterBenchmark(("scaling/harris" + size).c_str(), BM_harris, w, h)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("scaling/cornerHarris" + size).c_str(), BM_corner_harris, w, h)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("scaling/select" + size).c_str(), BM_select, w, h)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("scaling/goodFeaturesToTrack" + size).c_str(), BM_good_features,
                                 w, h)
        ->Unit(benchmark::kMillisecond);
  }
  for (const int n : kFeatureCounts) {
    const std::string count = "/" + std::to_string(n);
    benchmark::RegisterBenchmark(("scaling/track_refined" + count).c_str(), BM_track,
                                 SubpixelMethod::Refined, n)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("scaling/track_biquadratic" + count).c_str(), BM_track,
                                 SubpixelMethod::Biquadratic, n)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("scaling/calcOpticalFlowPyrLK" + count).c_str(), BM_pyrlk, n)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
