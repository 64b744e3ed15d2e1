// Correlation search (eq. 3): every SIMD target and OpenCL equal the fallback's surfaces to the
// bit.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sightline/tracking.hpp"
#include "sightline/types.hpp"
#include "test_backends.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

using test::Config;
using test::Texture;

// Random features whose template and search area fit, many of them touching the frame's edges.
void random_features(std::mt19937& rng, cv::Size size, int w, int s, int count,
                     std::vector<cv::Point>& t, std::vector<cv::Point>& p) {
  const int half = w / 2, reach = half + s;
  t.clear();
  p.clear();
  if (size.width <= 2 * reach || size.height <= 2 * reach) return;
  auto coord = [&](int lo, int hi) {
    const int pick = std::uniform_int_distribution<int>(0, 5)(rng);
    if (pick == 0) return lo;  // on the edge of what fits
    if (pick == 1) return hi;
    return std::uniform_int_distribution<int>(lo, hi)(rng);
  };
  for (int i = 0; i < count; ++i) {
    const cv::Point search(coord(reach, size.width - 1 - reach),
                           coord(reach, size.height - 1 - reach));
    // The template moves a little from the prediction, staying inside frame 1.
    const cv::Point tmpl(std::clamp(search.x + std::uniform_int_distribution<int>(-s, s)(rng), half,
                                    size.width - 1 - half),
                         std::clamp(search.y + std::uniform_int_distribution<int>(-s, s)(rng), half,
                                    size.height - 1 - half));
    t.push_back(tmpl);
    p.push_back(search);
  }
}

class CorrelationBackend : public test::BackendTest {
 protected:
  cv::Mat run(const cv::Mat& a, const cv::Mat& b, const std::vector<cv::Point>& t,
              const std::vector<cv::Point>& p, CorrelationOptions o) const {
    o.backend = GetParam().backend;
    cv::Mat out;
    if (o.backend == Backend::OpenCL) {
      cv::UMat ua = a.getUMat(cv::ACCESS_READ), ub = b.getUMat(cv::ACCESS_READ), uo;
      correlation_surfaces(ua, ub, t, p, uo, o);
      return uo.getMat(cv::ACCESS_READ).clone();
    }
    correlation_surfaces(a, b, t, p, out, o);
    return out;
  }
};

cv::Mat reference(const cv::Mat& a, const cv::Mat& b, const std::vector<cv::Point>& t,
                  const std::vector<cv::Point>& p, CorrelationOptions o) {
  o.backend = Backend::Scalar;
  cv::Mat out;
  correlation_surfaces(a, b, t, p, out, o);
  return out;
}

TEST_P(CorrelationBackend, EqualsReferenceOnRandomFramesWindowsAndRadii) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  const Texture textures[] = {Texture::Noise, Texture::Smooth, Texture::Natural, Texture::Extremes,
                              Texture::Constant};
  // Each (w, s) pair is a separate OpenCL program build (~0.5 s on PoCL): fewer rounds there.
  const int rounds = GetParam().backend == Backend::OpenCL ? 10 : 24;
  for (int round = 0; round < rounds; ++round) {
    const int w = 2 * std::uniform_int_distribution<int>(1, 15)(rng) + 1;
    const int s = round < 4 ? std::array{1, 2, 31, 32}[round]
                            : std::uniform_int_distribution<int>(1, 20)(rng);
    const int reach = w / 2 + s;
    const int width = std::uniform_int_distribution<int>(2 * reach + 1, 2 * reach + 160)(rng);
    const int height = std::uniform_int_distribution<int>(2 * reach + 1, 2 * reach + 120)(rng);
    const Texture texture = textures[round % 5];
    const cv::Mat a = test::make_mat(width, height, texture, seed + round);
    // Frame 2: frame 1 shifted, plus a little noise, so the surfaces have real peaks.
    cv::Mat b;
    const cv::Mat shift =
        (cv::Mat_<double>(2, 3) << 1, 0, std::uniform_real_distribution<double>(-3, 3)(rng), 0, 1,
         std::uniform_real_distribution<double>(-3, 3)(rng));
    cv::warpAffine(a, b, shift, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    std::vector<cv::Point> t, p;
    random_features(rng, a.size(), w, s, std::uniform_int_distribution<int>(1, 60)(rng), t, p);
    CorrelationOptions o;
    o.template_size = w;
    o.search_radius = s;
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " round " << round << " " << width
                                      << "x" << height << " " << test::texture_name(texture)
                                      << " w " << w << " s " << s << " features " << t.size());
    const cv::Mat expected = reference(a, b, t, p, o);
    ASSERT_TRUE(test::same_bits(expected, run(a, b, t, p, o)));
  }
}

TEST_P(CorrelationBackend, StridedViewsEqualContiguousFrames) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  const cv::Mat big_a = test::make_mat(301, 207, Texture::Natural, seed);
  const cv::Mat big_b = test::make_mat(301, 207, Texture::Natural, seed + 1);
  const cv::Rect view(13, 7, 250, 180);
  const cv::Mat a = big_a(view), b = big_b(view);
  std::vector<cv::Point> t, p;
  random_features(rng, a.size(), 11, 16, 50, t, p);
  CorrelationOptions o;
  o.search_radius = 16;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  ASSERT_TRUE(test::same_bits(reference(a.clone(), b.clone(), t, p, o), run(a, b, t, p, o)));
}

TEST_P(CorrelationBackend, ThreadCountDoesNotChangeBits) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  const cv::Mat a = test::make_mat(640, 480, Texture::Natural, seed);
  cv::Mat b;
  cv::GaussianBlur(a, b, cv::Size(3, 3), 0.7);
  std::vector<cv::Point> t, p;
  random_features(rng, a.size(), 11, 16, 200, t, p);
  CorrelationOptions o;
  o.search_radius = 16;
  const cv::Mat expected = reference(a, b, t, p, o);
  for (int threads : {1, 2, 5}) {
    set_num_threads(threads);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " threads " << threads);
    ASSERT_TRUE(test::same_bits(expected, run(a, b, t, p, o)));
  }
}

TEST_P(CorrelationBackend, EmptyBatchGivesEmptyResult) {
  const cv::Mat a = test::make_mat(64, 64, Texture::Noise, 1);
  const cv::Mat out = run(a, a, {}, {}, {});
  EXPECT_EQ(out.rows, 0);
  EXPECT_TRUE(out.empty());
}

INSTANTIATE_TEST_SUITE_P(Backends, CorrelationBackend,
                         ::testing::ValuesIn(test::accelerated_configs()),
                         [](const ::testing::TestParamInfo<Config>& info) {
                           return info.param.name;
                         });

TEST(CorrelationReference, ScoreIsMoravecsPseudoNormalisedCorrelation) {
  const cv::Mat a = test::make_mat(80, 60, Texture::Natural, 7);
  const cv::Point at(40, 30);
  CorrelationOptions o;
  o.template_size = 7;
  o.search_radius = 3;
  o.backend = Backend::Scalar;
  const cv::Mat surface = correlation_surface(a, a, at, at, o);
  ASSERT_EQ(surface.size(), cv::Size(7, 7));
  EXPECT_EQ(surface.at<float>(3, 3), 1.0f);  // a window against itself
  // One offset by hand in double.
  const int dx = 2, dy = -1;
  double tw = 0, tt = 0, ww = 0;
  for (int v = -3; v <= 3; ++v)
    for (int u = -3; u <= 3; ++u) {
      const double t = a.at<std::uint8_t>(at.y + v, at.x + u),
                   w = a.at<std::uint8_t>(at.y + dy + v, at.x + dx + u);
      tw += t * w;
      tt += t * t;
      ww += w * w;
    }
  EXPECT_EQ(surface.at<float>(dy + 3, dx + 3), static_cast<float>(2 * tw / (tt + ww)));
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 7; ++x) EXPECT_LE(surface.at<float>(y, x), 1.0f);
}

TEST(CorrelationReference, BlackWindowsScoreZero) {
  const cv::Mat black(40, 40, CV_8UC1, cv::Scalar(0));
  CorrelationOptions o;
  o.backend = Backend::Scalar;
  const cv::Mat s = correlation_surface(black, black, {20, 20}, {20, 20}, o);
  EXPECT_EQ(cv::countNonZero(s), 0);
}

TEST(CorrelationErrors, BadArgumentsNameTheProblem) {
  const cv::Mat a = test::make_mat(64, 48, Texture::Noise, 3);
  const auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CorrelationOptions even;
  even.template_size = 10;
  EXPECT_NE(message([&] {
              correlation_surface(a, a, {30, 24}, {30, 24}, even);
            }).find("template_size"),
            std::string::npos);
  CorrelationOptions radius;
  radius.search_radius = 0;
  EXPECT_NE(message([&] {
              correlation_surface(a, a, {30, 24}, {30, 24}, radius);
            }).find("search_radius"),
            std::string::npos);
  EXPECT_NE(message([&] {
              correlation_surface(a, a, {2, 24}, {30, 24});
            }).find("does not fit in prev"),
            std::string::npos);
  EXPECT_NE(message([&] {
              correlation_surface(a, a, {30, 24}, {60, 24});
            }).find("does not fit in curr"),
            std::string::npos);
  const cv::Mat other = test::make_mat(65, 48, Texture::Noise, 3);
  EXPECT_NE(message([&] {
              correlation_surface(a, other, {30, 24}, {30, 24});
            }).find("differ in size"),
            std::string::npos);
  cv::Mat colour;
  cv::cvtColor(a, colour, cv::COLOR_GRAY2BGR);
  EXPECT_NE(message([&] {
              correlation_surface(colour, a, {30, 24}, {30, 24});
            }).find("CV_8UC1"),
            std::string::npos);
  EXPECT_NE(message([&] {
              correlation_surface(cv::Mat(), a, {30, 24}, {30, 24});
            }).find("prev is empty"),
            std::string::npos);
}

}  // namespace
}  // namespace sightline
