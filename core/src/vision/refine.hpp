// Sub-pixel refinement of a correlation match (beyond the paper): translation-only
// inverse-compositional Lucas-Kanade of a template against a frame, with Lanczos-3 interpolation of
// the frame.
//
// Why Lanczos-3: on band-limited sub-pixel shifts of real photographs the bias of the interpolator
// is the dominant error of the refinement (bilinear: median 0.035-0.045 px, the error of OpenCV's
// calcOpticalFlowPyrLK; Keys cubic: 0.02-0.04; Lanczos-3: 0.007-0.013), far ahead of the window
// size, the gradient operator or the stopping rule. The 6 x 6 kernel approximates the ideal
// band-limited interpolator, which is what a camera's optics make of a moving scene.
//
// One piece of code after every backend's correlation surfaces, with a fixed order of
// floating-point operations (no reductions whose order depends on a vector width, compiled with
// -ffp-contract=off): every backend, SIMD target and thread count gives the same bits.
#pragma once

#include <array>
#include <cstdint>

#include <opencv2/core.hpp>

#include "fallback/correlation.hpp"
#include "sightline/types.hpp"

namespace sightline::detail {

// The template: the w x w pixels T(u, v), |u|, |v| <= w / 2, and a ring of one pixel around them
// for the gradient, as a (w + 2) x (w + 2) view whose pixel (w / 2 + 1, w / 2 + 1) is the
// template's centre.
struct TemplatePatch {
  const std::uint8_t* data = nullptr;  // the ring's top-left pixel
  std::ptrdiff_t stride = 0;
  int size = 0;  // w (odd)
};

// Room for the largest patch, on the caller's stack: a patch never allocates.
using PatchStorage = std::array<std::uint8_t, (correlation_kernel::kMaxTemplateSize + 2) *
                                                  (correlation_kernel::kMaxTemplateSize + 2)>;

// The (w + 2)^2 patch around `centre` of `image`, viewed in place when it fits, else copied into
// `storage` with the image's edge pixels repeated (BORDER_REPLICATE).
TemplatePatch template_patch(const GrayView& image, cv::Point centre, int w, PatchStorage& storage);

struct Refinement {
  bool ok =
      false;  // false: too little texture, or the window left the frame (displacement unchanged)
  float score = 0;  // 2 sum(T W) / (sum(T^2) + sum(W^2)) at the last interpolated window
  float zncc = 0;   // zero-mean normalised correlation of T and that window
  float residual =
      0;  // mean square of W - T with the mean difference removed (grey levels squared)
  int iterations = 0;
};

// Finds d such that frame(centre + d + (u, v)) ~ T(u, v) + offset (a brightness offset between the
// windows is removed), starting from `displacement`, which it updates when it succeeds. `centre` is
// the template's centre in the frame's coordinates before the displacement.
//
// The normative arithmetic (every caller gets these bits):
//   gx = 0.5f * (T(u+1, v) - T(u-1, v)), gy likewise (float, exact); n = w^2.
//   In double, row-major order: Sg = sum g, H = sum g g^T - Sg Sg^T / n (the Hessian of the offset-
//   removed problem); det = hxx hyy - hxy^2, trace = hxx + hyy. Too little texture when
//   !(det > 0) || det < 1e-2 trace^2 (about the ratio of the smaller eigenvalue to the larger, 1/4
//   when they are equal).
//   Up to 10 iterations: o = centre + d; integer part floor(o), fraction f in [0, 1) per axis; the
//   six Lanczos-3 weights L(f - k), k = -2..3, L(t) = sinc(t) sinc(t / 3), computed in double,
//   divided by their sum, rounded to float. The frame's pixels (edges repeated) are filtered in
//   float, first along rows then along columns, each sum ((((w0 p0 + w1 p1) + w2 p2) + w3 p3) + w4
//   p4) + w5 p5. e = W - T (float); per column u, in order of rows, float sums of e, gx e, gy e;
//   the columns summed in double in order of u. b = (sum gx e - Sgx sum e / n, sum gy e - Sgy sum e
//   / n); step = H^-1 b = ((hyy bx - hxy by) / det, (hxx by - hxy bx) / det); d -= step; done when
//   |step_x| < 1e-3 and |step_y| < 1e-3. The window must keep its w x w pixels (rounded down)
//   inside the frame, else ok = false. score: per column float sums of T W and W W over the last W,
//   columns summed in double, then 2 sum(T W) / (sum(T T) + sum(W W)) rounded to float.
Refinement refine_translation(const TemplatePatch& patch, const GrayView& frame, cv::Point centre,
                              cv::Point2d& displacement) noexcept;

}  // namespace sightline::detail
