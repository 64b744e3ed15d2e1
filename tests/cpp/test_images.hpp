// Seeded OpenCV test images and bit-for-bit comparison of cv::Mat, for the library tests.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../kernels/kernel_test_support.hpp"

namespace sightline::test {

// One seed, one texture list and one bit comparison for every test: the kernel tests' (which use
// no OpenCV) are the definitions, and this header adds the OpenCV images the library tests use.
using kernel_test::kTextures;
using kernel_test::test_seed;
using kernel_test::Texture;
using kernel_test::texture_name;

// An 8-bit cv::Mat of the given texture (drawn with OpenCV, unlike the kernel tests' make_image);
// the same (seed, size, texture) always gives the same pixels.
inline cv::Mat make_mat(int width, int height, Texture texture, std::uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat img(height, width, CV_8UC1);
  switch (texture) {
    case Texture::Noise:
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
          img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(rng());
      break;
    case Texture::Extremes:  // only 0 and 255: the largest gradients and sums
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) img.at<std::uint8_t>(y, x) = (rng() & 1) ? 255 : 0;
      break;
    case Texture::Constant:
      img.setTo(static_cast<int>(rng() % 256));
      break;
    case Texture::Smooth: {
      cv::Mat noise(height, width, CV_32FC1);
      cv::randn(noise, 0, 1);  // OpenCV's RNG, reseeded below for determinism
      cv::RNG cvrng(seed);
      cvrng.fill(noise, cv::RNG::NORMAL, 128, 60);
      cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.5, 2.5, cv::BORDER_REFLECT_101);
      cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
      noise.convertTo(img, CV_8UC1);
      break;
    }
    case Texture::Natural: {  // shapes with edges and corners on a shaded, slightly noisy ground
      cv::Mat f(height, width, CV_32FC1);
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) f.at<float>(y, x) = 60.f + 80.f * x / std::max(1, width);
      std::uniform_int_distribution<int> px(0, std::max(0, width - 1)),
          py(0, std::max(0, height - 1));
      std::uniform_int_distribution<int> grey(0, 255),
          extent(2, std::max(3, std::min(width, height) / 4));
      for (int i = 0; i < 12; ++i) {
        const cv::Point c(px(rng), py(rng));
        if (i % 3 == 0)
          cv::circle(f, c, extent(rng), cv::Scalar(grey(rng)), cv::FILLED, cv::LINE_AA);
        else
          cv::rectangle(f, cv::Rect(c.x, c.y, extent(rng), extent(rng)), cv::Scalar(grey(rng)),
                        cv::FILLED);
      }
      cv::Mat n(height, width, CV_32FC1);
      cv::RNG cvrng(seed + 1);
      cvrng.fill(n, cv::RNG::NORMAL, 0, 4);
      f += n;
      cv::GaussianBlur(f, f, cv::Size(3, 3), 0.8);
      f.convertTo(img, CV_8UC1);
      break;
    }
  }
  return img;
}

// Asserts two float images are identical bit for bit; reports the first mismatch's (x, y) and bits.
inline ::testing::AssertionResult same_bits(const cv::Mat& expected, const cv::Mat& actual) {
  if (expected.size() != actual.size() || expected.type() != actual.type()) {
    return ::testing::AssertionFailure()
           << "size/type differ: expected " << expected.cols << "x" << expected.rows << ", got "
           << actual.cols << "x" << actual.rows;
  }
  CV_Assert(expected.type() == CV_32FC1);
  for (int y = 0; y < expected.rows; ++y) {
    auto row = kernel_test::same_bits(expected.ptr<float>(y), actual.ptr<float>(y),
                                      static_cast<std::size_t>(expected.cols));
    if (!row) return ::testing::AssertionFailure() << "row y=" << y << ": " << row.message();
  }
  return ::testing::AssertionSuccess();
}

}  // namespace sightline::test
