// Peak, sub-pixel fit (eqs. 4-6), track() and feature selection.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "photo_images.hpp"
#include "sightline/backend.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"
#include "test_backends.hpp"
#include "test_images.hpp"
#include "vision/subpixel.hpp"

namespace sightline {
namespace {

struct ErrorStats {
  double median = 0, p95 = 0, over_half_pixel = 0, tracked_fraction = 0;
  int tracked = 0, total = 0;
};

// Tracks Harris-selected features of photo-like frames under known sub-pixel shifts.
ErrorStats shift_experiment(SubpixelMethod method, std::uint32_t seed, int frames) {
  std::mt19937 rng(seed);
  std::vector<double> errors;
  ErrorStats st;
  for (int f = 0; f < frames; ++f) {
    const cv::Mat base = test::photo_like(320, 240, seed + f);
    cv::Mat prev;
    base.convertTo(prev, CV_8UC1);
    std::uniform_real_distribution<double> shift(-3.5, 3.5);
    const double dx = shift(rng), dy = shift(rng);
    const cv::Mat curr = test::shifted_8bit(base, dx, dy);
    const std::vector<Feature> features = select_features(harris(prev));
    std::vector<cv::Point2d> points;
    for (const Feature& p : features) points.emplace_back(p.x, p.y);
    TrackOptions o;
    o.subpixel = method;
    const std::vector<TrackResult> results = track(prev, curr, points, {}, o);
    for (std::size_t i = 0; i < results.size(); ++i) {
      ++st.total;
      if (!results[i].ok()) continue;
      ++st.tracked;
      errors.push_back(
          std::hypot(results[i].point.x - points[i].x - dx, results[i].point.y - points[i].y - dy));
    }
  }
  std::sort(errors.begin(), errors.end());
  if (!errors.empty()) {
    st.median = errors[errors.size() / 2];
    st.p95 = errors[errors.size() * 95 / 100];
    st.over_half_pixel = static_cast<double>(std::count_if(errors.begin(), errors.end(),
                                                           [](double e) { return e > 0.5; })) /
                         errors.size();
  }
  st.tracked_fraction = st.total ? static_cast<double>(st.tracked) / st.total : 0;
  return st;
}

std::ostream& operator<<(std::ostream& os, const ErrorStats& s) {
  return os << "median " << s.median << " px, p95 " << s.p95 << " px, >0.5 px "
            << 100 * s.over_half_pixel << "%, tracked " << s.tracked << "/" << s.total << " ("
            << 100 * s.tracked_fraction << "%)";
}

TEST(SubpixelAccuracy, RefinedMeetsTheTargetsUnderBandLimitedShifts) {
  const std::uint32_t seed = test::test_seed();
  const ErrorStats s = shift_experiment(SubpixelMethod::Refined, seed, 12);
  RecordProperty("refined", ::testing::PrintToString(s.median));
  std::cout << "refined:     " << s << "\n";
  SCOPED_TRACE(::testing::Message() << "seed " << seed << ": " << s);
  // Lanczos-3 Lucas-Kanade measured median 0.009-0.011 px, p95 0.021, none over 0.5 px, 99.7-100%
  // kept (the bilinear one it replaced: 0.025-0.067, p95 0.053-0.17, up to 0.5% wrong, 87-98%
  // kept).
  EXPECT_LT(s.median, 0.02);
  EXPECT_LT(s.p95, 0.05);
  EXPECT_LE(s.over_half_pixel, 0.005);
  EXPECT_GE(s.tracked_fraction, 0.95);
}

TEST(SubpixelAccuracy, PapersBiquadraticIsSelectableAndSubPixel) {
  const std::uint32_t seed = test::test_seed();
  const ErrorStats s = shift_experiment(SubpixelMethod::Biquadratic, seed, 12);
  std::cout << "biquadratic: " << s << "\n";
  SCOPED_TRACE(::testing::Message() << "seed " << seed << ": " << s);
  // Pixel locking: sub-pixel, but clearly worse than the refinement.
  EXPECT_LT(s.median, 0.2);
  EXPECT_GE(s.tracked_fraction, 0.85);
}

// The refinement runs features on the library's threads: the same bits at every thread count.
TEST(SubpixelAccuracy, RefinedTracksAreTheSameBitsOnOneAndTwoThreads) {
  const cv::Mat base = test::photo_like(320, 240, test::test_seed());
  cv::Mat prev;
  base.convertTo(prev, CV_8UC1);
  const cv::Mat curr = test::shifted_8bit(base, 1.37, -2.71);
  FeatureOptions f;
  f.min_relative_strength = 0.001;  // the texture's corners too: enough features for several strips
  std::vector<cv::Point2d> points;
  for (const Feature& p : select_features(harris(prev), f))
    points.emplace_back(p.x + 0.25, p.y - 0.125);
  ASSERT_GT(points.size(), 50u);
  set_num_threads(1);
  const auto one = track(prev, curr, points);
  set_num_threads(2);
  const auto two = track(prev, curr, points);
  set_num_threads(0);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].status, two[i].status) << i;
    EXPECT_EQ(std::memcmp(&one[i].point, &two[i].point, sizeof(cv::Point2d)), 0) << i;
  }
}

TEST(QuadricFit, RecoversAnExactQuadricAndItsPeak) {
  // f = 0.9 - 0.05 (x - 0.3)^2 - 0.08 (y + 0.2)^2 + 0.02 (x - 0.3)(y + 0.2)
  float n[9];
  const auto f = [](double x, double y) {
    const double u = x - 0.3, v = y + 0.2;
    return 0.9 - 0.05 * u * u - 0.08 * v * v + 0.02 * u * v;
  };
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x) n[(y + 1) * 3 + (x + 1)] = static_cast<float>(f(x, y));
  const detail::QuadricFit q = detail::fit_quadric(n);
  EXPECT_TRUE(q.maximum);
  EXPECT_NEAR(q.offset.x, 0.3, 1e-5);
  EXPECT_NEAR(q.offset.y, -0.2, 1e-5);
  EXPECT_NEAR(q.d, -0.05, 1e-6);
  EXPECT_NEAR(q.f, -0.08, 1e-6);
  EXPECT_NEAR(q.e, 0.02, 1e-6);
  EXPECT_LT(q.residual, 1e-12);
}

TEST(QuadricFit, ResidualIsTheVarianceOfWhatTheQuadricCannotExplain) {
  float n[9] = {0, 0, 0, 0, 1, 0, 0, 0, 0};  // a spike: no quadric through it
  const detail::QuadricFit q = detail::fit_quadric(n);
  // Projection of the spike onto the 6-dimensional quadric space leaves 9 - 6 = 3 degrees of
  // freedom.
  double model_sum_sq = 0;
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x) {
      const double m = q.a + q.b * x + q.c * y + q.d * x * x + q.e * x * y + q.f * y * y;
      model_sum_sq += (n[(y + 1) * 3 + (x + 1)] - m) * (n[(y + 1) * 3 + (x + 1)] - m);
    }
  EXPECT_NEAR(q.residual, model_sum_sq / 3, 1e-12);
  EXPECT_GT(q.residual, 0.01);
}

// A (2s+1)^2 surface from a function of the offset.
template <class F>
std::vector<float> surface_of(int s, F f) {
  const int side = 2 * s + 1;
  std::vector<float> out(side * side);
  for (int y = -s; y <= s; ++y)
    for (int x = -s; x <= s; ++x) out[(y + s) * side + (x + s)] = static_cast<float>(f(x, y));
  return out;
}

TEST(FindPeak, EveryStatusForItsReason) {
  TrackOptions o;
  o.min_score = 0.5;
  o.max_residual = 1e-3;
  const int s = 4;
  const auto bowl = [](double cx, double cy, double top) {
    return [=](int x, int y) { return top - 0.02 * ((x - cx) * (x - cx) + (y - cy) * (y - cy)); };
  };
  auto r = detail::find_peak(surface_of(s, bowl(1.3, -0.4, 0.95)).data(), s, o);
  EXPECT_EQ(r.status, TrackStatus::Tracked);
  EXPECT_NEAR(r.offset.x, 1.3, 1e-4);
  EXPECT_NEAR(r.offset.y, -0.4, 1e-4);
  EXPECT_EQ(detail::find_peak(surface_of(s, bowl(4.2, 0, 0.95)).data(), s, o).status,
            TrackStatus::PeakOnBorder);
  EXPECT_EQ(detail::find_peak(surface_of(s, bowl(0, 0, 0.3)).data(), s, o).status,
            TrackStatus::LowScore);
  // A centre that is the highest score but a saddle of the fitted quadric (high corners, low
  // sides).
  std::vector<float> saddle((2 * s + 1) * (2 * s + 1), 0.0f);
  const float patch[9] = {0.98f, 0.99f, 0.98f, 0.5f, 1.0f, 0.5f, 0.98f, 0.99f, 0.98f};
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x)
      saddle[(s + y) * (2 * s + 1) + (s + x)] = patch[(y + 1) * 3 + (x + 1)];
  EXPECT_EQ(detail::find_peak(saddle.data(), s, o).status, TrackStatus::NotAMaximum);
  // A checkerboard ripple on a bowl: still a maximum, but the quadric cannot explain the ripple
  // (its residual variance is 16 A^2 * 4/27 = 1.5e-3 for A = 0.025).
  auto rippled = surface_of(s, [&](int x, int y) {
    return bowl(0, 0, 0.95)(x, y) + 0.025 * (((x + y) % 2 == 0) ? 1 : -1);
  });
  EXPECT_EQ(detail::find_peak(rippled.data(), s, o).status, TrackStatus::BadFit);
  // A rival peak outside the 5 x 5 main lobe: Ambiguous when (1 - best) / (1 - second) >
  // max_ambiguity.
  const auto two_peaks = [&](double second_top) {
    return surface_of(s, [=](int x, int y) {
      return std::max(bowl(-1, 0, 0.95)(x, y),
                      bowl(2, 0, second_top)(x, y));  // 3 apart: outside 5 x 5
    });
  };
  TrackOptions a = o;
  a.max_ambiguity = 0.4;
  EXPECT_EQ(detail::find_peak(two_peaks(0.94).data(), s, a).status,
            TrackStatus::Ambiguous);  // 0.05 / 0.06
  EXPECT_EQ(detail::find_peak(two_peaks(0.80).data(), s, a).status,
            TrackStatus::Tracked);  // 0.05 / 0.2
  a.max_ambiguity = 0;
  EXPECT_EQ(detail::find_peak(two_peaks(0.94).data(), s, a).status,
            TrackStatus::Tracked);  // check off
  EXPECT_FALSE(detail::ambiguous(1.0f, 0.5f, 0.4));
  EXPECT_TRUE(detail::ambiguous(1.0f, 1.0f, 0.4));  // equal scores: a ratio of 1
  // Inside the 5 x 5 main lobe nothing counts as a rival.
  auto lobe = surface_of(s, bowl(0, 0, 0.95));
  EXPECT_FLOAT_EQ(detail::second_peak_score(lobe.data(), s, s, s),
                  static_cast<float>(bowl(0, 0, 0.95)(3, 0)));
  // Ties: the first in row-major order wins.
  auto flat = surface_of(s, [](int, int) { return 0.9; });
  EXPECT_EQ(detail::find_peak(flat.data(), s, o).peak, cv::Point(-s, -s));
}

// A camera that yaws by yaw_deg between frames (60 deg horizontal fov): curr is prev warped by the
// rotation homography K R K^-1; truth holds each point's true position in curr.
struct YawPair {
  cv::Mat prev, curr;
  std::vector<cv::Point2d> points, truth;
  cv::Matx33d homography;
};

YawPair yaw_pair(std::uint32_t seed, double yaw_deg, int width = 640, int height = 480) {
  YawPair y;
  const cv::Mat base = test::photo_like(width, height, seed);
  base.convertTo(y.prev, CV_8UC1);
  const double f = (width / 2.0) / std::tan(30 * CV_PI / 180);
  const cv::Matx33d k(f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0, 1);
  const double a = yaw_deg * CV_PI / 180;
  const cv::Matx33d r(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
  y.homography = k * r * k.inv();
  cv::Mat warped;
  cv::warpPerspective(base, warped, cv::Mat(y.homography), base.size(), cv::INTER_CUBIC,
                      cv::BORDER_REFLECT_101);
  warped.convertTo(y.curr, CV_8UC1);
  for (const Feature& p : select_features(harris(y.prev))) {
    y.points.emplace_back(p.x, p.y);
    const cv::Vec3d v = y.homography * cv::Vec3d(p.x, p.y, 1);
    y.truth.emplace_back(v[0] / v[2], v[1] / v[2]);
  }
  return y;
}

// A sin x sin y pattern of period 8 (it also repeats under a (4, 4) shift), shifted by (1.3, -0.6).
struct PeriodicPair {
  cv::Mat prev, curr;
  std::vector<cv::Point2d> points;
};

PeriodicPair periodic_pair() {
  PeriodicPair p;
  cv::Mat pattern(240, 320, CV_32FC1);
  for (int y = 0; y < pattern.rows; ++y)
    for (int x = 0; x < pattern.cols; ++x)
      pattern.at<float>(y, x) =
          static_cast<float>(128 + 50 * std::sin(2 * CV_PI * x / 8) * std::sin(2 * CV_PI * y / 8));
  pattern.convertTo(p.prev, CV_8UC1);
  p.curr = test::shifted_8bit(pattern, 1.3, -0.6);
  for (int y = 40; y < 200; y += 13)
    for (int x = 40; x < 280; x += 17) p.points.emplace_back(x, y);
  return p;
}

class TrackBackend : public test::BackendTest {};

TEST_P(TrackBackend, WrongCorrelationChecksEqualTheScalarBackendsExactly) {
  const YawPair y =
      yaw_pair(1, 1.0);  // wrong correlations under a yaw, half of them predicted right
  std::vector<cv::Point2d> predicted = y.points;
  for (std::size_t i = 0; i < y.points.size(); i += 2) predicted[i] = y.truth[i];
  const PeriodicPair p = periodic_pair();  // ambiguous everywhere
  struct Pair {
    const cv::Mat &prev, &curr;
    const std::vector<cv::Point2d>&points, &predicted;
  };
  for (const auto& [ambiguity, forward_backward] : {std::pair{0.4, 1.0}, {0.0, 1.0}, {0.4, 0.0}}) {
    int rejected = 0;
    for (const Pair& frames :
         {Pair{y.prev, y.curr, y.points, predicted}, Pair{p.prev, p.curr, p.points, p.points}}) {
      TrackOptions o;
      o.max_ambiguity = ambiguity;
      o.max_forward_backward = forward_backward;
      o.backend = Backend::Scalar;
      const auto expected = track(frames.prev, frames.curr, frames.points, frames.predicted, o);
      o.backend = GetParam().backend;
      const auto actual = track(frames.prev, frames.curr, frames.points, frames.predicted, o);
      ASSERT_EQ(actual.size(), expected.size());
      for (std::size_t i = 0; i < actual.size(); ++i) {
        SCOPED_TRACE(::testing::Message() << "feature " << i << " ambiguity " << ambiguity << " fb "
                                          << forward_backward);
        rejected += expected[i].status == TrackStatus::Ambiguous ||
                    expected[i].status == TrackStatus::Inconsistent;
        EXPECT_EQ(actual[i].status, expected[i].status);
        EXPECT_EQ(actual[i].score, expected[i].score);
        EXPECT_EQ(std::memcmp(&actual[i].point, &expected[i].point, sizeof(cv::Point2d)), 0);
        EXPECT_EQ(actual[i].residual, expected[i].residual);
      }
    }
    EXPECT_GT(rejected, 0) << "the checks were exercised";
  }
}

TEST_P(TrackBackend, TracksEqualTheScalarBackendsExactly) {
  const std::uint32_t seed = test::test_seed();
  const cv::Mat base = test::photo_like(320, 240, seed);
  cv::Mat prev;
  base.convertTo(prev, CV_8UC1);
  const cv::Mat curr = test::shifted_8bit(base, 1.7, -2.2);
  std::vector<cv::Point2d> points;
  for (const Feature& f : select_features(harris(prev))) points.emplace_back(f.x + 0.25, f.y - 0.5);
  points.emplace_back(2, 2);     // template does not fit
  points.emplace_back(NAN, 10);  // invalid
  for (SubpixelMethod method : {SubpixelMethod::Biquadratic, SubpixelMethod::Refined}) {
    TrackOptions o;
    o.subpixel = method;
    o.backend = Backend::Scalar;
    const auto expected = track(prev, curr, points, {}, o);
    o.backend = GetParam().backend;
    const auto actual = track(prev, curr, points, {}, o);
    ASSERT_EQ(actual.size(), expected.size());
    for (std::size_t i = 0; i < actual.size(); ++i) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " feature " << i);
      EXPECT_EQ(actual[i].status, expected[i].status);
      EXPECT_EQ(actual[i].score, expected[i].score);
      EXPECT_EQ(std::memcmp(&actual[i].point, &expected[i].point, sizeof(cv::Point2d)), 0)
          << actual[i].point << " vs " << expected[i].point;
      EXPECT_EQ(actual[i].residual, expected[i].residual);
    }
    EXPECT_EQ(actual[actual.size() - 2].status, TrackStatus::OutOfImage);
    EXPECT_EQ(actual.back().status, TrackStatus::InvalidInput);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, TrackBackend, ::testing::ValuesIn(test::accelerated_configs()),
                         [](const ::testing::TestParamInfo<test::Config>& info) {
                           return info.param.name;
                         });

TEST(Track, FollowsAPredictionAndKeepsRejectedPointsInPlace) {
  const cv::Mat base = test::photo_like(320, 240, 11);
  cv::Mat prev;
  base.convertTo(prev, CV_8UC1);
  const cv::Mat curr = test::shifted_8bit(base, 12.4, -9.6);  // beyond the default radius of 8
  std::vector<cv::Point2d> points, predicted;
  for (const Feature& f : select_features(harris(prev))) {
    if (f.x < 40 || f.y < 40 || f.x > 280 || f.y > 200) continue;
    points.emplace_back(f.x, f.y);
    predicted.emplace_back(f.x + 12, f.y - 10);
  }
  ASSERT_GE(points.size(), 10u);
  const auto with = track(prev, curr, points, predicted);
  int ok = 0;
  for (std::size_t i = 0; i < with.size(); ++i) {
    if (!with[i].ok()) {
      EXPECT_EQ(with[i].point, points[i]);  // never silently moved
      continue;
    }
    ++ok;
    EXPECT_NEAR(with[i].point.x - points[i].x, 12.4, 0.3);
    EXPECT_NEAR(with[i].point.y - points[i].y, -9.6, 0.3);
  }
  EXPECT_GT(ok, static_cast<int>(0.8 * points.size()));
  // Without the prediction the true match lies outside the search area: nothing may be "tracked"
  // there.
  int wrongly_tracked = 0;
  for (const TrackResult& r : track(prev, curr, points)) wrongly_tracked += r.ok();
  EXPECT_LT(wrongly_tracked, static_cast<int>(0.1 * points.size()));
}

TEST(Track, BadInputIsAClearError) {
  const cv::Mat a = test::make_mat(64, 48, test::Texture::Noise, 1);
  const std::vector<cv::Point2d> pts = {{30, 20}};
  const std::vector<cv::Point2d> two = {{30, 20}, {31, 21}};
  EXPECT_THROW(track(a, test::make_mat(65, 48, test::Texture::Noise, 1), pts), Error);
  EXPECT_THROW(track(a, a, pts, two), Error);
  TrackOptions even;
  even.template_size = 4;
  EXPECT_THROW(track(a, a, pts, {}, even), Error);
  TrackOptions nan_score;
  nan_score.min_score = NAN;
  EXPECT_THROW(track(a, a, pts, {}, nan_score), Error);
  EXPECT_TRUE(track(a, a, {}).empty());
  TrackOptions bad_ambiguity;
  bad_ambiguity.max_ambiguity = -0.1;
  EXPECT_THROW(track(a, a, pts, {}, bad_ambiguity), Error);
  TrackOptions bad_fb;
  bad_fb.max_forward_backward = NAN;
  EXPECT_THROW(track(a, a, pts, {}, bad_fb), Error);
}

// The reference paper's main error: a camera yawing 1 deg moves every feature ~10 px, beyond the
// search radius of 8, so every match the identity prediction finds is wrong.
TEST(Track, RejectsTheWrongCorrelationsOfAYawBeyondTheSearchArea) {
  const YawPair y = yaw_pair(1, 1.0);
  ASSERT_GE(y.points.size(), 40u);
  const auto worst_error = [&](const std::vector<TrackResult>& results, int& tracked) {
    double worst = 0;
    tracked = 0;
    for (std::size_t i = 0; i < results.size(); ++i) {
      if (!results[i].ok()) continue;
      ++tracked;
      worst = std::max(worst, cv::norm(results[i].point - y.truth[i]));
    }
    return worst;
  };
  TrackOptions off;
  off.max_ambiguity = 0;
  off.max_forward_backward = 0;
  int tracked_off = 0, tracked_on = 0;
  EXPECT_GE(worst_error(track(y.prev, y.curr, y.points, {}, off), tracked_off), 5.0)
      << "without the checks, wrong correlations come back tracked";
  EXPECT_GT(tracked_off, 0);
  EXPECT_LE(worst_error(track(y.prev, y.curr, y.points), tracked_on), 1.0)
      << tracked_on << " tracked";
  // Each check alone catches some of them.
  for (const auto& [ambiguity, forward_backward] : {std::pair{0.4, 0.0}, {0.0, 1.0}}) {
    TrackOptions one = off;
    one.max_ambiguity = ambiguity;
    one.max_forward_backward = forward_backward;
    int tracked = 0;
    worst_error(track(y.prev, y.curr, y.points, {}, one), tracked);
    EXPECT_LT(tracked, tracked_off) << "ambiguity " << ambiguity << " fb " << forward_backward;
  }
  // With the right prediction the same frames track, and the checks keep nearly all of it.
  std::vector<cv::Point2d> predicted;
  for (const cv::Point2d& t : y.truth)
    predicted.emplace_back(std::round(t.x) + 0.3, std::round(t.y) - 0.2);
  int right_off = 0, right_on = 0;
  worst_error(track(y.prev, y.curr, y.points, predicted, off), right_off);
  EXPECT_LE(worst_error(track(y.prev, y.curr, y.points, predicted), right_on), 1.0);
  EXPECT_GE(right_on, right_off - std::max(1, right_off / 50)) << right_on << " of " << right_off;
}

// A periodic texture: every match has a rival one period away.
TEST(Track, ARepetitivePatternIsAmbiguous) {
  const PeriodicPair pair = periodic_pair();
  const cv::Mat &prev = pair.prev, &curr = pair.curr;
  const std::vector<cv::Point2d>& points = pair.points;
  // The pattern repeats under a shift of (4, 4) too, so with no checks the search picks a copy.
  TrackOptions off;
  off.max_ambiguity = 0;
  off.max_forward_backward = 0;
  const auto results_off = track(prev, curr, points, {}, off);
  int tracked_off = 0, wrong_off = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    tracked_off += results_off[i].ok();
    wrong_off += results_off[i].ok() && std::hypot(results_off[i].point.x - points[i].x - 1.3,
                                                   results_off[i].point.y - points[i].y + 0.6) > 1;
  }
  EXPECT_GE(tracked_off, static_cast<int>(0.9 * points.size()));
  EXPECT_GT(wrong_off, 0) << "the old failure";
  TrackOptions ambiguity_only = off;
  ambiguity_only.max_ambiguity = TrackOptions{}.max_ambiguity;
  int ambiguous = 0;
  for (const TrackResult& r : track(prev, curr, points, {}, ambiguity_only))
    ambiguous += r.status == TrackStatus::Ambiguous;
  EXPECT_GE(ambiguous, static_cast<int>(0.9 * points.size()));
  int tracked = 0;
  for (const TrackResult& r : track(prev, curr, points)) tracked += r.ok();
  EXPECT_EQ(tracked, 0);
}

// Correct tracks under pure translation: the checks lose very few. The checks reject a correct
// match where the image itself is ambiguous (a second peak within max_ambiguity of the best), which
// happens to 0.6% of the correct tracks on average. Over 24 frames (some 1 300 correct tracks) the
// share lost has a standard deviation of 0.28 points across seeds, so 2% lies 5 of them above the
// mean: 200 seeds lost at most 1.5%. (Over 8 frames the spread was too wide: 1 seed in 70 failed.)
TEST(Track, TheChecksKeepCorrectTracksOfATranslation) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> shift(-3.5, 3.5);
  int kept = 0, correct = 0;
  TrackOptions off;
  off.max_ambiguity = 0;
  off.max_forward_backward = 0;
  for (int f = 0; f < 24; ++f) {
    const cv::Mat base = test::photo_like(320, 240, seed + 100 + f);
    cv::Mat prev;
    base.convertTo(prev, CV_8UC1);
    const double dx = shift(rng), dy = shift(rng);
    const cv::Mat curr = test::shifted_8bit(base, dx, dy);
    std::vector<cv::Point2d> points;
    for (const Feature& p : select_features(harris(prev))) points.emplace_back(p.x, p.y);
    const auto without = track(prev, curr, points, {}, off), with = track(prev, curr, points);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!without[i].ok() || std::hypot(without[i].point.x - points[i].x - dx,
                                         without[i].point.y - points[i].y - dy) > 1)
        continue;
      ++correct;
      kept += with[i].ok();
      if (with[i].ok()) {
        EXPECT_EQ(with[i].point, without[i].point) << "the checks never move a track";
      }
    }
  }
  std::printf("seed %u: the checks kept %d of %d correct tracks\n", seed, kept, correct);
  SCOPED_TRACE(::testing::Message() << "seed " << seed << ": kept " << kept << " of " << correct);
  ASSERT_GT(correct, 900);
  EXPECT_GE(kept, 0.98 * correct);
}

// The paper's selection, literally: repeatedly take the strongest remaining local maximum and zero
// its neighbourhood. O(n^2), for checking the fast one.
std::vector<Feature> naive_selection(const cv::Mat& r, const FeatureOptions& o) {
  double peak = 0;
  const cv::Rect inner(o.margin, o.margin, r.cols - 2 * o.margin, r.rows - 2 * o.margin);
  cv::minMaxLoc(r(inner), nullptr, &peak);
  const double threshold = std::max({o.min_strength, o.min_relative_strength * peak, 0.0});
  std::vector<Feature> candidates;
  for (int y = inner.y; y < inner.y + inner.height; ++y)
    for (int x = inner.x; x < inner.x + inner.width; ++x) {
      const float v = r.at<float>(y, x);
      if (!(v > 0) || v < threshold) continue;
      bool is_max = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || xx < 0 || yy >= r.rows || xx >= r.cols) continue;
          const float w = r.at<float>(yy, xx);
          const bool earlier = dy < 0 || (dy == 0 && dx < 0);
          if (earlier ? w >= v : w > v) is_max = false;
        }
      if (is_max) candidates.push_back({x, y, v});
    }
  std::vector<Feature> picked;
  std::vector<bool> taken(candidates.size(), false);
  while (static_cast<int>(picked.size()) < o.max_features) {
    int best = -1;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (taken[i]) continue;
      const Feature& c = candidates[i];
      if (best < 0 || c.strength > candidates[best].strength ||
          (c.strength == candidates[best].strength &&
           (c.y < candidates[best].y || (c.y == candidates[best].y && c.x < candidates[best].x))))
        best = static_cast<int>(i);
    }
    if (best < 0) break;
    const Feature b = candidates[best];
    picked.push_back(b);
    for (std::size_t i = 0; i < candidates.size(); ++i)
      if (std::max(std::abs(candidates[i].x - b.x), std::abs(candidates[i].y - b.y)) <=
          o.min_distance)
        taken[i] = true;
  }
  return picked;
}

TEST(SelectFeatures, EqualsThePapersGreedySuppression) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int round = 0; round < 6; ++round) {
    const cv::Mat img =
        test::make_mat(std::uniform_int_distribution<int>(40, 300)(rng),
                       std::uniform_int_distribution<int>(40, 200)(rng),
                       round % 2 ? test::Texture::Natural : test::Texture::Noise, seed + round);
    FeatureOptions o;
    o.max_features = std::uniform_int_distribution<int>(1, 300)(rng);
    o.min_distance = std::uniform_int_distribution<int>(1, 12)(rng);
    o.margin = std::uniform_int_distribution<int>(0, 15)(rng);
    const cv::Mat r = harris(img);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " round " << round);
    const auto fast = select_features(r, o), slow = naive_selection(r, o);
    ASSERT_EQ(fast.size(), slow.size());
    for (std::size_t i = 0; i < fast.size(); ++i) {
      EXPECT_EQ(fast[i].x, slow[i].x);
      EXPECT_EQ(fast[i].y, slow[i].y);
      EXPECT_EQ(fast[i].strength, slow[i].strength);
    }
  }
}

TEST(SelectFeatures, RespectsRoiMarginDistanceAndEpipoleWeighting) {
  const cv::Mat img = test::make_mat(320, 240, test::Texture::Natural, 5);
  const cv::Mat r = harris(img);
  FeatureOptions o;
  o.roi = Rect{80, 60, 160, 120};
  o.min_distance = 6;
  const auto inside = select_features(r, o);
  ASSERT_FALSE(inside.empty());
  for (const Feature& f : inside) {
    EXPECT_TRUE(f.x >= 80 && f.x < 240 && f.y >= 60 && f.y < 180);
    EXPECT_EQ(f.strength, r.at<float>(f.y, f.x));
  }
  for (std::size_t i = 0; i < inside.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GT(std::max(std::abs(inside[i].x - inside[j].x), std::abs(inside[i].y - inside[j].y)),
                6);
  // Full weighting: strength falls to zero at the epipole, so nothing is chosen right beside it.
  FeatureOptions e;
  e.epipole = cv::Point2d(160, 120);
  e.epipole_weight = 1.0;
  const auto weighted = select_features(r, e);
  ASSERT_FALSE(weighted.empty());
  const double d_max = std::hypot(160, 120);
  for (const Feature& f : weighted) {
    const double d = std::hypot(f.x - 160.0, f.y - 120.0);
    EXPECT_FLOAT_EQ(f.strength, static_cast<float>(r.at<float>(f.y, f.x) * (d / d_max)));
  }
  EXPECT_TRUE(select_features(r,
                              [] {
                                FeatureOptions f;
                                f.max_features = 0;
                                return f;
                              }())
                  .empty());
}

TEST(SelectFeatures, BadInputIsAClearError) {
  const cv::Mat r = harris(test::make_mat(64, 48, test::Texture::Noise, 1));
  EXPECT_THROW(select_features(cv::Mat()), Error);
  EXPECT_THROW(select_features(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))), Error);
  cv::Mat bad = r.clone();
  bad.at<float>(3, 3) = NAN;
  EXPECT_THROW(select_features(bad), Error);
  EXPECT_THROW(select_features(r,
                               [] {
                                 FeatureOptions f;
                                 f.min_distance = 0;
                                 return f;
                               }()),
               Error);
  FeatureOptions roi;
  roi.roi = Rect{50, 40, 30, 30};
  EXPECT_THROW(select_features(r, roi), Error);
  FeatureOptions w;
  w.epipole_weight = 2;
  EXPECT_THROW(select_features(r, w), Error);
}

// A camera panning over a photo-like scene: frame k is the scene shifted by k * step.
std::vector<cv::Mat> panning(cv::Point2d step, int frames, std::uint32_t seed) {
  const cv::Mat scene = test::photo_like(480, 360, seed);
  std::vector<cv::Mat> out;
  for (int k = 0; k < frames; ++k)
    out.push_back(
        test::shifted_8bit(scene, k * step.x, k * step.y)(cv::Rect(80, 60, 320, 240)).clone());
  return out;
}

TEST(Tracker, FollowsAPanDropsWhatLeavesAndTopsUp) {
  const cv::Point2d step(2.3, -1.1);
  const auto frames = panning(step, 12, 21);
  TrackerOptions o;
  o.target_count = 80;
  o.features.min_relative_strength = 0.001;  // the texture's corners, not just the shapes'
  Tracker tracker(o);
  tracker.update(frames[0]);
  ASSERT_EQ(tracker.tracks().size(), 80u);
  int lost_out_of_image = 0, max_id = -1;
  std::vector<double> step_errors;
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const auto& tracks = tracker.update(frames[k]);
    EXPECT_EQ(tracks.size(), 80u) << "topped up to the target";
    for (const LostTrack& l : tracker.lost())
      lost_out_of_image += l.status == TrackStatus::OutOfImage;
    for (const Track& t : tracks) {
      EXPECT_EQ(t.window.size(), cv::Size(11, 11));
      max_id = std::max(max_id, t.id);
      if (t.age == 0) continue;
      // Each step of the history moves by the pan (within the tracker's accuracy).
      const cv::Point2d d = t.history.back() - t.history[t.history.size() - 2];
      step_errors.push_back(std::hypot(d.x - step.x, d.y - step.y));
    }
  }
  ASSERT_GT(step_errors.size(), 500u);
  std::sort(step_errors.begin(), step_errors.end());
  EXPECT_LT(step_errors[step_errors.size() / 2], 0.06);
  EXPECT_LT(step_errors[step_errors.size() * 99 / 100], 0.5);
  EXPECT_GT(lost_out_of_image, 0) << "the pan moves features out of the frame";
  EXPECT_GT(max_id, 80) << "new features were added";
  std::vector<int> ids;
  for (const Track& t : tracker.tracks()) ids.push_back(t.id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << "ids are unique";
}

// The frame call's top-up equals the separate calls: the new tracks of each update are the first
// picks of select_features(harris(frame)) that lie more than min_distance from the tracks kept and
// the picks before them, in that order. From the second frame on the Tracker selects through its
// hint; at frame 6 the contrast drops to a sixth (strengths to 1/1300), so the hint is far too high
// there and the selection starts over from every candidate, and at frame 7 it rises again.
TEST(Tracker, TopUpEqualsTheSeparateCalls) {
  auto frames = panning(cv::Point2d(1.7, -0.6), 10, 33);
  frames[6].convertTo(frames[6], -1, 1.0 / 6, 20);
  for (Backend backend : {Backend::Scalar, Backend::Simd}) {
    TrackerOptions o;
    o.target_count = 90;
    o.features.min_relative_strength = 1e-4;
    o.tracking.backend = backend;
    Tracker tracker(o);
    int topped_up = 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const std::vector<Track>& tracks = tracker.update(frames[k]);
      HarrisOptions h = o.harris;
      h.backend = backend;
      FeatureOptions f = o.features;
      f.max_features = o.target_count;
      f.backend = backend;
      const std::vector<Feature> picks = select_features(harris(frames[k], h), f);
      std::vector<cv::Point2d> taken, added;
      for (const Track& t : tracks) (t.age > 0 ? taken : added).push_back(t.position());
      const std::size_t wanted = static_cast<std::size_t>(o.target_count) - taken.size();
      std::vector<cv::Point2d> expected;
      for (const Feature& c : picks) {
        if (expected.size() == wanted) break;
        const auto beside = [&](const cv::Point2d& p) {
          return std::max(std::abs(p.x - c.x), std::abs(p.y - c.y)) <= f.min_distance;
        };
        if (std::any_of(taken.begin(), taken.end(), beside) ||
            std::any_of(expected.begin(), expected.end(), beside))
          continue;
        expected.emplace_back(c.x, c.y);
      }
      SCOPED_TRACE(::testing::Message() << backend_name(backend) << " frame " << k << ": "
                                        << taken.size() << " tracks kept");
      ASSERT_EQ(added, expected);
      topped_up += !added.empty();
    }
    EXPECT_GE(topped_up, 5) << "the top-up ran on most frames";
  }
}

// Steady sub-pixel motion followed frame after frame: each frame's sub-pixel error must not add up
// (the frame-to-frame matches alone drifted 0.3 px refined, 1-2 px biquadratic, in 30 frames).
double median_drift(SubpixelMethod method, const cv::Point2d& step, int frames, std::uint32_t seed,
                    int& started, int& survivors,
                    double max_key_correction = TrackerOptions{}.max_key_correction) {
  const auto sequence = panning(step, frames + 1, seed);
  TrackerOptions o;
  o.tracking.subpixel = method;
  o.max_key_correction = max_key_correction;
  o.target_count = 100;
  // The texture's corners, not just the shapes': at 0.001 (OpenCV's qualityLevel scale) some seeds'
  // scenes gave only 54-75 of the 100 tracks asked (4% of seeds); 1e-4 is the closed loop's
  // threshold.
  o.features.min_relative_strength = 1e-4;
  Tracker tracker(o);
  tracker.update(sequence[0]);
  std::map<int, cv::Point2d> start;
  for (const Track& t : tracker.tracks()) start[t.id] = t.position();
  started = static_cast<int>(start.size());
  for (int k = 1; k <= frames; ++k) tracker.update(sequence[k]);
  std::vector<double> errors;
  for (const Track& t : tracker.tracks()) {
    const auto it = start.find(t.id);
    if (it == start.end()) continue;
    const cv::Point2d e = t.position() - it->second - frames * step;
    errors.push_back(std::hypot(e.x, e.y));
  }
  survivors = static_cast<int>(errors.size());
  if (errors.empty()) return INFINITY;
  std::sort(errors.begin(), errors.end());
  return errors[errors.size() / 2];
}

TEST(Tracker, SteadySubpixelMotionDoesNotDrift) {
  const std::uint32_t seed = test::test_seed();
  const cv::Point2d step(0.37, -0.23);
  int started = 0, survivors = 0;
  const double refined = median_drift(SubpixelMethod::Refined, step, 30, seed, started, survivors);
  std::cout << "refined: median error after 30 frames " << refined << " px, " << survivors << " of "
            << started << " tracks\n";
  EXPECT_LT(refined, 0.05) << "seed " << seed;
  EXPECT_GE(started, 80) << "seed " << seed;
  EXPECT_GE(survivors, 0.7 * started) << "seed " << seed;
  const double biquadratic =
      median_drift(SubpixelMethod::Biquadratic, step, 30, seed, started, survivors);
  std::cout << "biquadratic: median error after 30 frames " << biquadratic << " px, " << survivors
            << " of " << started << " tracks\n";
  EXPECT_LT(biquadratic, 0.2) << "seed " << seed
                              << ": the paper's method is worse, but bounded too";
  EXPECT_GE(survivors, 0.5 * started) << "seed " << seed;
}

// The key template's corrections are what stop the drift: allowed none (max_key_correction 0),
// every track is re-keyed at each match and drifts as the frame-to-frame matches do.
TEST(Tracker, KeyCorrectionsStopTheDriftAndTheirLimitIsChecked) {
  const std::uint32_t seed = test::test_seed();
  const cv::Point2d step(0.37, -0.23);
  int started = 0, survivors = 0;
  const double keyed = median_drift(SubpixelMethod::Refined, step, 30, seed, started, survivors);
  const double unkeyed =
      median_drift(SubpixelMethod::Refined, step, 30, seed, started, survivors, 0.0);
  std::printf(
      "seed %u: median error after 30 frames %.4f px with key corrections, %.4f px without\n", seed,
      keyed, unkeyed);
  EXPECT_GT(unkeyed, 3 * keyed) << "seed " << seed;
  for (const double bad : {-0.1, 2.5, std::nan("")}) {
    TrackerOptions o;
    o.max_key_correction = bad;
    try {
      Tracker t(o);
      ADD_FAILURE() << "max_key_correction " << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("Tracker: max_key_correction must be in [0, 2], got "),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(Tracker, AHomographyKeepsTheSearchSmallForLargeMotion) {
  const cv::Point2d step(13.0, 6.5);  // beyond the search radius of 8
  const auto frames = panning(step, 5, 8);
  TrackerOptions o;
  o.target_count = 60;
  Tracker with(o), without(o);
  with.update(frames[0]);
  without.update(frames[0]);
  const cv::Matx33d h(1, 0, step.x, 0, 1, step.y, 0, 0, 1);
  std::size_t kept_with = 0, kept_without = 0;
  for (std::size_t k = 1; k < frames.size(); ++k) {
    with.update(frames[k], h);
    without.update(frames[k]);
    for (const Track& t : with.tracks()) kept_with += t.age > 0;
    for (const Track& t : without.tracks()) kept_without += t.age > 0;
  }
  EXPECT_GT(kept_with, 4 * kept_without + 20);
}

TEST(Tracker, BadInputIsAClearError) {
  Tracker tracker;
  EXPECT_THROW(tracker.update(cv::Mat()), Error);
  const cv::Mat a = test::make_mat(64, 48, test::Texture::Natural, 1);
  tracker.update(a);
  EXPECT_THROW(tracker.update(test::make_mat(65, 48, test::Texture::Natural, 1)), Error);
  EXPECT_THROW(tracker.update(a, cv::Matx33d(NAN, 0, 0, 0, 1, 0, 0, 0, 1)), Error);
  const std::vector<cv::Point2d> none;
  if (!tracker.tracks().empty()) {
    EXPECT_THROW(tracker.update(a, none), Error);
  }
  TrackerOptions bad;
  bad.max_history = 0;
  EXPECT_THROW(Tracker{bad}, Error);
}

}  // namespace
}  // namespace sightline
