// Plain data shared by every layer: image views, rectangles, border policies and the library's error.
// No OpenCV here, so that fallback/ and kernels/ depend on nothing but the standard library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sightline {

// Every error the library reports. The message names the argument and the offending value.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The ways of extending an image past its edges, with OpenCV's meaning (cv::BorderTypes):
//   reflect101  gfedcb|abcdefgh|gfedcba   (OpenCV's BORDER_DEFAULT)
//   replicate   aaaaaa|abcdefgh|hhhhhhh
//   reflect     fedcba|abcdefgh|hgfedcb
enum class Border { Reflect101, Replicate, Reflect };

std::string_view border_name(Border border) noexcept;
// Parses "reflect101", "replicate" or "reflect"; anything else is an Error listing the valid names.
Border parse_border(std::string_view name);

// Maps a coordinate p (possibly outside [0, len)) into [0, len) exactly as cv::borderInterpolate does,
// including images narrower than the extension (repeated reflection) and len == 1.
constexpr int border_index(int p, int len, Border border) noexcept {
  if (static_cast<unsigned>(p) < static_cast<unsigned>(len)) return p;
  if (border == Border::Replicate) return p < 0 ? 0 : len - 1;
  if (len == 1) return 0;
  const int delta = border == Border::Reflect101 ? 1 : 0;
  do {
    if (p < 0)
      p = -p - 1 + delta;
    else
      p = len - 1 - (p - len) - delta;
  } while (static_cast<unsigned>(p) >= static_cast<unsigned>(len));
  return p;
}

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
  constexpr bool empty() const noexcept { return width <= 0 || height <= 0; }
  constexpr bool operator==(const Rect&) const = default;
};

// A read-only view of an 8-bit, one-channel image; stride in bytes, rows may be padded (ROI views).
struct GrayView {
  const std::uint8_t* data = nullptr;
  std::ptrdiff_t stride = 0;
  int width = 0, height = 0;
  const std::uint8_t* row(int y) const noexcept { return data + y * stride; }
};

// A writable view of a float32 image; stride in bytes.
struct FloatImageView {
  float* data = nullptr;
  std::ptrdiff_t stride = 0;
  int width = 0, height = 0;
  float* row(int y) const noexcept {
    return reinterpret_cast<float*>(reinterpret_cast<char*>(data) + y * stride);
  }
};

}  // namespace sightline
