// What every benchmark shares: the seeded test image, the scalar reference, and the output checks
// each benchmark runs once before it times.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/harris.hpp"

namespace sightline::bench {

inline constexpr std::uint64_t kImageSeed = 20240611;

// A deterministic image that looks natural to a corner detector: smooth clutter (blurred noise at
// two scales), flat shapes with hard edges and corners (rectangles, polygons, discs, lines), then a
// light blur and fine sensor-like noise. OpenCV's 8-bit GaussianBlur is bit-exact, so the same seed
// gives the same pixels on every machine.
inline cv::Mat make_test_image(int width, int height, std::uint64_t seed = kImageSeed) {
  cv::RNG rng(seed);
  const cv::Size size(width, height);

  cv::Mat coarse(size, CV_8UC1), fine(size, CV_8UC1);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  rng.fill(fine, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(coarse, coarse, cv::Size(0, 0), 8.0);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.5);
  cv::Mat image;
  cv::addWeighted(coarse, 0.7, fine, 0.3, 0.0, image);
  cv::normalize(image, image, 40, 215, cv::NORM_MINMAX);

  // One draw per statement: the order in which a call's arguments are evaluated is unspecified (GCC
  // and clang differ), and the image must not depend on the compiler.
  const auto point = [&rng](int x_lo, int x_hi, int y_lo, int y_hi) {
    const int x = rng.uniform(x_lo, x_hi);
    const int y = rng.uniform(y_lo, y_hi);
    return cv::Point(x, y);
  };
  const int scale = std::max(1, std::min(width, height) / 16);
  const int shapes = width * height / 4000;
  for (int i = 0; i < shapes; ++i) {
    const cv::Point centre = point(0, width, 0, height);
    const cv::Scalar grey(rng.uniform(0, 256));
    switch (rng.uniform(0, 4)) {
      case 0: {
        const cv::Point corner = centre + point(4, scale, 4, scale);
        cv::rectangle(image, centre, corner, grey, cv::FILLED);
        break;
      }
      case 1: {
        cv::Point points[5];
        const int n = rng.uniform(3, 6);
        for (int p = 0; p < n; ++p) {
          points[p] = centre + point(-scale, scale, -scale, scale);
        }
        cv::fillConvexPoly(image, points, n, grey);
        break;
      }
      case 2:
        cv::circle(image, centre, rng.uniform(3, scale / 2 + 4), grey, cv::FILLED);
        break;
      default: {
        const cv::Point end = centre + point(-scale, scale, -scale, scale);
        cv::line(image, centre, end, grey, rng.uniform(1, 4));
        break;
      }
    }
  }
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.0);
  cv::Mat noise(size, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 9);
  cv::add(image, noise, image);
  return image;
}

// The image of one benchmark size and its scalar-backend response, computed once per size.
struct Case {
  cv::Mat image;
  cv::Mat reference;  // CV_32FC1, Backend::Scalar
  double max_abs = 0;
};

inline const Case& test_case(int width, int height) {
  static std::map<std::pair<int, int>, Case> cases;
  auto it = cases.find({width, height});
  if (it == cases.end()) {
    Case c;
    c.image = make_test_image(width, height);
    HarrisOptions options;
    options.backend = Backend::Scalar;
    c.reference = harris(c.image, options);
    cv::minMaxLoc(cv::abs(c.reference), nullptr, &c.max_abs);
    it = cases.emplace(std::make_pair(width, height), std::move(c)).first;
  }
  return it->second;
}

// "" when `actual` equals the reference bit for bit, else where and how it differs.
inline std::string check_bit_exact(const Case& c, const cv::Mat& actual) {
  if (actual.size() != c.reference.size() || actual.type() != c.reference.type()) {
    return "output is " + std::to_string(actual.cols) + "x" + std::to_string(actual.rows) + " " +
           cv::typeToString(actual.type()) + ", expected " + std::to_string(c.reference.cols) +
           "x" + std::to_string(c.reference.rows) + " CV_32FC1";
  }
  const std::size_t row_bytes = static_cast<std::size_t>(actual.cols) * sizeof(float);
  for (int y = 0; y < actual.rows; ++y) {
    if (std::memcmp(actual.ptr(y), c.reference.ptr(y), row_bytes) == 0) continue;
    for (int x = 0; x < actual.cols; ++x) {
      const float a = actual.at<float>(y, x), r = c.reference.at<float>(y, x);
      if (std::memcmp(&a, &r, sizeof(float)) != 0) {
        return "not bit-exact with the scalar reference at (x=" + std::to_string(x) +
               ", y=" + std::to_string(y) + "): " + std::to_string(a) + " vs " + std::to_string(r);
      }
    }
  }
  return {};
}

// "" when every value of `actual` is within `relative` * max|R| of the reference (OpenCV's own
// Harris is not bit-exact with ours: it sums in float).
inline std::string check_near(const Case& c, const cv::Mat& actual, double relative = 1e-5) {
  if (actual.size() != c.reference.size() || actual.type() != c.reference.type()) {
    return "output has the wrong size or type: " + cv::typeToString(actual.type());
  }
  if (!cv::checkRange(actual)) return "output contains NaN or infinity";
  const double tolerance = relative * c.max_abs;
  cv::Mat diff;
  cv::absdiff(actual, c.reference, diff);
  double worst = 0;
  cv::Point where;
  cv::minMaxLoc(diff, nullptr, &worst, nullptr, &where);
  if (!(worst <= tolerance)) {  // also catches NaN
    return "differs from the scalar reference by " + std::to_string(worst) +
           " at (x=" + std::to_string(where.x) + ", y=" + std::to_string(where.y) +
           "), tolerance " + std::to_string(tolerance);
  }
  return {};
}

}  // namespace sightline::bench
