#include "demo_image.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace sightline::cli {

cv::Mat demo_image(int width, int height, std::uint64_t seed) {
  cv::RNG rng(seed);
  // Sky-to-ground shading with fine texture, like the backdrop of a flight video.
  cv::Mat img(height, width, CV_32F);
  for (int y = 0; y < height; ++y) img.row(y).setTo(60.0 + 120.0 * y / std::max(1, height - 1));
  cv::Mat texture(height, width, CV_32F);
  rng.fill(texture, cv::RNG::NORMAL, 0.0, 40.0);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 2.0);
  img += texture;
  img.convertTo(img, CV_8U);

  const int scale = std::max(1, std::min(width, height) / 16);
  auto point = [&] { return cv::Point(rng.uniform(0, width), rng.uniform(0, height)); };
  // Buildings and poles: rectangles of random shade.
  for (int i = 0; i < 14; ++i) {
    const cv::Point a = point();
    const cv::Point b =
        a + cv::Point(rng.uniform(scale / 2, 3 * scale), rng.uniform(scale, 5 * scale));
    cv::rectangle(img, a, b, cv::Scalar(rng.uniform(0, 256)), cv::FILLED, cv::LINE_AA);
  }
  // Irregular shapes with sharp corners.
  for (int i = 0; i < 6; ++i) {
    const cv::Point c = point();
    std::vector<cv::Point> poly;
    for (int j = 0; j < 5; ++j)
      poly.push_back(
          c + cv::Point(rng.uniform(-2 * scale, 2 * scale), rng.uniform(-2 * scale, 2 * scale)));
    cv::fillPoly(img, std::vector{poly}, cv::Scalar(rng.uniform(0, 256)), cv::LINE_AA);
  }
  // Trees: discs, which have edges but no corners.
  for (int i = 0; i < 6; ++i)
    cv::circle(img, point(), rng.uniform(scale / 2, 2 * scale), cv::Scalar(rng.uniform(0, 256)),
               cv::FILLED, cv::LINE_AA);
  // A checkerboard: a grid of ideal corners.
  const int cell = std::max(2, scale / 3);
  const cv::Point origin(width / 2 - 3 * cell, height / 2 - 3 * cell);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c)
      cv::rectangle(img, cv::Rect(origin.x + c * cell, origin.y + r * cell, cell, cell),
                    cv::Scalar((r + c) % 2 ? 230 : 25), cv::FILLED);
  return img;
}

}  // namespace sightline::cli
