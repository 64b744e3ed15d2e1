#include "vision/refine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "fallback/correlation.hpp"

// One body compiled for every SIMD target (its loops vectorise for each); every lane is a column
// of its own and every reduction has a fixed order, so every target gives the same bits.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "vision/refine.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#ifndef SIGHTLINE_REFINE_SHARED
#define SIGHTLINE_REFINE_SHARED
namespace sightline::detail {
namespace {

constexpr int kMaxSize = correlation_kernel::kMaxTemplateSize;
constexpr int kTaps = 6;  // Lanczos-3: taps at -2..3 around the pixel below
constexpr int kMaxIterations = 10;
constexpr double kStopStep = 1e-3;
constexpr double kMinTextureRatio = 1e-2;
constexpr double kPi = 3.14159265358979323846;

// The six Lanczos-3 weights L(f - k), k = -2..3, for a fraction f in [0, 1), normalised to sum 1.
// sin(pi (f - k)) = (-1)^k sin(pi f) and sin(pi (f - k) / 3) by the angle-sum rule, all from the
// sine and cosine of pi f / 3.
void lanczos3_weights(double f, float out[kTaps]) {
  if (f == 0) {
    for (int k = 0; k < kTaps; ++k) out[k] = k == 2 ? 1.0f : 0.0f;
    return;
  }
  static constexpr double kCos[kTaps] = {-0.5, 0.5, 1.0, 0.5, -0.5, -1.0};  // cos(pi k / 3)
  static constexpr double kHalfRoot3 = 0.86602540378443864676;
  static constexpr double kSin[kTaps] = {-kHalfRoot3, -kHalfRoot3, 0.0,
                                         kHalfRoot3,  kHalfRoot3,  0.0};
  const double s3 = std::sin(kPi * f / 3), c3 = std::cos(kPi * f / 3);
  const double s = s3 * (3 - 4 * s3 * s3);  // sin(pi f) = sin(3 a), a = pi f / 3
  double w[kTaps], sum = 0;
  for (int i = 0; i < kTaps; ++i) {
    const int k = i - 2;
    const double t = f - k;
    const double sin_t = (k % 2 == 0) ? s : -s;
    const double sin_t3 = s3 * kCos[i] - c3 * kSin[i];
    w[i] = 3.0 * sin_t * sin_t3 / (kPi * kPi * t * t);
    sum += w[i];
  }
  for (int i = 0; i < kTaps; ++i) out[i] = static_cast<float>(w[i] / sum);
}

}  // namespace
}  // namespace sightline::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace sightline::detail {
namespace HWY_NAMESPACE {

// The frame's pixels the filter reads for one window, as float rows of stride kLanes + kTaps - 1:
// rows y0.., columns x0.., count of each, edges repeated; the columns beyond count are zero (read
// by lanes >= w only). Each row goes through a byte buffer of fixed size so that the conversion
// vectorises (a store to `out` could otherwise alias the frame's bytes).
template <int kLanes>
void load_frame(const GrayView& frame, int x0, int y0, int count, float* out) {
  constexpr int stride = kLanes + kTaps - 1;
  const bool inside_x = x0 >= 0 && x0 + count <= frame.width;
#if HWY_TARGET <= HWY_AVX3
  if constexpr (kLanes == 16) {
    // Masked loads and stores (which never fault beyond the mask) convert each row in two vectors,
    // without the byte buffer, whose small stores stalled the vector loads that read them back.
    static_assert(stride > 16 && stride <= 32);
    namespace hn = hwy::HWY_NAMESPACE;
    if (inside_x) {
      const hn::Full128<std::uint8_t> d8;
      const hn::Rebind<float, decltype(d8)> df;
      const hn::Rebind<std::int32_t, decltype(d8)> di;
      const auto first = hn::FirstN(d8, static_cast<std::size_t>(std::min(count, 16)));
      const auto second = hn::FirstN(d8, static_cast<std::size_t>(std::max(count - 16, 0)));
      const auto tail = hn::FirstN(df, stride - 16);
      for (int r = 0; r < count; ++r) {
        const std::uint8_t* row = frame.row(std::clamp(y0 + r, 0, frame.height - 1)) + x0;
        float* o = out + r * stride;
        hn::StoreU(hn::ConvertTo(df, hn::PromoteTo(di, hn::MaskedLoad(first, d8, row))), df, o);
        hn::BlendedStore(hn::ConvertTo(df, hn::PromoteTo(di, hn::MaskedLoad(second, d8, row + 16))),
                         tail, df, o + 16);
      }
      return;
    }
  }
#endif
  for (int r = 0; r < count; ++r) {
    const std::uint8_t* row = frame.row(std::clamp(y0 + r, 0, frame.height - 1));
    std::uint8_t bytes[stride];
    std::fill(bytes + count, bytes + stride, std::uint8_t{0});
    if (inside_x) {
      std::memcpy(bytes, row + x0, static_cast<std::size_t>(count));
    } else {
      for (int c = 0; c < count; ++c) bytes[c] = row[std::clamp(x0 + c, 0, frame.width - 1)];
    }
    float* o = out + r * stride;
    for (int c = 0; c < stride; ++c) o[c] = static_cast<float>(bytes[c]);
  }
}

// The template's exact integer sums: of dx = 2 gx, dy = 2 gy, their products, T^2 and T.
struct TemplateSums {
  std::int32_t dx = 0, dy = 0, dxx = 0, dxy = 0, dyy = 0, tt = 0, t = 0;
};

// The template T and its gradients gx, gy as rows of kLanes lanes (lanes u >= w zero; rows v >= w
// are not written, and never read), and their sums. Integer sums are exact in any order, so every
// way of computing them gives the same bits.
template <int kLanes>
TemplateSums PrepareTemplate(const TemplatePatch& patch, float* t, float* gx, float* gy) {
  const int w = patch.size;
  TemplateSums sums;
#if HWY_TARGET <= HWY_AVX3
  if constexpr (kLanes == 16) {
    // Masked byte loads (which never fault beyond the mask) straight into 16 int32 lanes: staging
    // the bytes in arrays of scalar stores stalled every vector load that read them back.
    namespace hn = hwy::HWY_NAMESPACE;
    const hn::Full128<std::uint8_t> d8;
    const hn::Rebind<std::int32_t, decltype(d8)> di;
    const hn::Rebind<float, decltype(d8)> df;
    const auto in = hn::FirstN(d8, static_cast<std::size_t>(w));
    const auto load = [&](const std::uint8_t* p) {
      return hn::PromoteTo(di, hn::MaskedLoad(in, d8, p));
    };
    auto sdx = hn::Zero(di), sdy = sdx, sdxx = sdx, sdxy = sdx, sdyy = sdx, stt = sdx, st = sdx;
    const auto half = hn::Set(df, 0.5f);
    for (int v = 0; v < w; ++v) {
      const std::uint8_t* up = patch.data + v * patch.stride + 1;
      const std::uint8_t* row = up + patch.stride;
      const std::uint8_t* down = row + patch.stride;
      const auto p = load(row);
      const auto dx = hn::Sub(load(row + 1), load(row - 1));
      const auto dy = hn::Sub(load(down), load(up));
      hn::Store(hn::ConvertTo(df, p), df, t + v * kLanes);
      hn::Store(hn::Mul(half, hn::ConvertTo(df, dx)), df, gx + v * kLanes);
      hn::Store(hn::Mul(half, hn::ConvertTo(df, dy)), df, gy + v * kLanes);
      sdx = hn::Add(sdx, dx);
      sdy = hn::Add(sdy, dy);
      sdxx = hn::Add(sdxx, hn::Mul(dx, dx));
      sdxy = hn::Add(sdxy, hn::Mul(dx, dy));
      sdyy = hn::Add(sdyy, hn::Mul(dy, dy));
      stt = hn::Add(stt, hn::Mul(p, p));
      st = hn::Add(st, p);
    }
    const auto total = [&](auto v) { return hn::GetLane(hn::SumOfLanes(di, v)); };
    return {total(sdx), total(sdy), total(sdxx), total(sdxy), total(sdyy), total(stt), total(st)};
  }
#endif
  // Per-lane sums, reduced once after the rows (a reduction per row cost a quarter of the call).
  alignas(64) std::int32_t lane_dx[kLanes] = {}, lane_dy[kLanes] = {}, lane_dxx[kLanes] = {},
                           lane_dxy[kLanes] = {}, lane_dyy[kLanes] = {}, lane_tt[kLanes] = {},
                           lane_t[kLanes] = {};
  for (int v = 0; v < w; ++v) {
    // The template row and its differences as kLanes integer lanes, zero beyond w, so that every
    // loop below has a fixed trip count.
    std::int32_t p[kLanes] = {}, dx[kLanes] = {}, dy[kLanes] = {};
    const std::uint8_t* up = patch.data + v * patch.stride + 1;
    const std::uint8_t* row = up + patch.stride;
    const std::uint8_t* down = row + patch.stride;
    for (int u = 0; u < w; ++u) {
      p[u] = row[u];
      dx[u] = row[u + 1] - row[u - 1];
      dy[u] = down[u] - up[u];
    }
    float* tv = t + v * kLanes;
    float* gxv = gx + v * kLanes;
    float* gyv = gy + v * kLanes;
    for (int u = 0; u < kLanes; ++u) {
      tv[u] = static_cast<float>(p[u]);
      gxv[u] = 0.5f * static_cast<float>(dx[u]);
      gyv[u] = 0.5f * static_cast<float>(dy[u]);
      lane_dx[u] += dx[u];
      lane_dy[u] += dy[u];
      lane_dxx[u] += dx[u] * dx[u];
      lane_dxy[u] += dx[u] * dy[u];
      lane_dyy[u] += dy[u] * dy[u];
      lane_tt[u] += p[u] * p[u];
      lane_t[u] += p[u];
    }
  }
  for (int u = 0; u < kLanes; ++u) {
    sums.dx += lane_dx[u];
    sums.dy += lane_dy[u];
    sums.dxx += lane_dxx[u];
    sums.dxy += lane_dxy[u];
    sums.dyy += lane_dyy[u];
    sums.tt += lane_tt[u];
    sums.t += lane_t[u];
  }
  return sums;
}

// refine_translation with the window's columns as kLanes lanes (w <= kLanes; the columns beyond w
// are computed and never summed), so that every inner loop has a fixed trip count and vectorises.
// Each column is its own lane: the result does not depend on how the compiler vectorises.
template <int kLanes>
Refinement RefineLanes(const TemplatePatch& patch, const GrayView& frame, cv::Point centre,
                       cv::Point2d& displacement) noexcept {
  const int w = patch.size, half = w / 2, n = w * w;
  constexpr int kStride = kLanes + kTaps - 1;
  Refinement result;
  // The template and its gradients, lanes u >= w zero. The normative double sums (row-major) are of
  // quarter-integers below 2^23 in magnitude, which double holds exactly in any order: they are
  // taken here as exact int32 sums of the integer differences dx = 2 gx and dy = 2 gy, then scaled.
  alignas(64) float t[kLanes * kLanes], gx[kLanes * kLanes], gy[kLanes * kLanes];
  const TemplateSums sums = PrepareTemplate<kLanes>(patch, t, gx, gy);
  const std::int32_t sdx = sums.dx, sdy = sums.dy, sdxx = sums.dxx, sdxy = sums.dxy,
                     sdyy = sums.dyy, stt_i = sums.tt, st_i = sums.t;
  const double sgx = 0.5 * sdx, sgy = 0.5 * sdy;
  double hxx = 0.25 * sdxx, hxy = 0.25 * sdxy, hyy = 0.25 * sdyy;
  const double stt = stt_i, st = st_i;
  hxx -= sgx * sgx / n;
  hxy -= sgx * sgy / n;
  hyy -= sgy * sgy / n;
  const double det = hxx * hyy - hxy * hxy, trace = hxx + hyy;
  if (!(det > 0) || det < kMinTextureRatio * trace * trace) return result;

  alignas(64) float img[(kLanes + kTaps - 1) * kStride];  // the frame's pixels the filter reads
  alignas(64) float rows[(kLanes + kTaps - 1) * kLanes];  // filtered along rows
  alignas(64) float win[kLanes * kLanes];                 // the interpolated window
  alignas(64) float col_e[kLanes], col_xe[kLanes], col_ye[kLanes];
  const int count = w + kTaps - 1;
  for (int r = 0; r < count; ++r)
    std::fill(img + r * kStride + count, img + (r + 1) * kStride, 0.0f);  // read by lanes >= w only
  cv::Point2d d = displacement;
  int loaded_x = std::numeric_limits<int>::min(), loaded_y = 0;  // the window cell img holds
  bool done = false;
  for (int iteration = 0; iteration < kMaxIterations && !done; ++iteration) {
    const double ox = centre.x + d.x, oy = centre.y + d.y;
    if (!(std::abs(ox) < 1e8) || !(std::abs(oy) < 1e8)) return result;
    const double fx_floor = std::floor(ox), fy_floor = std::floor(oy);
    const int bx = static_cast<int>(fx_floor), by = static_cast<int>(fy_floor);
    if (bx - half < 0 || by - half < 0 || bx + half >= frame.width || by + half >= frame.height)
      return result;
    float wx[kTaps], wy[kTaps];
    lanczos3_weights(ox - fx_floor, wx);
    lanczos3_weights(oy - fy_floor, wy);
    if (bx != loaded_x || by != loaded_y) {  // the steps are mostly within one pixel cell
      load_frame<kLanes>(frame, bx - half - 2, by - half - 2, count, img);
      loaded_x = bx;
      loaded_y = by;
    }
    for (int r = 0; r < count; ++r) {
      const float* p = img + r * kStride;
      float* out = rows + r * kLanes;
      for (int u = 0; u < kLanes; ++u) {
        float acc = wx[0] * p[u];
        acc = acc + wx[1] * p[u + 1];
        acc = acc + wx[2] * p[u + 2];
        acc = acc + wx[3] * p[u + 3];
        acc = acc + wx[4] * p[u + 4];
        out[u] = acc + wx[5] * p[u + 5];
      }
    }
    for (int u = 0; u < kLanes; ++u) col_e[u] = col_xe[u] = col_ye[u] = 0.0f;
    for (int v = 0; v < w; ++v) {
      const float* r0 = rows + v * kLanes;
      float* out = win + v * kLanes;
      const float* tv = t + v * kLanes;
      const float* gxv = gx + v * kLanes;
      const float* gyv = gy + v * kLanes;
      for (int u = 0; u < kLanes; ++u) {
        float acc = wy[0] * r0[u];
        acc = acc + wy[1] * r0[u + kLanes];
        acc = acc + wy[2] * r0[u + 2 * kLanes];
        acc = acc + wy[3] * r0[u + 3 * kLanes];
        acc = acc + wy[4] * r0[u + 4 * kLanes];
        acc = acc + wy[5] * r0[u + 5 * kLanes];
        out[u] = acc;
        const float e = acc - tv[u];
        col_e[u] = col_e[u] + e;
        col_xe[u] = col_xe[u] + gxv[u] * e;
        col_ye[u] = col_ye[u] + gyv[u] * e;
      }
    }
    double se = 0, sxe = 0, sye = 0;
    for (int u = 0; u < w; ++u) {
      se += col_e[u];
      sxe += col_xe[u];
      sye += col_ye[u];
    }
    const double bx_ = sxe - sgx * se / n, by_ = sye - sgy * se / n;
    const double step_x = (hyy * bx_ - hxy * by_) / det, step_y = (hxx * by_ - hxy * bx_) / det;
    d.x -= step_x;
    d.y -= step_y;
    result.iterations = iteration + 1;
    done = std::abs(step_x) < kStopStep && std::abs(step_y) < kStopStep;
  }
  if (!std::isfinite(d.x) || !std::isfinite(d.y)) return result;
  // The score of the last interpolated window (within the stopping step of the result).
  alignas(64) float col_tw[kLanes], col_ww[kLanes], col_w[kLanes], col_ee[kLanes];
  for (int u = 0; u < kLanes; ++u) col_tw[u] = col_ww[u] = col_w[u] = col_ee[u] = col_e[u] = 0.0f;
  for (int v = 0; v < w; ++v)
    for (int u = 0; u < kLanes; ++u) {
      const float x = win[v * kLanes + u], e = x - t[v * kLanes + u];
      col_tw[u] = col_tw[u] + t[v * kLanes + u] * x;
      col_ww[u] = col_ww[u] + x * x;
      col_w[u] = col_w[u] + x;
      col_e[u] = col_e[u] + e;
      col_ee[u] = col_ee[u] + e * e;
    }
  double stw = 0, sww = 0, sw = 0, se = 0, see = 0;
  for (int u = 0; u < w; ++u) {
    stw += col_tw[u];
    sww += col_ww[u];
    sw += col_w[u];
    se += col_e[u];
    see += col_ee[u];
  }
  const double vt = stt - st * st / n, vw = sww - sw * sw / n, cov = stw - st * sw / n;
  result.zncc = vt > 0 && vw > 0 ? static_cast<float>(cov / std::sqrt(vt * vw)) : 0.0f;
  result.residual = static_cast<float>(std::max(0.0, see - se * se / n) / n);
  const double den = stt + sww;
  result.score = den > 0 ? static_cast<float>(2 * stw / den) : 0.0f;
  result.ok = true;
  displacement = d;
  return result;
}

// Lanes for templates up to 12 wide (the default 11): three SSE or NEON vectors, two AVX2 vectors
// or one AVX-512 vector of 16.
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
constexpr int kNarrowLanes = 16;
#else
constexpr int kNarrowLanes = 12;
#endif

Refinement RefineTranslation(const TemplatePatch& patch, const GrayView& frame, cv::Point centre,
                             cv::Point2d& displacement) {
  static_assert(kMaxSize <= 32);
  if (patch.size <= kNarrowLanes)
    return RefineLanes<kNarrowLanes>(patch, frame, centre, displacement);
  return patch.size <= 16 ? RefineLanes<16>(patch, frame, centre, displacement)
                          : RefineLanes<32>(patch, frame, centre, displacement);
}

}  // namespace HWY_NAMESPACE
}  // namespace sightline::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sightline::detail {

HWY_EXPORT(RefineTranslation);

TemplatePatch template_patch(const GrayView& image, cv::Point centre, int w,
                             PatchStorage& storage) {
  const int half = w / 2, side = w + 2;
  const int x0 = centre.x - half - 1, y0 = centre.y - half - 1;
  if (x0 >= 0 && y0 >= 0 && x0 + side <= image.width && y0 + side <= image.height)
    return {image.row(y0) + x0, image.stride, w};
  for (int r = 0; r < side; ++r) {
    const std::uint8_t* row = image.row(std::clamp(y0 + r, 0, image.height - 1));
    std::uint8_t* out = storage.data() + static_cast<std::ptrdiff_t>(r) * side;
    for (int c = 0; c < side; ++c) out[c] = row[std::clamp(x0 + c, 0, image.width - 1)];
  }
  return {storage.data(), side, w};
}

Refinement refine_translation(const TemplatePatch& patch, const GrayView& frame, cv::Point centre,
                              cv::Point2d& displacement) noexcept {
  return HWY_DYNAMIC_DISPATCH(RefineTranslation)(patch, frame, centre, displacement);
}

}  // namespace sightline::detail
#endif
