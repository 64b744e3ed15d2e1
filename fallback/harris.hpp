// The Harris corner response (reference paper, eqs. 1-2): the contract every backend implements.
//
//   Ix, Iy   3x3 Sobel derivatives of the border-extended 8-bit image (exact integers, |I| <= 1020)
//   M        sums of Ix*Ix, Ix*Iy, Iy*Iy over the block_size x block_size window of the
//   border-extended
//            product images (exact integers, |S| <= 225 * 1020^2 < 2^31)
//   R        det M - k (trace M)^2, scaled as cv::cornerHarris scales it
//
// Border semantics follow cv::cornerHarris stage by stage: the gradients are those of the
// border-extended image, the window sums run over the border-extended product images. Both stages
// use the same Border. Only the last step is floating point, written once in finish() below; every
// backend evaluates it in exactly that order, in float64, with no contraction (-ffp-contract=off,
// FP_CONTRACT OFF in OpenCL C), so all backends agree to the bit.
#pragma once

#include <cstdint>

#include "fallback/kernel_types.hpp"

namespace sightline::harris_kernel {

inline constexpr int kMinBlockSize = 3;
inline constexpr int kMaxBlockSize = 15;

struct Params {
  int block_size = 3;  // odd, kMinBlockSize..kMaxBlockSize
  double k = 0.04;     // any finite value
  Border border = Border::Reflect101;
};

// cv::cornerHarris scales each 8-bit Sobel derivative by 1 / (4 * 255 * block_size), so R carries
// that factor to the fourth power. The value is computed once on the host and handed to every
// kernel.
inline double response_scale(int block_size) noexcept {
  const double d = 4.0 * 255.0 * block_size;  // exact
  return 1.0 / (((d * d) * d) * d);  // d^4 < 2^53: exact product, one rounding in the division
}

// The floating-point finish. Inputs are the exact window sums; the order of operations is
// normative:
//   det   = a*c - b*b
//   trace = a + c
//   R     = (float)((det - k*(trace*trace)) * scale)
// The conversion rounds to nearest as IEEE 754 does, so a response beyond float's range (an extreme
// k) is +-inf, never a clamped +-FLT_MAX.
inline float finish(std::int32_t sxx, std::int32_t sxy, std::int32_t syy, double k,
                    double scale) noexcept {
  const double a = sxx, b = sxy, c = syy;
  const double det = a * c - b * b;
  const double trace = a + c;
  return static_cast<float>((det - k * (trace * trace)) * scale);
}

// The reference: the response inside `roi` (a rectangle of the image) written to `out`, whose size
// is the ROI's. Every value equals the full-image response at the same pixel. Inputs must be valid
// (core/ checks them): src non-empty, roi non-empty and inside src, out of roi's size.
void response_reference(GrayView src, Rect roi, const Params& params, FloatImageView out);

}  // namespace sightline::harris_kernel
