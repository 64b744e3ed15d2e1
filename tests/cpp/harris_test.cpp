// The Harris response on every backend and SIMD target equals the fallback/ reference bit for bit,
// matches cv::cornerHarris as a drop-in, is at least as accurate, and rejects bad input clearly.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sightline/harris.hpp"
#include "test_backends.hpp"
#include "test_images.hpp"
#include "vision/harris.hpp"

namespace sightline {
namespace {

using test::make_mat;
using test::same_bits;
using test::Texture;

using test::accelerated_configs;
using test::Config;

cv::Mat reference(const cv::Mat& img, HarrisOptions o) {
  o.backend = Backend::Scalar;
  return harris(img, o);
}

class HarrisBackend : public test::BackendTest {
 protected:
  // Runs the backend under test; OpenCL goes UMat in, UMat out.
  cv::Mat run(const cv::Mat& img, HarrisOptions o) const {
    o.backend = GetParam().backend;
    if (o.backend == Backend::OpenCL) {
      cv::UMat src = img.getUMat(cv::ACCESS_READ), dst;
      harris(src, dst, o);
      return dst.getMat(cv::ACCESS_READ).clone();
    }
    return harris(img, o);
  }
};

const Border kBorders[] = {Border::Reflect101, Border::Replicate, Border::Reflect};
const Texture kTextures[] = {Texture::Noise, Texture::Smooth, Texture::Constant, Texture::Extremes,
                             Texture::Natural};

TEST_P(HarrisBackend, EqualsReferenceOnRandomImagesSizesAndParameters) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  // Widths around every vector width (lanes -1, lanes, lanes +1 for 1..64 lanes) and odd sizes.
  const std::vector<int> special = {1,  2,  3,  4,  5,  7,  8,  9,   15, 16,
                                    17, 31, 32, 33, 63, 64, 65, 127, 129};
  const int cases = GetParam().backend == Backend::OpenCL ? 40 : 80;
  for (int i = 0; i < cases; ++i) {
    std::uniform_int_distribution<int> pick(0, static_cast<int>(special.size()) - 1);
    std::uniform_real_distribution<double> logsize(0.0, std::log(400.0));
    const int width = (rng() % 2) ? special[pick(rng)] : static_cast<int>(std::exp(logsize(rng)));
    const int height =
        (rng() % 3 == 0) ? special[pick(rng)] : 1 + static_cast<int>(std::exp(logsize(rng)) / 2);
    HarrisOptions o;
    o.block_size = 3 + 2 * static_cast<int>(rng() % 7);
    o.border = kBorders[rng() % 3];
    o.k = std::uniform_real_distribution<double>(-0.25, 0.25)(rng);
    const Texture texture = kTextures[rng() % 5];
    const cv::Mat img = make_mat(width, height, texture, rng());
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": " << width << "x" << height << " "
                 << test::texture_name(texture) << " block " << o.block_size << " border "
                 << border_name(o.border) << " k " << o.k);
    ASSERT_TRUE(same_bits(reference(img, o), run(img, o)));
  }
}

TEST_P(HarrisBackend, EqualsReferenceAtFullHdForEveryBlockSize) {
  const std::uint32_t seed = test::test_seed();
  const cv::Mat img = make_mat(1920, 1080, Texture::Natural, seed);
  for (int block : {3, 9, 15}) {
    HarrisOptions o;
    o.block_size = block;
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " block " << block);
    ASSERT_TRUE(same_bits(reference(img, o), run(img, o)));
  }
}

// The Tracker's call writes through the caches (no streaming stores, which a response over 1 MiB
// otherwise gets on the SIMD backend): the same bits as harris(), for frames above and below that
// size.
TEST_P(HarrisBackend, TheTrackersCallEqualsHarris) {
  const std::uint32_t seed = test::test_seed();
  for (auto [w, h] : {std::pair{1280, 720}, std::pair{640, 480}, std::pair{320, 240}}) {
    const cv::Mat img = make_mat(w, h, Texture::Natural, seed + w);
    HarrisOptions o;
    o.backend = GetParam().backend;
    cv::Mat cached;
    detail::harris_for_selection(img, cached, o);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " " << w << "x" << h);
    ASSERT_TRUE(same_bits(reference(img, o), cached));
  }
}

TEST_P(HarrisBackend, EveryBorderAndBlockSizeOnExtremes) {
  const std::uint32_t seed = test::test_seed();
  const cv::Mat img = make_mat(37, 23, Texture::Extremes, seed);
  for (Border border : kBorders) {
    for (int block = 3; block <= 15; block += 2) {
      HarrisOptions o;
      o.block_size = block;
      o.border = border;
      SCOPED_TRACE(::testing::Message()
                   << "seed " << seed << " block " << block << " border " << border_name(border));
      ASSERT_TRUE(same_bits(reference(img, o), run(img, o)));
    }
  }
}

TEST_P(HarrisBackend, RoiEqualsFullResponseCropped) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int i = 0; i < 20; ++i) {
    const int width = 1 + static_cast<int>(rng() % 300), height = 1 + static_cast<int>(rng() % 200);
    const cv::Mat img = make_mat(width, height, Texture::Natural, rng());
    HarrisOptions o;
    o.block_size = 3 + 2 * static_cast<int>(rng() % 7);
    o.border = kBorders[rng() % 3];
    Rect roi;
    roi.width = 1 + static_cast<int>(rng() % width);
    roi.height = 1 + static_cast<int>(rng() % height);
    roi.x = static_cast<int>(rng() % (width - roi.width + 1));
    roi.y = static_cast<int>(rng() % (height - roi.height + 1));
    const cv::Mat full = run(img, o);
    o.roi = roi;
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": " << width << "x" << height << " roi "
                 << roi.x << "," << roi.y << " " << roi.width << "x" << roi.height);
    const cv::Mat cropped = full(cv::Rect(roi.x, roi.y, roi.width, roi.height)).clone();
    ASSERT_TRUE(same_bits(cropped, run(img, o)));
    ASSERT_TRUE(same_bits(cropped, reference(img, o)));
  }
}

TEST_P(HarrisBackend, StridedViewEqualsContiguousCopy) {
  const std::uint32_t seed = test::test_seed();
  const cv::Mat big = make_mat(301, 203, Texture::Noise, seed);
  const cv::Mat view = big(cv::Rect(13, 7, 171, 97));  // row stride 301, offset into the buffer
  ASSERT_FALSE(view.isContinuous());
  HarrisOptions o;
  o.block_size = 5;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  ASSERT_TRUE(same_bits(reference(view.clone(), o), run(view, o)));
}

TEST_P(HarrisBackend, ThreadCountDoesNotChangeBits) {
  const std::uint32_t seed = test::test_seed();
  const cv::Mat img = make_mat(640, 480, Texture::Natural, seed);
  HarrisOptions o;
  o.block_size = 7;
  const cv::Mat expected = reference(img, o);
  for (int threads : {1, 2, 3, 8}) {
    set_num_threads(threads);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " threads " << threads);
    ASSERT_TRUE(same_bits(expected, run(img, o)));
  }
}

TEST_P(HarrisBackend, ExtremeValuesOfK) {
  const std::uint32_t seed = test::test_seed();
  const cv::Mat img = make_mat(67, 45, Texture::Noise, seed);
  // Past 1e30 the response leaves float's range somewhere in the image: the reference rounds to
  // +-inf (IEEE), and no backend may clamp to +-FLT_MAX instead (Highway's scalar target once did).
  for (double k : {0.0, 1e-30, -1e-30, 1e-300, 1.0, -3.5, 1e10, 0.04, 1e33, 1e35, 1e38, 1e300,
                   -1e300, -1.7e308}) {
    HarrisOptions o;
    o.k = k;
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " k " << k);
    const cv::Mat expected = reference(img, o);
    if (std::abs(k) >= 1e300) {
      EXPECT_FALSE(cv::checkRange(expected)) << "the overflow was not exercised";
    }
    ASSERT_TRUE(same_bits(expected, run(img, o)));
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, HarrisBackend, ::testing::ValuesIn(accelerated_configs()),
                         [](const ::testing::TestParamInfo<Config>& info) {
                           return info.param.name;
                         });

// --- The reference against OpenCV and against an exact evaluation
// ------------------------------------

// R from the exact integer sums, evaluated in long double (64-bit mantissa: det is exact).
cv::Mat exact_response(const cv::Mat& img, int block, double k, int cv_border) {
  cv::Mat ix, iy;
  // |gradient| <= 4 * 255: 16-bit Sobel is exact.
  cv::Sobel(img, ix, CV_16S, 1, 0, 3, 1, 0, cv_border);
  cv::Sobel(img, iy, CV_16S, 0, 1, 3, 1, 0, cv_border);
  cv::Mat xx(img.size(), CV_64F), xy(img.size(), CV_64F), yy(img.size(), CV_64F);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double gx = ix.at<short>(y, x), gy = iy.at<short>(y, x);
      xx.at<double>(y, x) = gx * gx;
      xy.at<double>(y, x) = gx * gy;
      yy.at<double>(y, x) = gy * gy;
    }
  const cv::Size window(block, block);
  cv::boxFilter(xx, xx, CV_64F, window, cv::Point(-1, -1), false, cv_border);
  cv::boxFilter(xy, xy, CV_64F, window, cv::Point(-1, -1), false, cv_border);
  cv::boxFilter(yy, yy, CV_64F, window, cv::Point(-1, -1), false, cv_border);
  const long double s = 1.0L / (4.0L * 255.0L * block);
  cv::Mat r(img.size(), CV_64F);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const long double a = std::llround(xx.at<double>(y, x)),
                        b = std::llround(xy.at<double>(y, x)),
                        c = std::llround(yy.at<double>(y, x));
      r.at<double>(y, x) =
          static_cast<double>((a * c - b * b - k * (a + c) * (a + c)) * s * s * s * s);
    }
  return r;
}

struct ErrorStats {
  double max_relative, rms_relative;  // relative to the image's max |R|
};

ErrorStats error_against(const cv::Mat& exact, const cv::Mat& response) {
  double peak = 0, max_err = 0, sum_sq = 0;
  for (int y = 0; y < exact.rows; ++y)
    for (int x = 0; x < exact.cols; ++x) {
      const double e = exact.at<double>(y, x), d = response.at<float>(y, x) - e;
      peak = std::max(peak, std::abs(e));
      max_err = std::max(max_err, std::abs(d));
      sum_sq += d * d;
    }
  peak = std::max(peak, 1e-300);
  return {max_err / peak, std::sqrt(sum_sq / exact.total()) / peak};
}

TEST(HarrisAccuracy, AtLeastAsAccurateAsOpenCV) {
  const std::uint32_t seed = test::test_seed();
  for (Texture texture : {Texture::Noise, Texture::Smooth, Texture::Natural, Texture::Extremes}) {
    for (int block : {3, 5, 9, 15}) {
      const cv::Mat img = make_mat(320, 240, texture, seed + block);
      HarrisOptions o;
      o.block_size = block;
      const cv::Mat exact = exact_response(img, block, o.k, cv::BORDER_REFLECT_101);
      cv::Mat opencv;
      cv::cornerHarris(img, opencv, block, 3, o.k);
      const ErrorStats ours = error_against(exact, reference(img, o));
      const ErrorStats theirs = error_against(exact, opencv);
      SCOPED_TRACE(::testing::Message()
                   << "seed " << seed << " " << test::texture_name(texture) << " block " << block
                   << ": ours max " << ours.max_relative << " rms " << ours.rms_relative
                   << ", OpenCV max " << theirs.max_relative << " rms " << theirs.rms_relative);
      EXPECT_LE(ours.max_relative, theirs.max_relative);
      EXPECT_LE(ours.rms_relative, theirs.rms_relative);
      EXPECT_LT(ours.max_relative, 1e-7);  // one float rounding of R at most
    }
  }
}

TEST(HarrisDropIn, MatchesCvCornerHarrisWithinFloatRounding) {
  const std::uint32_t seed = test::test_seed();
  const std::pair<int, Border> borders[] = {{cv::BORDER_REFLECT_101, Border::Reflect101},
                                            {cv::BORDER_REPLICATE, Border::Replicate},
                                            {cv::BORDER_REFLECT, Border::Reflect}};
  for (Texture texture : {Texture::Noise, Texture::Natural, Texture::Smooth}) {
    for (auto [cv_border, border] : borders) {
      for (int block : {3, 7, 15}) {
        const cv::Mat img = make_mat(203, 151, texture, seed + block);
        cv::Mat expected, ours;
        cv::cornerHarris(img, expected, block, 3, 0.04, cv_border);
        sightline::cornerHarris(img, ours, block, 3, 0.04, cv_border);
        double peak = 0;
        cv::minMaxLoc(cv::abs(expected), nullptr, &peak);
        SCOPED_TRACE(::testing::Message()
                     << "seed " << seed << " " << test::texture_name(texture) << " block " << block
                     << " border " << border_name(border));
        ASSERT_EQ(ours.type(), CV_32FC1);
        EXPECT_LE(cv::norm(expected, ours, cv::NORM_INF), 1e-5 * peak);
      }
    }
  }
}

TEST(HarrisDropIn, DelegatesOutsideTheAcceleratedDomain) {
  const cv::Mat img = make_mat(64, 48, Texture::Natural, 7);
  cv::Mat as_float;
  img.convertTo(as_float, CV_32F);
  struct Case {
    cv::Mat src;
    int block, ksize, border;
  };
  for (const Case& c :
       {Case{img, 3, 5, cv::BORDER_DEFAULT}, Case{as_float, 3, 3, cv::BORDER_DEFAULT},
        Case{img, 2, 3, cv::BORDER_DEFAULT}, Case{img, 3, 3, cv::BORDER_CONSTANT}}) {
    cv::Mat expected, ours;
    cv::cornerHarris(c.src, expected, c.block, c.ksize, 0.04, c.border);
    sightline::cornerHarris(c.src, ours, c.block, c.ksize, 0.04, c.border);
    EXPECT_EQ(cv::norm(expected, ours, cv::NORM_INF), 0.0)
        << "ksize " << c.ksize << " block " << c.block;
  }
}

TEST(HarrisDropIn, UMatInAndOutStaysOnTheDevice) {
  if (!backend_available(Backend::OpenCL))
    GTEST_SKIP() << "no OpenCL device (BackendRegistry.OpenClAvailableWhenRequired guards CI)";
  const cv::Mat img = make_mat(160, 120, Texture::Natural, 11);
  cv::UMat src = img.getUMat(cv::ACCESS_READ), dst;
  sightline::cornerHarris(src, dst, 3, 3, 0.04);
  ASSERT_FALSE(dst.empty());
  HarrisOptions o;
  EXPECT_TRUE(same_bits(reference(img, o), dst.getMat(cv::ACCESS_READ).clone()));
}

// --- Bad input
// ----------------------------------------------------------------------------------------

void expect_error(const std::function<void()>& call, const std::string& needle) {
  try {
    call();
    ADD_FAILURE() << "no error; expected one mentioning '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(HarrisBadInput, ClearErrorsNamingTheArgument) {
  const cv::Mat img = make_mat(32, 24, Texture::Noise, 3);
  auto with = [&](auto edit) {
    HarrisOptions o;
    edit(o);
    return [o, &img] { (void)harris(img, o); };
  };
  expect_error([] { (void)harris(cv::Mat(), {}); }, "src is empty");
  expect_error([] { (void)harris(cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(0)), {}); }, "CV_8UC3");
  expect_error([] { (void)harris(cv::Mat(8, 8, CV_16UC1, cv::Scalar::all(0)), {}); }, "CV_16UC1");
  expect_error([] { (void)harris(cv::Mat(8, 8, CV_32FC1, cv::Scalar::all(0)), {}); }, "CV_32FC1");
  for (int block : {-3, 0, 1, 2, 4, 16, 17})
    expect_error(with([&](HarrisOptions& o) { o.block_size = block; }), "block_size");
  for (double k : {NAN, INFINITY, -INFINITY})
    expect_error(with([&](HarrisOptions& o) { o.k = k; }), "k must be finite");
  for (Rect roi : {Rect{-1, 0, 4, 4}, Rect{0, 0, 33, 4}, Rect{30, 20, 4, 5}, Rect{0, 0, 0, 4}})
    expect_error(with([&](HarrisOptions& o) { o.roi = roi; }), "roi");
  // The plain-view API checks the output buffer.
  std::vector<float> small(10);
  const GrayView view{img.data, static_cast<std::ptrdiff_t>(img.step), img.cols, img.rows};
  expect_error(
      [&] {
        harris(view, FloatImageView{small.data(), 40, 10, 1});
      },
      "dst must be a 32x24");
  expect_error(
      [&] {
        harris(GrayView{nullptr, 0, 0, 0}, FloatImageView{small.data(), 40, 10, 1});
      },
      "src is empty");
}

}  // namespace
}  // namespace sightline
