// Photograph-like test images and exact band-limited sub-pixel shifts of them, for the tracker.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace sightline::test {

// A float image with a photograph's statistics: 1/f-like multi-octave texture, shaded ground, and
// hard-edged shapes, softened by a lens-like blur (so it is band-limited before any shift).
inline cv::Mat photo_like(int width, int height, std::uint32_t seed) {
  cv::RNG rng(seed);
  cv::Mat f(height, width, CV_32FC1, cv::Scalar(0));
  for (int octave = 0; octave < 6; ++octave) {
    const int step = 1 << octave;
    cv::Mat small(std::max(2, height / step + 2), std::max(2, width / step + 2), CV_32FC1);
    rng.fill(small, cv::RNG::NORMAL, 0, 9.0 * step / 4.0 + 4.0);
    cv::Mat up;
    cv::resize(small, up, cv::Size(small.cols * step, small.rows * step), 0, 0, cv::INTER_CUBIC);
    f += up(cv::Rect(0, 0, width, height));
  }
  f += 110;
  // Every draw is its own statement: the order of a call's arguments is unspecified, and GCC and
  // clang differ, so two draws in one call gave each compiler a different image. The order is the
  // one GCC used (right to left), which the tests' figures were measured on.
  for (int i = 0; i < 40; ++i) {
    const int cy = rng.uniform(0, height);
    const int cx = rng.uniform(0, width);
    const cv::Point c(cx, cy);
    const cv::Scalar grey(rng.uniform(20, 235));
    if (i % 4 == 0) {
      cv::circle(f, c, rng.uniform(4, 30), grey, cv::FILLED, cv::LINE_AA);
    } else {
      const int h = rng.uniform(5, 60);
      const int w = rng.uniform(5, 60);
      cv::rectangle(f, cv::Rect(c.x, c.y, w, h), grey, cv::FILLED, cv::LINE_AA);
    }
  }
  cv::GaussianBlur(f, f, cv::Size(0, 0), 1.0);
  return f;
}

// img shifted by (dx, dy) exactly for a band-limited periodic signal (a phase ramp in the Fourier
// domain), then rounded to 8 bits: curr(x, y) = img(x - dx, y - dy).
inline cv::Mat shifted_8bit(const cv::Mat& img, double dx, double dy) {
  cv::Mat spectrum;
  cv::dft(img, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const int w = img.cols, h = img.rows;
  for (int v = 0; v < h; ++v) {
    const double fy = (v <= h / 2 ? v : v - h) / static_cast<double>(h);
    auto* row = spectrum.ptr<cv::Vec2f>(v);
    for (int u = 0; u < w; ++u) {
      const double fx = (u <= w / 2 ? u : u - w) / static_cast<double>(w);
      const double phase = -2 * CV_PI * (fx * dx + fy * dy);
      const double c = std::cos(phase), s = std::sin(phase);
      const double re = row[u][0], im = row[u][1];
      row[u] = cv::Vec2f(static_cast<float>(re * c - im * s), static_cast<float>(re * s + im * c));
    }
  }
  cv::Mat back;
  cv::dft(spectrum, back, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  cv::Mat out;
  back.convertTo(out, CV_8UC1);  // rounds and saturates
  return out;
}

}  // namespace sightline::test
