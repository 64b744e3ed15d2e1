// The plain data every kernel works on: image views, rectangles and border policies. The kernel
// layer (fallback/ and kernels/) needs nothing else and no other header of the project, so it
// builds and is tested on its own (SIGHTLINE_KERNELS_ONLY, scripts/test-arm64.sh); core's
// sightline/types.hpp re-exports these types as part of the public API.
#pragma once

#include <cstddef>
#include <cstdint>

namespace sightline {

// The ways of extending an image past its edges, with OpenCV's meaning (cv::BorderTypes):
//   reflect101  gfedcb|abcdefgh|gfedcba   (OpenCV's BORDER_DEFAULT)
//   replicate   aaaaaa|abcdefgh|hhhhhhh
//   reflect     fedcba|abcdefgh|hgfedcb
enum class Border { Reflect101, Replicate, Reflect };

// Maps a coordinate p (possibly outside [0, len)) into [0, len) exactly as cv::borderInterpolate
// does, including images narrower than the extension (repeated reflection) and len == 1.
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
