// What the kernel-only tests share: seeds, case counts, plain random images (no OpenCV), the
// fixture that runs a test on every compiled SIMD target, and bit-for-bit comparison.
//
// Images come from integer arithmetic on std::mt19937 only (no libm, no floating-point sizes), so a
// seed gives the same cases on every architecture and compiler: an ARM run under qemu and an x86
// run with the same SIGHTLINE_TEST_SEED test the same inputs.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fallback/kernel_types.hpp"
#include "kernels/simd/targets.hpp"

namespace sightline::kernel_test {

// SIGHTLINE_TEST_SEED fixes the seed (printed by every test); otherwise each run draws one.
inline std::uint32_t test_seed() {
  static const std::uint32_t seed = [] {
    if (const char* s = std::getenv("SIGHTLINE_TEST_SEED"); s && *s)
      return static_cast<std::uint32_t>(std::stoul(s));
    return static_cast<std::uint32_t>(std::random_device{}());
  }();
  return seed;
}

// Case counts scale with SIGHTLINE_KERNEL_TEST_SCALE (percent, default 100): emulated ARM runs
// under qemu use fewer cases per target, the same generator.
inline int cases(int base) {
  int percent = 100;
  if (const char* s = std::getenv("SIGHTLINE_KERNEL_TEST_SCALE"); s && *s) percent = std::atoi(s);
  return std::max(1, base * percent / 100);
}

inline int uniform(std::mt19937& rng, int lo, int hi) {  // [lo, hi], the same on every platform
  return lo + static_cast<int>(rng() % static_cast<std::uint32_t>(hi - lo + 1));
}

// Widths and heights around every vector width from 1 to 64 lanes, and odd ones.
inline int special_size(std::mt19937& rng) {
  static const int kSizes[] = {1,  2,  3,  4,  5,  7,  8,   9,   15,  16,  17,
                               31, 32, 33, 63, 64, 65, 127, 128, 129, 255, 257};
  return kSizes[rng() % std::size(kSizes)];
}

enum class Texture { Noise, Smooth, Constant, Extremes, Natural };
inline const char* texture_name(Texture t) {
  switch (t) {
    case Texture::Noise:
      return "noise";
    case Texture::Smooth:
      return "smooth";
    case Texture::Constant:
      return "constant";
    case Texture::Extremes:
      return "extremes";
    case Texture::Natural:
      return "natural";
  }
  return "?";
}
inline constexpr Texture kTextures[] = {Texture::Noise, Texture::Smooth, Texture::Constant,
                                        Texture::Extremes, Texture::Natural};

// An 8-bit image with padded rows (stride > width when pad > 0), owning its pixels.
struct Image {
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
  std::vector<std::uint8_t> pixels;
  Image(int w, int h, int pad = 0)
      : width(w), height(h), stride(w + pad), pixels(static_cast<std::size_t>(stride) * h) {}
  std::uint8_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * stride + x]; }
  GrayView view() const { return {pixels.data(), stride, width, height}; }
  GrayView view(Rect r) const {
    return {pixels.data() + r.y * stride + r.x, stride, r.width, r.height};
  }
};

inline Image make_image(int width, int height, Texture texture, std::uint32_t seed, int pad = 0) {
  std::mt19937 rng(seed);
  Image img(width, height, pad);
  const int level = uniform(rng, 0, 255);
  // Natural: a few random rectangles (edges and corners) over a gradient, with mild noise.
  struct Box {
    int x0, y0, x1, y1, value;
  };
  std::vector<Box> boxes;
  if (texture == Texture::Natural) {
    for (int i = 0; i < 12; ++i) {
      const int x0 = uniform(rng, 0, width - 1), y0 = uniform(rng, 0, height - 1);
      boxes.push_back({x0, y0, x0 + uniform(rng, 1, 1 + width / 3),
                       y0 + uniform(rng, 1, 1 + height / 3), uniform(rng, 0, 255)});
    }
  }
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      int v = 0;
      switch (texture) {
        case Texture::Noise:
          v = static_cast<int>(rng() & 255);
          break;
        case Texture::Smooth:
          v = (x * 7 + y * 3 + static_cast<int>(rng() % 9)) & 255;
          break;
        case Texture::Constant:
          v = level;
          break;
        case Texture::Extremes:
          v = (rng() & 1) ? 255 : 0;
          break;
        case Texture::Natural: {
          v = (x + 2 * y) % 200;
          for (const Box& b : boxes)
            if (x >= b.x0 && x < b.x1 && y >= b.y0 && y < b.y1) v = b.value;
          v = std::clamp(v + static_cast<int>(rng() % 7) - 3, 0, 255);
          break;
        }
      }
      img.at(x, y) = static_cast<std::uint8_t>(v);
    }
  }
  // Smooth: one 3x3 box pass (integer), so gradients are small.
  if (texture == Texture::Smooth && width > 2 && height > 2) {
    const Image src = img;
    for (int y = 1; y + 1 < height; ++y)
      for (int x = 1; x + 1 < width; ++x) {
        int s = 0;
        for (int j = -1; j <= 1; ++j)
          for (int i = -1; i <= 1; ++i)
            s += src.pixels[static_cast<std::size_t>(y + j) * src.stride + x + i];
        img.at(x, y) = static_cast<std::uint8_t>(s / 9);
      }
  }
  return img;
}

// 64-byte aligned scratch, as the SIMD kernels require.
struct Scratch {
  void* data = nullptr;
  explicit Scratch(std::size_t bytes)
      : data(::operator new ((bytes + 63) / 64 * 64 + 64, std::align_val_t{64})) {}
  ~Scratch() { ::operator delete (data, std::align_val_t{64}); }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
};

// "0x" and 8 hex digits (AssertionResult streams each value on its own, so std::hex would not
// stick).
inline std::string hex_bits(std::uint32_t bits) {
  char text[11];
  std::snprintf(text, sizeof(text), "0x%08x", bits);
  return text;
}

// Equal to the bit (NaN payloads and the sign of zero included); a mismatch names the first index
// and both values' bits.
inline ::testing::AssertionResult same_bits(const float* expected, const float* actual,
                                            std::size_t n, int row_width = 0) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t e = std::bit_cast<std::uint32_t>(expected[i]),
                        a = std::bit_cast<std::uint32_t>(actual[i]);
    if (e == a) continue;
    auto r = ::testing::AssertionFailure();
    if (row_width > 0)
      r << "first mismatch at (x " << i % static_cast<std::size_t>(row_width) << ", y "
        << i / static_cast<std::size_t>(row_width) << ")";
    else
      r << "first mismatch at index " << i;
    return r << ": reference " << expected[i] << " (" << hex_bits(e) << "), simd " << actual[i]
             << " (" << hex_bits(a) << ")";
  }
  return ::testing::AssertionSuccess();
}

// The reference's output for case `index` of test `test`, computed once per process: the cases
// follow from the seed alone, so every target's run of the test compares with the same reference
// (under qemu the reference is most of a test's time).
template <class Compute>
const std::vector<float>& memoized_reference(const char* test, int index, const Compute& compute) {
  static std::map<std::pair<std::string, int>, std::vector<float>> cache;
  auto [it, inserted] = cache.try_emplace({test, index});
  if (inserted) it->second = compute();
  return it->second;
}

// Every compiled target the CPU supports: each test of the fixture runs once per target.
inline std::vector<std::string> targets_under_test() { return simd::supported_targets(); }

class EveryTarget : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    ASSERT_TRUE(simd::try_force_target(GetParam())) << GetParam();
    ASSERT_EQ(simd::current_target(), GetParam());
  }
  void TearDown() override { ASSERT_TRUE(simd::try_force_target("auto")); }
};

inline std::string target_test_name(const ::testing::TestParamInfo<std::string>& info) {
  return info.param;
}

}  // namespace sightline::kernel_test
