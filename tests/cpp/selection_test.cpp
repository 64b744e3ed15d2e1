// Feature selection on every backend, SIMD target and thread count equals the algorithm it replaced
// (kept below as the oracle) feature for feature and bit for bit; the candidate pass of every SIMD
// target equals fallback/selection's; bad input is a clear error.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "fallback/selection.hpp"
#include "kernels/simd/selection_simd.hpp"
#ifdef SIGHTLINE_HAVE_OPENCL
#include "opencl/runtime.hpp"
#include "vision/selection_opencl.hpp"
#endif
#include "former_selection.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"
#include "test_backends.hpp"
#include "test_images.hpp"
#include "vision/selection.hpp"

namespace sightline {
namespace {

// ---- Inputs -------------------------------------------------------------------------------------

// A response with plateaus and ties: values from a few levels (negative, zero, positive), blocks of
// equal values, occasional wide-range floats; or a Harris response.
cv::Mat random_response(int width, int height, std::mt19937& rng) {
  cv::Mat r(height, width, CV_32FC1);
  const int kind = static_cast<int>(rng() % 4);
  if (kind == 3 && width >= 3 && height >= 3) {
    return harris(test::make_mat(width, height, test::Texture::Natural, rng()));
  }
  std::uniform_int_distribution<int> level(-2, kind == 0 ? 3 : 40);
  std::uniform_real_distribution<float> wide(-1e-3f, 1.0f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (kind == 2) {
        r.at<float>(y, x) = (rng() % 8 == 0) ? 0.0f : wide(rng);
      } else {
        r.at<float>(y, x) = static_cast<float>(level(rng)) * 0.25f;
      }
    }
  if (kind != 2 && width > 4 && height > 4) {  // plateaus: blocks of one value
    for (int b = 0; b < (width * height) / 40 + 1; ++b) {
      const int bw = 1 + static_cast<int>(rng() % 4), bh = 1 + static_cast<int>(rng() % 4);
      const int bx = static_cast<int>(rng() % (width - bw + 1)),
                by = static_cast<int>(rng() % (height - bh + 1));
      r(cv::Rect(bx, by, bw, bh)).setTo(static_cast<float>(level(rng)) * 0.25f);
    }
  }
  if (rng() % 5 == 0)
    r.at<float>(static_cast<int>(rng() % height), static_cast<int>(rng() % width)) = -0.0f;
  return r;
}

FeatureOptions random_options(int width, int height, std::mt19937& rng) {
  FeatureOptions o;
  const int pick = static_cast<int>(rng() % 6);
  o.max_features = pick == 0   ? 0
                   : pick == 1 ? 1
                   : pick == 2 ? 100000
                               : static_cast<int>(rng() % 300);
  o.min_distance = 1 + static_cast<int>(rng() % 12);
  o.margin = rng() % 3 == 0 ? 0 : static_cast<int>(rng() % 16);
  const double strengths[] = {0.0, -1.0, 0.25, 0.5, 1e-3, 3.0};
  o.min_strength = strengths[rng() % 6];
  const double relatives[] = {0.0, 0.01, 0.3, 1.0};
  o.min_relative_strength =
      rng() % 2 ? relatives[rng() % 4] : std::uniform_real_distribution<double>(0, 1)(rng);
  if (rng() % 3 == 0) {
    Rect roi;
    roi.width = 1 + static_cast<int>(rng() % width);
    roi.height = 1 + static_cast<int>(rng() % height);
    roi.x = static_cast<int>(rng() % (width - roi.width + 1));
    roi.y = static_cast<int>(rng() % (height - roi.height + 1));
    o.roi = roi;
  }
  if (rng() % 3 == 0) {
    std::uniform_real_distribution<double> where(-0.5, 1.5);
    o.epipole = cv::Point2d(where(rng) * width, where(rng) * height);
    const double weights[] = {0.0, 1.0, 0.5};
    o.epipole_weight =
        rng() % 2 ? weights[rng() % 3] : std::uniform_real_distribution<double>(0, 1)(rng);
  }
  return o;
}

std::string describe(const FeatureOptions& o) {
  std::ostringstream os;
  os << "max " << o.max_features << " dist " << o.min_distance << " margin " << o.margin << " min "
     << o.min_strength << " rel " << o.min_relative_strength;
  if (o.roi)
    os << " roi " << o.roi->x << "," << o.roi->y << " " << o.roi->width << "x" << o.roi->height;
  if (o.epipole)
    os << " epipole " << o.epipole->x << "," << o.epipole->y << " w " << o.epipole_weight;
  return os.str();
}

::testing::AssertionResult same_features(const std::vector<Feature>& expected,
                                         const std::vector<Feature>& actual) {
  if (expected.size() != actual.size()) {
    return ::testing::AssertionFailure()
           << "expected " << expected.size() << " features, got " << actual.size();
  }
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const Feature &e = expected[i], &a = actual[i];
    if (e.x != a.x || e.y != a.y ||
        std::bit_cast<std::uint32_t>(e.strength) != std::bit_cast<std::uint32_t>(a.strength)) {
      return ::testing::AssertionFailure()
             << "feature " << i << ": expected (" << e.x << ", " << e.y << ", " << e.strength
             << " 0x" << std::hex << std::bit_cast<std::uint32_t>(e.strength) << std::dec
             << "), got (" << a.x << ", " << a.y << ", " << a.strength << " 0x" << std::hex
             << std::bit_cast<std::uint32_t>(a.strength) << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

// ---- The reference against the oracle -------------------------------------------------------

TEST(Selection, ScalarEqualsTheFormerAlgorithmOnRandomResponsesAndOptions) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int i = 0; i < 400; ++i) {
    const int width = 1 + static_cast<int>(rng() % (i % 4 == 0 ? 9 : 160));
    const int height = 1 + static_cast<int>(rng() % (i % 4 == 1 ? 9 : 120));
    const cv::Mat r = random_response(width, height, rng);
    FeatureOptions o = random_options(width, height, rng);
    o.backend = Backend::Scalar;
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " case " << i << ": " << width << "x"
                                      << height << " " << describe(o));
    ASSERT_TRUE(same_features(test::former_select_features(r, o), select_features(r, o)));
  }
}

// The greedy picks skip most of the strongest candidates (they crowd one corner), so the partial
// selection must go on to later chunks: still the full sort's result.
TEST(Selection, PartialSortRunsOutAndContinues) {
  cv::Mat r(300, 400, CV_32FC1, cv::Scalar(0));
  for (int y = 1; y < r.rows; y += 2)
    for (int x = 1; x < r.cols; x += 2) r.at<float>(y, x) = 1.0f / static_cast<float>(1 + x + y);
  for (int max_features : {1, 5, 40, 400}) {
    for (int min_distance : {1, 3, 25, 120}) {
      FeatureOptions o;
      o.max_features = max_features;
      o.min_distance = min_distance;
      o.min_relative_strength = 0;
      o.margin = 0;
      o.backend = Backend::Scalar;
      SCOPED_TRACE(::testing::Message() << "max " << max_features << " distance " << min_distance);
      ASSERT_TRUE(same_features(test::former_select_features(r, o), select_features(r, o)));
    }
  }
}

// ---- The Tracker's hint: the same picks, sooner ----------------------------------------------

// A hint changes how far the first pass looks, never the picks: for hints too high, too low, exact
// and chained from the last call, every CPU backend returns the full selection's picks; and the
// chained hint (a margin below the weakest pick's strength) completes on the frame it came from, so
// the fast path is what the test exercises.
TEST(Selection, AHintNeverChangesThePicks) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  std::vector<std::pair<cv::Mat, FeatureOptions>> cases;
  for (int i = 0; i < 150; ++i) {
    const int width = 1 + static_cast<int>(rng() % 200), height = 1 + static_cast<int>(rng() % 150);
    cases.emplace_back(random_response(width, height, rng), random_options(width, height, rng));
  }
  for (auto [w, h] :
       {std::pair{640, 480}, std::pair{1280, 720}}) {  // the closed loop's kind of selection
    FeatureOptions o;
    o.max_features = 150;
    o.min_relative_strength = 1e-4;
    cases.emplace_back(harris(test::make_mat(w, h, test::Texture::Natural, rng())), o);
  }
  int completed = 0, complete_selections = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [r, options] = cases[i];
    for (Backend backend : {Backend::Scalar, Backend::Simd}) {
      FeatureOptions o = options;
      o.backend = backend;
      const std::vector<Feature> expected = select_features(r, o);
      const bool complete =
          o.max_features > 0 && expected.size() == static_cast<std::size_t>(o.max_features);
      const double weakest = expected.empty() ? 0.0 : expected.back().strength;
      for (double strength :
           {0.0, 1e-30, weakest, std::nextafter(weakest, 1e30), 0.5 * weakest, 2.0 * weakest, 1.0,
            1e30, std::uniform_real_distribution<double>(0, 2 * weakest)(rng)}) {
        for (int threads : {1, 2}) {
          set_num_threads(threads);
          SCOPED_TRACE(::testing::Message()
                       << "seed " << seed << " case " << i << ": " << r.cols << "x" << r.rows << " "
                       << describe(o) << " backend " << backend_name(backend) << " hint "
                       << strength << " threads " << threads);
          detail::SelectionHint hint{strength};
          std::vector<Feature> picks;
          detail::select_features_into(r, o, picks, &hint);
          ASSERT_TRUE(same_features(expected, picks));
          // The chained hint, on the same frame: complete selections complete at it.
          const detail::SelectionHint chained = hint;
          detail::select_features_into(r, o, picks, &hint);
          ASSERT_TRUE(same_features(expected, picks));
          if (complete && chained.strength > std::max(o.min_strength, 0.0)) {
            ++complete_selections;
            EXPECT_TRUE(hint.completed) << "chained hint " << chained.strength;
            completed += hint.completed;
          }
        }
      }
    }
  }
  set_num_threads(0);
  EXPECT_GT(complete_selections, 100);  // the fast path ran, on the loop's full frames among others
  EXPECT_EQ(completed, complete_selections);
}

// ---- Every accelerated backend and thread count against the reference --------------------------

class SelectionBackend : public test::BackendTest {
 protected:
  std::vector<Feature> run(const cv::Mat& r, FeatureOptions o, bool device_input = false) const {
    o.backend = GetParam().backend;
    if (device_input) {
      const cv::UMat u = r.getUMat(cv::ACCESS_READ);
      return select_features(u, o);
    }
    return select_features(r, o);
  }
  std::vector<int> thread_counts() const {
    return GetParam().backend == Backend::OpenCL ? std::vector<int>{1} : std::vector<int>{1, 2, 3};
  }
};

TEST_P(SelectionBackend, EqualsTheFormerAlgorithmAtEveryThreadCount) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  const int cases = GetParam().backend == Backend::OpenCL ? 60 : 150;
  for (int i = 0; i < cases; ++i) {
    // Widths around every vector width and the strip heights, and larger frames.
    const int special[] = {1,  2,  3,  4,  5,  7,  8,  9,  15, 16,  17,
                           18, 31, 32, 33, 34, 63, 64, 65, 66, 127, 129};
    const int width = rng() % 2 ? special[rng() % 22] : 1 + static_cast<int>(rng() % 400);
    const int height = rng() % 3 == 0 ? special[rng() % 22] : 1 + static_cast<int>(rng() % 250);
    const cv::Mat r = random_response(width, height, rng);
    const FeatureOptions o = random_options(width, height, rng);
    const std::vector<Feature> expected = test::former_select_features(r, o);
    for (int threads : thread_counts()) {
      set_num_threads(threads);
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " case " << i << ": " << width << "x"
                                        << height << " " << describe(o) << " threads " << threads);
      ASSERT_TRUE(same_features(expected, run(r, o)));
    }
  }
}

TEST_P(SelectionBackend, EqualsTheReferenceOnHarrisResponsesOfFullFrames) {
  const std::uint32_t seed = test::test_seed();
  for (auto [w, h] : {std::pair{640, 480}, std::pair{1280, 720}, std::pair{1920, 1080}}) {
    const cv::Mat r = harris(test::make_mat(w, h, test::Texture::Natural, seed));
    // 1e-4: the closed loop's threshold, where thousands of candidates pass (the partial sort then
    // runs through many chunks; it must pick what the full sort does).
    for (const auto& [max_features, relative] :
         {std::pair{200, 0.01}, std::pair{5000, 0.01}, std::pair{150, 1e-4}}) {
      FeatureOptions o;
      o.max_features = max_features;
      o.min_relative_strength = relative;
      FeatureOptions reference = o;
      reference.backend = Backend::Scalar;
      const std::vector<Feature> expected = select_features(r, reference);
      ASSERT_TRUE(same_features(test::former_select_features(r, o), expected));
      for (int threads : thread_counts()) {
        set_num_threads(threads);
        SCOPED_TRACE(::testing::Message()
                     << "seed " << seed << " " << w << "x" << h << " max " << max_features
                     << " relative " << relative << " threads " << threads);
        ASSERT_TRUE(same_features(expected, run(r, o)));
        if (GetParam().backend == Backend::OpenCL) {
          ASSERT_TRUE(same_features(expected, run(r, o, true)));
        }
      }
    }
  }
}

TEST_P(SelectionBackend, RoiViewsAndStridedResponses) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int i = 0; i < 20; ++i) {
    const int width = 3 + static_cast<int>(rng() % 200), height = 3 + static_cast<int>(rng() % 150);
    const cv::Mat big = random_response(width + 7, height + 5, rng);
    const cv::Mat view =
        big(cv::Rect(static_cast<int>(rng() % 8), static_cast<int>(rng() % 6), width, height));
    const FeatureOptions o = random_options(width, height, rng);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " case " << i << " " << describe(o));
    const std::vector<Feature> expected = test::former_select_features(view, o);
    ASSERT_TRUE(same_features(expected, run(view, o)));
    if (GetParam().backend == Backend::OpenCL) {
      ASSERT_TRUE(same_features(expected, run(view, o, true)));
    }
  }
}

// A non-finite value anywhere (inside the area, in the margin, outside the ROI), with any
// max_features, is the former error; the message also says where.
TEST_P(SelectionBackend, NonFiniteValuesAreTheFormerError) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                       std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity()};
  for (int i = 0; i < 40; ++i) {
    const int width = 1 + static_cast<int>(rng() % 150), height = 1 + static_cast<int>(rng() % 100);
    cv::Mat r = random_response(width, height, rng);
    const int x = static_cast<int>(rng() % width), y = static_cast<int>(rng() % height);
    r.at<float>(y, x) = bad[rng() % 3];
    const FeatureOptions o = random_options(width, height, rng);
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": " << width << "x" << height << " bad at "
                 << x << "," << y << " " << describe(o));
    std::string legacy;
    try {
      test::former_select_features(r, o);
    } catch (const Error& e) {
      legacy = e.what();
    }
    ASSERT_EQ(legacy, "select_features: response contains NaN or infinite values");
    for (int threads : thread_counts()) {
      set_num_threads(threads);
      try {
        run(r, o);
        FAIL() << "no error";
      } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.rfind(legacy, 0), 0u) << message;
        EXPECT_NE(message.find("at x=" + std::to_string(x) + ", y=" + std::to_string(y)),
                  std::string::npos)
            << message;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, SelectionBackend,
                         ::testing::ValuesIn(test::accelerated_configs()),
                         [](const auto& info) { return info.param.name; });

// ---- The SIMD candidate pass of every target against the reference pass ------------------------

class SelectionKernel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { set_simd_target(GetParam()); }
  void TearDown() override { set_simd_target("auto"); }
};

struct PassOutput {
  selection_kernel::StripResult result;
  std::vector<std::int32_t> x, y;
  std::vector<float> value;
};

template <class Pass>
PassOutput run_pass(Pass pass, const cv::Mat& r, Rect area, int y0, int y1,
                    selection_kernel::Thresholds thresholds) {
  PassOutput out;
  const std::size_t capacity =
      selection_kernel::max_candidates(area.width, y1 - y0) + selection_kernel::kBufferSlack;
  out.x.assign(capacity, -1);
  out.y.assign(capacity, -1);
  out.value.assign(capacity, -1);
  const selection_kernel::FloatView view{r.ptr<float>(), static_cast<std::ptrdiff_t>(r.step),
                                         r.cols, r.rows};
  out.result =
      pass(view, area, y0, y1, thresholds,
           selection_kernel::CandidateBuffer{out.x.data(), out.y.data(), out.value.data()});
  out.x.resize(out.result.count);
  out.y.resize(out.result.count);
  out.value.resize(out.result.count);
  return out;
}

TEST_P(SelectionKernel, CandidatesEqualTheReferenceOnEveryStrip) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int i = 0; i < 300; ++i) {
    const int width = 1 + static_cast<int>(rng() % (i % 3 ? 140 : 40));
    const int height = 1 + static_cast<int>(rng() % 60);
    const cv::Mat r = random_response(width, height, rng);
    Rect area;
    if (rng() % 6 == 0) {
      area = {};  // finiteness only
    } else {
      area.width = 1 + static_cast<int>(rng() % width);
      area.height = 1 + static_cast<int>(rng() % height);
      area.x = static_cast<int>(rng() % (width - area.width + 1));
      area.y = static_cast<int>(rng() % (height - area.height + 1));
    }
    const int y0 = static_cast<int>(rng() % height);
    const int y1 = y0 + 1 + static_cast<int>(rng() % (height - y0));
    const double strengths[] = {0.0, -1.0, 0.25, 0.5, 1e-3, 1e300};
    const double relatives[] = {0.0, 0.0, 0.01, 0.3, 1.0};
    const selection_kernel::Thresholds thresholds{strengths[rng() % 6], relatives[rng() % 5]};
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": " << width << "x" << height << " area "
                 << area.x << "," << area.y << " " << area.width << "x" << area.height << " rows "
                 << y0 << ".." << y1 << " min " << thresholds.min_strength << " relative "
                 << thresholds.relative);
    const PassOutput expected =
        run_pass(selection_kernel::candidates_reference, r, area, y0, y1, thresholds);
    const PassOutput actual =
        run_pass(selection_kernel::simd::candidates, r, area, y0, y1, thresholds);
    ASSERT_TRUE(expected.result.finite);
    ASSERT_EQ(expected.result.finite, actual.result.finite);
    ASSERT_EQ(std::bit_cast<std::uint32_t>(expected.result.peak),
              std::bit_cast<std::uint32_t>(actual.result.peak));
    ASSERT_EQ(expected.result.count, actual.result.count);
    ASSERT_EQ(expected.x, actual.x);
    ASSERT_EQ(expected.y, actual.y);
    for (std::size_t k = 0; k < expected.value.size(); ++k)
      ASSERT_EQ(std::bit_cast<std::uint32_t>(expected.value[k]),
                std::bit_cast<std::uint32_t>(actual.value[k]));
    // Without a relative threshold, the strips' lists concatenated are the list of one pass.
    if (y1 - y0 >= 2 && thresholds.relative == 0) {
      const int mid = y0 + 1 + static_cast<int>(rng() % (y1 - y0 - 1));
      const PassOutput top =
          run_pass(selection_kernel::simd::candidates, r, area, y0, mid, thresholds);
      const PassOutput bottom =
          run_pass(selection_kernel::simd::candidates, r, area, mid, y1, thresholds);
      std::vector<std::int32_t> xs = top.x;
      xs.insert(xs.end(), bottom.x.begin(), bottom.x.end());
      ASSERT_EQ(expected.x, xs);
      ASSERT_EQ(expected.result.peak, std::max(top.result.peak, bottom.result.peak));
    }
  }
}

TEST_P(SelectionKernel, NonFiniteValuesAreFoundAnywhereInTheRows) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int i = 0; i < 200; ++i) {
    const int width = 1 + static_cast<int>(rng() % 100), height = 1 + static_cast<int>(rng() % 20);
    cv::Mat r = random_response(width, height, rng);
    const int x = static_cast<int>(rng() % width), y = static_cast<int>(rng() % height);
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity()};
    r.at<float>(y, x) = bad[i % 3];
    Rect area;
    area.width = 1 + static_cast<int>(rng() % width);
    area.height = 1 + static_cast<int>(rng() % height);
    area.x = static_cast<int>(rng() % (width - area.width + 1));
    area.y = static_cast<int>(rng() % (height - area.height + 1));
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " case " << i);
    const selection_kernel::Thresholds none;
    EXPECT_FALSE(
        run_pass(selection_kernel::simd::candidates, r, area, 0, height, none).result.finite);
    EXPECT_FALSE(
        run_pass(selection_kernel::candidates_reference, r, area, 0, height, none).result.finite);
    if (y + 1 < height) {
      EXPECT_TRUE(
          run_pass(selection_kernel::simd::candidates, r, area, y + 1, height, none).result.finite);
    }
  }
}

#ifdef SIGHTLINE_HAVE_OPENCL
// The OpenCL pass (constant floor: relative = 0) against the reference pass, candidates in
// row-major order after the host's sort. The candidate pass fused into the Harris strips (the
// Tracker's top-up) gives the response of harris() and the picks of select_features() on it, to the
// bit, on every SIMD target: images whose sizes straddle the strips and vector widths, every block
// size class, random selection options and the loop's, with and without a hint, at thread counts
// that make up to 12 strips (each boundary's two rows are passed after the strips).
TEST_P(SelectionKernel, FusedWithHarrisEqualsTheSeparateCalls) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  const int special[] = {1, 2, 3, 5, 16, 17, 31, 32, 33, 34, 63, 64, 65, 66, 67, 95, 96, 97, 130};
  const test::Texture textures[] = {test::Texture::Natural, test::Texture::Noise,
                                    test::Texture::Smooth, test::Texture::Constant,
                                    test::Texture::Extremes};
  int fused_picks = 0;
  for (int i = 0; i < 60; ++i) {
    const bool full = i < 2;  // the loop's frame and selection first
    const int width = full        ? 640
                      : rng() % 2 ? special[rng() % 19]
                                  : 1 + static_cast<int>(rng() % 300);
    const int height = full        ? 480
                       : rng() % 2 ? special[rng() % 19]
                                   : 1 + static_cast<int>(rng() % 260);
    const cv::Mat image = test::make_mat(width, height, textures[full ? i : rng() % 5], rng());
    HarrisOptions h;
    const int blocks[] = {3, 5, 7, 9};
    h.block_size = blocks[rng() % 4];
    const Border borders[] = {Border::Reflect101, Border::Replicate, Border::Reflect};
    h.border = borders[rng() % 3];
    h.backend = Backend::Simd;
    FeatureOptions o = full ? FeatureOptions{} : random_options(width, height, rng);
    if (full) {
      o.max_features = 150;
      o.min_relative_strength = 1e-4;
    }
    o.backend = Backend::Simd;
    HarrisOptions reference = h;
    reference.backend = Backend::Scalar;
    const cv::Mat expected_response = harris(image, reference);
    if (!full) {  // random_options' absolute thresholds are for unit-scale responses
      double peak = 0;
      cv::minMaxLoc(expected_response, nullptr, &peak);
      const double fractions[] = {0.0, -1.0, 1e-4, 1e-2, 0.2};
      o.min_strength = fractions[rng() % 5] * std::max(peak, 0.0);
    }
    FeatureOptions scalar = o;
    scalar.backend = Backend::Scalar;
    const std::vector<Feature> expected = select_features(expected_response, scalar);
    fused_picks += static_cast<int>(expected.size());
    for (int threads : {1, 2, 3}) {
      set_num_threads(threads);
      detail::SelectionHint hint, separate_hint;
      for (int frame = 0; frame < 3; ++frame) {  // no hint, then the chained ones
        SCOPED_TRACE(::testing::Message()
                     << "seed " << seed << " case " << i << ": " << width << "x" << height
                     << " block " << h.block_size << " " << describe(o) << " threads " << threads
                     << " frame " << frame);
        cv::Mat response(height, width, CV_32FC1,
                         cv::Scalar(std::nanf("")));  // stale rows would show
        std::vector<Feature> picks;
        double harris_ms = -1;
        detail::harris_and_select_into(image, h, o, response, picks, &hint, &harris_ms);
        ASSERT_EQ(cv::norm(response, expected_response, cv::NORM_INF), 0.0);
        ASSERT_EQ(0, std::memcmp(response.data, expected_response.data,
                                 response.total() * sizeof(float)));
        ASSERT_TRUE(same_features(expected, picks));
        EXPECT_GE(harris_ms, 0.0);
        std::vector<Feature> separate;
        detail::select_features_into(expected_response, o, separate, &separate_hint);
        EXPECT_EQ(hint.completed,
                  separate_hint.completed);  // the fused first pass is the unfused one's
        EXPECT_EQ(hint.strength, separate_hint.strength);
      }
    }
  }
  set_num_threads(0);
  EXPECT_GT(fused_picks, 200);  // the picks are not mostly empty
}

// With a non-finite response (an extreme k), the fused call is select_features()'s error, and the
// response is still written whole.
TEST_P(SelectionKernel, FusedWithHarrisReportsANonFiniteResponse) {
  const cv::Mat image = test::make_mat(200, 150, test::Texture::Natural, 5);
  HarrisOptions h;
  h.k = -1e300;
  h.backend = Backend::Simd;
  FeatureOptions o;
  o.backend = Backend::Simd;
  const cv::Mat expected_response = harris(image, h);
  std::string expected;
  try {
    (void)select_features(expected_response, o);
  } catch (const Error& e) {
    expected = e.what();
  }
  ASSERT_NE(expected.find("NaN or infinite"), std::string::npos) << expected;
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    cv::Mat response;
    std::vector<Feature> picks;
    try {
      detail::harris_and_select_into(image, h, o, response, picks);
      ADD_FAILURE() << "no error at " << threads << " threads";
    } catch (const Error& e) {
      EXPECT_EQ(expected, e.what());
    }
    EXPECT_EQ(0,
              std::memcmp(response.data, expected_response.data, response.total() * sizeof(float)));
  }
  set_num_threads(0);
}

TEST(SelectionKernelOpenCL, CandidatesEqualTheReference) {
  if (!backend_available(Backend::OpenCL)) GTEST_SKIP() << opencl_unavailable_reason();
  // The UMats below must live on the backend's device, as select_features' own on_device() makes
  // sure: without OPENCV_OPENCL_DEVICE, OpenCV has no device of its own and would keep them in host
  // memory.
  const opencl::Activation active;
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int i = 0; i < 60; ++i) {
    const int width = 1 + static_cast<int>(rng() % 200), height = 1 + static_cast<int>(rng() % 100);
    const cv::Mat r = random_response(width, height, rng);
    Rect area;
    if (rng() % 6 != 0) {
      area.width = 1 + static_cast<int>(rng() % width);
      area.height = 1 + static_cast<int>(rng() % height);
      area.x = static_cast<int>(rng() % (width - area.width + 1));
      area.y = static_cast<int>(rng() % (height - area.height + 1));
    }
    const double strengths[] = {0.0, -1.0, 0.25, 1e-3};
    const selection_kernel::Thresholds thresholds{strengths[rng() % 4], 0.0};
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": " << width << "x" << height);
    const PassOutput expected =
        run_pass(selection_kernel::candidates_reference, r, area, 0, height, thresholds);
    std::vector<Feature> actual;
    cv::UMat u;
    r.copyTo(u);
    const selection_kernel::StripResult result = opencl::selection_candidates(
        u, area, selection_kernel::candidate_floor(thresholds.min_strength), actual);
    ASSERT_TRUE(result.finite);
    ASSERT_EQ(std::bit_cast<std::uint32_t>(expected.result.peak),
              std::bit_cast<std::uint32_t>(result.peak));
    ASSERT_EQ(expected.result.count, actual.size());
    for (std::size_t k = 0; k < actual.size(); ++k) {
      ASSERT_EQ(expected.x[k], actual[k].x);
      ASSERT_EQ(expected.y[k], actual[k].y);
      ASSERT_EQ(std::bit_cast<std::uint32_t>(expected.value[k]),
                std::bit_cast<std::uint32_t>(actual[k].strength));
    }
  }
}
#endif

INSTANTIATE_TEST_SUITE_P(Targets, SelectionKernel, ::testing::ValuesIn(simd_targets()),
                         [](const auto& info) { return info.param; });

// ---- Contract details and errors --------------------------------------------------------------

TEST(Selection, CandidateFloorIsTheDoubleThresholdInFloat) {
  for (double t : {0.0, -3.0, 1e-3, 0.1, 1.0 / 3.0, 1e-45, 1e-40, 3.4e38, 3.5e38, 1e300}) {
    const float f = selection_kernel::candidate_floor(t);
    const double threshold = std::max(t, 0.0);
    EXPECT_GE(static_cast<double>(f), threshold) << t;
    const float below = std::nextafter(f, -std::numeric_limits<float>::infinity());
    if (std::isfinite(f)) {
      EXPECT_LT(static_cast<double>(below), threshold) << t;
    }
  }
}

TEST(Selection, BadInputIsAClearErrorOnEveryBackend) {
  const cv::Mat r = harris(test::make_mat(64, 48, test::Texture::Noise, 1));
  const auto message = [&](const cv::Mat& response, FeatureOptions o) {
    try {
      select_features(response, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (Backend b : available_backends()) {
    FeatureOptions o;
    o.backend = b;
    SCOPED_TRACE(std::string(backend_name(b)));
    EXPECT_NE(message(cv::Mat(), o).find("response is empty"), std::string::npos);
    EXPECT_NE(message(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), o).find("CV_8UC1"),
              std::string::npos);
    FeatureOptions f = o;
    f.min_distance = 0;
    EXPECT_NE(message(r, f).find("min_distance must be >= 1, got 0"), std::string::npos);
    f = o;
    f.max_features = -3;
    EXPECT_NE(message(r, f).find("max_features must be >= 0, got -3"), std::string::npos);
    f = o;
    f.roi = Rect{50, 40, 30, 30};
    EXPECT_NE(message(r, f).find("roi (x=50, y=40, width=30, height=30)"), std::string::npos);
    f = o;
    f.epipole_weight = 2;
    EXPECT_NE(message(r, f).find("epipole_weight must be in [0, 1], got 2"), std::string::npos);
    f = o;
    f.min_strength = std::numeric_limits<double>::infinity();
    EXPECT_NE(message(r, f).find("min_strength must be finite"), std::string::npos);
    // Options are checked before the values: a bad option wins over a NaN, as it did.
    cv::Mat nan = r.clone();
    nan.at<float>(3, 3) = NAN;
    f = o;
    f.min_distance = 0;
    EXPECT_NE(message(nan, f).find("min_distance"), std::string::npos);
    EXPECT_NE(message(nan, o).find("NaN or infinite values (nan at x=3, y=3)"), std::string::npos);
  }
}

}  // namespace
}  // namespace sightline
