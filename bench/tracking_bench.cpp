// Correlation search for a frame's features, per backend and SIMD target, against the best
// cv::matchTemplate way in the same binary; feature selection per backend, SIMD target, size and
// thread count, beside the former scalar selection and the Harris response it selects from.
#include <algorithm>
#include <bit>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "bench_common.hpp"
#include "sightline/backend.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"
#include "sightline/tracking.hpp"
#include "tests/cpp/former_selection.hpp"

namespace {

using namespace sightline;

struct Frames {
  cv::Mat prev, curr;
  std::vector<cv::Point> templates, searches;
};

// Two 640x480 frames 2.4 px apart and the 200 strongest features that fit radius s.
const Frames& frames(int s) {
  static std::map<int, Frames> cache;
  auto it = cache.find(s);
  if (it != cache.end()) return it->second;
  Frames f;
  f.prev = bench::make_test_image(640, 480);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 2.4, 0, 1, -1.3);
  cv::warpAffine(f.prev, f.curr, shift, f.prev.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  FeatureOptions o;
  o.margin = 5 + s;
  o.max_features = 200;
  o.min_relative_strength = 0.0;
  for (const Feature& p : select_features(harris(f.prev), o)) {
    f.templates.emplace_back(p.x, p.y);
    f.searches.emplace_back(p.x, p.y);
  }
  return cache.emplace(s, std::move(f)).first->second;
}

cv::Mat surfaces(const Frames& f, int s, Backend b) {
  CorrelationOptions o;
  o.search_radius = s;
  o.backend = b;
  cv::Mat out;
  correlation_surfaces(f.prev, f.curr, f.templates, f.searches, out, o);
  return out;
}

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

void BM_correlation(benchmark::State& state, Backend backend, std::string target, int s,
                    int threads) {
  if (backend == Backend::Simd) set_simd_target(target);
  set_num_threads(threads);
  const Frames& f = frames(s);
  if (!same_bits(surfaces(f, s, Backend::Scalar), surfaces(f, s, backend)))
    state.SkipWithError("differs from the reference");
  for (auto _ : state) benchmark::DoNotOptimize(surfaces(f, s, backend));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(f.templates.size()));
  set_simd_target("auto");
  set_num_threads(0);
}

// The OpenCV way: per feature, matchTemplate(TM_CCORR) gives sum(T W) over the search area;
// sum(W^2) comes from one squared integral image of the frame; sum(T^2) from the template.
cv::Mat opencv_surfaces(const Frames& f, int s) {
  const int w = 11, h = w / 2, side = 2 * s + 1;
  cv::Mat sum, sqsum;
  cv::integral(f.curr, sum, sqsum, CV_32S, CV_64F);
  cv::Mat out(static_cast<int>(f.templates.size()), side * side, CV_32FC1);
  cv::Mat tf, af, ccorr;
  for (std::size_t i = 0; i < f.templates.size(); ++i) {
    const cv::Point t = f.templates[i], c = f.searches[i];
    f.prev(cv::Rect(t.x - h, t.y - h, w, w)).convertTo(tf, CV_32F);
    f.curr(cv::Rect(c.x - s - h, c.y - s - h, side + w - 1, side + w - 1)).convertTo(af, CV_32F);
    cv::matchTemplate(af, tf, ccorr, cv::TM_CCORR);
    const double tt = tf.dot(tf);
    float* row = out.ptr<float>(static_cast<int>(i));
    for (int dy = 0; dy < side; ++dy)
      for (int dx = 0; dx < side; ++dx) {
        const int x0 = c.x - s - h + dx, y0 = c.y - s - h + dy;
        const double ww = sqsum.at<double>(y0 + w, x0 + w) - sqsum.at<double>(y0, x0 + w) -
                          sqsum.at<double>(y0 + w, x0) + sqsum.at<double>(y0, x0);
        const double den = tt + ww;
        row[dy * side + dx] =
            den > 0 ? static_cast<float>(2.0 * ccorr.at<float>(dy, dx) / den) : 0.0f;
      }
  }
  return out;
}

void BM_opencv_matchtemplate(benchmark::State& state, int s, int threads) {
  cv::setNumThreads(threads);
  const Frames& f = frames(s);
  const cv::Mat ours = surfaces(f, s, Backend::Scalar), theirs = opencv_surfaces(f, s);
  if (cv::norm(ours, theirs, cv::NORM_INF) > 1e-5)
    state.SkipWithError("OpenCV's surfaces differ from the reference");
  for (auto _ : state) benchmark::DoNotOptimize(opencv_surfaces(f, s));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(f.templates.size()));
  cv::setNumThreads(-1);
}

// ---- Feature selection on the Harris response of bench::make_test_image ------------------------
//
// Names: select_features/<variant>/<width>x<height>/threads:<n>, variants scalar, simd:<target>,
// opencl:mat (the response uploaded each time), opencl:umat (the response already on the device,
// only the candidates come back), former (the algorithm before issue 9, single-threaded); beside
// harris/simd:<best target> on the same image and threads, the response's own cost.
// Each checks its features once against the former algorithm (same features, order and bits).

bool same_features(const std::vector<Feature>& a, const std::vector<Feature>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].x != b[i].x || a[i].y != b[i].y ||
        std::bit_cast<std::uint32_t>(a[i].strength) != std::bit_cast<std::uint32_t>(b[i].strength))
      return false;
  }
  return true;
}

enum class SelectionVariant { Backend, OpenCLUMat, Former };

void BM_selection(benchmark::State& state, SelectionVariant variant, Backend backend,
                  std::string target, int width, int height, int threads) {
  try {
    if (backend == Backend::Simd) set_simd_target(target);
    set_num_threads(threads);
    const cv::Mat& response = bench::test_case(width, height).reference;
    FeatureOptions o;
    o.backend = backend;
    const std::vector<Feature> expected = test::former_select_features(response, o);
    // The image's strongest 200 at the default options (min_distance 8, 1% of the peak): fewer
    // where fewer clear the threshold (640x480 has 185), which is counted, not an error.
    if (expected.empty()) state.SkipWithError("no features");
    state.counters["features"] = static_cast<double>(expected.size());
    if (variant == SelectionVariant::Former) {
      for (auto _ : state) benchmark::DoNotOptimize(test::former_select_features(response, o));
    } else if (variant == SelectionVariant::OpenCLUMat) {
      // The response made on the device, as a UMat pipeline would have it.
      HarrisOptions h;
      h.backend = Backend::OpenCL;
      cv::UMat image, device_response;
      bench::test_case(width, height).image.copyTo(image);
      harris(image, device_response, h);
      if (!same_features(expected, select_features(device_response, o)))
        state.SkipWithError("differs from the former selection");
      for (auto _ : state) benchmark::DoNotOptimize(select_features(device_response, o));
    } else {
      if (!same_features(expected, select_features(response, o)))
        state.SkipWithError("differs from the former selection");
      for (auto _ : state) benchmark::DoNotOptimize(select_features(response, o));
    }
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("exception: ") + e.what()).c_str());
  }
  set_simd_target("auto");
  set_num_threads(0);
}

// The closed loop's setting (scenarios: min_relative_strength 1e-4, 150 picks): nearly every
// positive local maximum is a candidate, so the pass lists thousands; checked against the scalar
// reference.
void BM_selection_dense(benchmark::State& state, Backend backend, std::string target, int width,
                        int height, int threads) {
  if (backend == Backend::Simd) set_simd_target(target);
  set_num_threads(threads);
  const cv::Mat& response = bench::test_case(width, height).reference;
  FeatureOptions o;
  o.min_relative_strength = 1e-4;
  o.max_features = 150;
  FeatureOptions reference = o;
  reference.backend = Backend::Scalar;
  o.backend = backend;
  if (!same_features(select_features(response, reference), select_features(response, o)))
    state.SkipWithError("differs from the scalar reference");
  for (auto _ : state) benchmark::DoNotOptimize(select_features(response, o));
  set_simd_target("auto");
  set_num_threads(0);
}

// The response the selection reads, on the same image and threads (best SIMD target).
void BM_harris_beside(benchmark::State& state, int width, int height, int threads) {
  set_num_threads(threads);
  const bench::Case& c = bench::test_case(width, height);
  HarrisOptions h;
  h.backend = Backend::Simd;
  cv::Mat dst;
  harris(c.image, dst, h);
  if (!bench::check_bit_exact(c, dst).empty())
    state.SkipWithError("harris differs from the reference");
  for (auto _ : state) {
    harris(c.image, dst, h);
    benchmark::DoNotOptimize(dst.data);
  }
  set_num_threads(0);
}

void register_selection() {
  for (auto [w, h] : {std::pair{640, 480}, std::pair{1280, 720}}) {
    for (int threads : {1, 2}) {
      std::string tail = "/";
      tail += std::to_string(w);
      tail += 'x';
      tail += std::to_string(h);
      tail += "/threads:";
      tail += std::to_string(threads);
      const auto add = [](const std::string& name, auto... args) {
        benchmark::RegisterBenchmark(name.c_str(), BM_selection, args...)
            ->Unit(benchmark::kMicrosecond)
            ->UseRealTime();
      };
      benchmark::RegisterBenchmark(("harris/simd:" + simd_target() + tail).c_str(),
                                   BM_harris_beside, w, h, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
      if (threads == 1)
        add("select_features/former" + tail, SelectionVariant::Former, Backend::Scalar,
            std::string(), w, h, threads);
      add("select_features/scalar" + tail, SelectionVariant::Backend, Backend::Scalar,
          std::string(), w, h, threads);
      benchmark::RegisterBenchmark(("select_features_dense/simd:" + simd_target() + tail).c_str(),
                                   BM_selection_dense, Backend::Simd, simd_target(), w, h, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
      for (const std::string& t : simd_targets())
        add("select_features/simd:" + t + tail, SelectionVariant::Backend, Backend::Simd, t, w, h,
            threads);
      if (backend_available(Backend::OpenCL) && threads == 1) {
        add("select_features/opencl:mat" + tail, SelectionVariant::Backend, Backend::OpenCL,
            std::string(), w, h, threads);
        add("select_features/opencl:umat" + tail, SelectionVariant::OpenCLUMat, Backend::OpenCL,
            std::string(), w, h, threads);
      }
    }
  }
}

// track() on the 200 features of the 2.4 px pair, by sub-pixel method and thread count (checked
// once against the single-threaded result), beside OpenCV's pyramidal Lucas-Kanade from the same
// features (11 x 11, 3 levels, 30 iterations, eps 0.001: what a new user would call) on as many
// threads.
void BM_track(benchmark::State& state, SubpixelMethod method, int threads) {
  const Frames& f = frames(8);
  std::vector<cv::Point2d> points(f.templates.begin(), f.templates.end());
  TrackOptions o;
  o.subpixel = method;
  o.backend = Backend::Simd;
  set_num_threads(1);
  const std::vector<TrackResult> reference = track(f.prev, f.curr, points, {}, o);
  set_num_threads(threads);
  const std::vector<TrackResult> ours = track(f.prev, f.curr, points, {}, o);
  for (std::size_t i = 0; i < ours.size(); ++i)
    if (ours[i].status != reference[i].status || ours[i].point != reference[i].point)
      state.SkipWithError("differs from the single-threaded result");
  for (auto _ : state) benchmark::DoNotOptimize(track(f.prev, f.curr, points, {}, o));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(points.size()));
  set_num_threads(0);
}

void BM_opencv_lucas_kanade(benchmark::State& state, int threads) {
  cv::setNumThreads(threads);
  const Frames& f = frames(8);
  std::vector<cv::Point2f> points(f.templates.begin(), f.templates.end()), next;
  std::vector<unsigned char> status;
  std::vector<float> error;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.001);
  cv::calcOpticalFlowPyrLK(f.prev, f.curr, points, next, status, error, cv::Size(11, 11), 3,
                           criteria);
  if (std::count(status.begin(), status.end(), 1) < static_cast<long>(points.size() * 9 / 10))
    state.SkipWithError("OpenCV lost more than a tenth of the features");
  for (auto _ : state) {
    cv::calcOpticalFlowPyrLK(f.prev, f.curr, points, next, status, error, cv::Size(11, 11), 3,
                             criteria);
    benchmark::DoNotOptimize(next.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(points.size()));
  cv::setNumThreads(-1);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int s : {8, 16}) {
    for (int threads : {1, 2}) {
      const std::string tail =
          "/200x11/s:" + std::to_string(s) + "/threads:" + std::to_string(threads);
      benchmark::RegisterBenchmark(("correlation/scalar" + tail).c_str(), BM_correlation,
                                   Backend::Scalar, "", s, threads)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
      for (const std::string& t : simd_targets())
        benchmark::RegisterBenchmark(("correlation/simd:" + t + tail).c_str(), BM_correlation,
                                     Backend::Simd, t, s, threads)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      if (backend_available(Backend::OpenCL) && threads == 1)
        benchmark::RegisterBenchmark(("correlation/opencl" + tail).c_str(), BM_correlation,
                                     Backend::OpenCL, "", s, threads)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      benchmark::RegisterBenchmark(("opencv/matchTemplate" + tail).c_str(), BM_opencv_matchtemplate,
                                   s, threads)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  register_selection();
  for (int threads : {1, 2}) {
    const std::string tail = "/200/threads:" + std::to_string(threads);
    benchmark::RegisterBenchmark(("track/biquadratic" + tail).c_str(), BM_track,
                                 SubpixelMethod::Biquadratic, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("track/refined" + tail).c_str(), BM_track,
                                 SubpixelMethod::Refined, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("opencv/calcOpticalFlowPyrLK" + tail).c_str(),
                                 BM_opencv_lucas_kanade, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
