#include "tracking/refine.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "fallback/correlation.hpp"

namespace sightline::detail {
namespace {

constexpr int kMaxSize = correlation_kernel::kMaxTemplateSize;
constexpr int kTaps = 6;                       // Lanczos-3: taps at -2..3 around the pixel below
constexpr int kMaxRows = kMaxSize + kTaps - 1;  // frame rows (and columns) one window's filter reads
constexpr int kMaxIterations = 10;
constexpr double kStopStep = 1e-3;
constexpr double kMinTextureRatio = 1e-2;
constexpr double kPi = 3.14159265358979323846;

// The six Lanczos-3 weights L(f - k), k = -2..3, for a fraction f in [0, 1), normalised to sum 1.
// sin(pi (f - k)) = (-1)^k sin(pi f) and sin(pi (f - k) / 3) by the angle-sum rule: three sines a call.
void lanczos3_weights(double f, float out[kTaps]) {
  if (f == 0) {
    for (int k = 0; k < kTaps; ++k) out[k] = k == 2 ? 1.0f : 0.0f;
    return;
  }
  static constexpr double kCos[kTaps] = {-0.5, 0.5, 1.0, 0.5, -0.5, -1.0};  // cos(pi k / 3)
  static constexpr double kHalfRoot3 = 0.86602540378443864676;
  static constexpr double kSin[kTaps] = {-kHalfRoot3, -kHalfRoot3, 0.0, kHalfRoot3, kHalfRoot3, 0.0};
  const double s = std::sin(kPi * f), s3 = std::sin(kPi * f / 3), c3 = std::cos(kPi * f / 3);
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

// Row r of the frame rows the filter reads for a window whose first tap column is x0: a pointer to
// kTaps - 1 + w pixels, into the frame when they lie inside it, else into `spare` with edges repeated.
const std::uint8_t* frame_row(const GrayView& frame, int y, int x0, int count, std::uint8_t* spare) {
  const std::uint8_t* row = frame.row(std::clamp(y, 0, frame.height - 1));
  if (x0 >= 0 && x0 + count <= frame.width) return row + x0;
  for (int c = 0; c < count; ++c) spare[c] = row[std::clamp(x0 + c, 0, frame.width - 1)];
  return spare;
}

}  // namespace

TemplatePatch template_patch(const GrayView& image, cv::Point centre, int w, cv::Mat& storage) {
  const int half = w / 2, side = w + 2;
  const int x0 = centre.x - half - 1, y0 = centre.y - half - 1;
  if (x0 >= 0 && y0 >= 0 && x0 + side <= image.width && y0 + side <= image.height)
    return {image.row(y0) + x0, image.stride, w};
  storage.create(side, side, CV_8UC1);
  for (int r = 0; r < side; ++r) {
    const std::uint8_t* row = image.row(std::clamp(y0 + r, 0, image.height - 1));
    std::uint8_t* out = storage.ptr<std::uint8_t>(r);
    for (int c = 0; c < side; ++c) out[c] = row[std::clamp(x0 + c, 0, image.width - 1)];
  }
  return {storage.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(storage.step), w};
}

Refinement refine_translation(const TemplatePatch& patch, const GrayView& frame, cv::Point centre,
                              cv::Point2d& displacement) noexcept {
  const int w = patch.size, half = w / 2, n = w * w;
  Refinement result;
  // The template and its gradient, row-major w x w.
  alignas(64) std::array<float, kMaxSize * kMaxSize> t, gx, gy;
  double sgx = 0, sgy = 0, hxx = 0, hxy = 0, hyy = 0, stt = 0, st = 0;
  for (int v = 0; v < w; ++v) {
    const std::uint8_t* up = patch.data + v * patch.stride + 1;
    const std::uint8_t* row = up + patch.stride;
    const std::uint8_t* down = row + patch.stride;
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      t[i] = row[u];
      gx[i] = 0.5f * static_cast<float>(row[u + 1] - row[u - 1]);
      gy[i] = 0.5f * static_cast<float>(down[u] - up[u]);
      sgx += gx[i];
      sgy += gy[i];
      hxx += static_cast<double>(gx[i]) * gx[i];
      hxy += static_cast<double>(gx[i]) * gy[i];
      hyy += static_cast<double>(gy[i]) * gy[i];
      stt += static_cast<double>(t[i]) * t[i];
      st += t[i];
    }
  }
  hxx -= sgx * sgx / n;
  hxy -= sgx * sgy / n;
  hyy -= sgy * sgy / n;
  const double det = hxx * hyy - hxy * hxy, trace = hxx + hyy;
  if (!(det > 0) || det < kMinTextureRatio * trace * trace) return result;

  alignas(64) std::array<float, kMaxRows * kMaxSize> rows;  // the frame filtered along rows
  alignas(64) std::array<float, kMaxSize * kMaxSize> win;   // the interpolated window
  alignas(64) std::array<float, kMaxSize> col_e, col_xe, col_ye;
  std::uint8_t spare[kMaxRows];
  const int count = w + kTaps - 1;
  cv::Point2d d = displacement;
  bool done = false;
  for (int iteration = 0; iteration < kMaxIterations && !done; ++iteration) {
    const double ox = centre.x + d.x, oy = centre.y + d.y;
    if (!(std::abs(ox) < 1e8) || !(std::abs(oy) < 1e8)) return result;
    const double fx_floor = std::floor(ox), fy_floor = std::floor(oy);
    const int bx = static_cast<int>(fx_floor), by = static_cast<int>(fy_floor);
    if (bx - half < 0 || by - half < 0 || bx + half >= frame.width || by + half >= frame.height) return result;
    float wx[kTaps], wy[kTaps];
    lanczos3_weights(ox - fx_floor, wx);
    lanczos3_weights(oy - fy_floor, wy);
    const int x0 = bx - half - 2, y0 = by - half - 2;
    for (int r = 0; r < count; ++r) {
      const std::uint8_t* p = frame_row(frame, y0 + r, x0, count, spare);
      float* out = rows.data() + r * w;
      for (int u = 0; u < w; ++u) {
        float acc = wx[0] * static_cast<float>(p[u]);
        acc = acc + wx[1] * static_cast<float>(p[u + 1]);
        acc = acc + wx[2] * static_cast<float>(p[u + 2]);
        acc = acc + wx[3] * static_cast<float>(p[u + 3]);
        acc = acc + wx[4] * static_cast<float>(p[u + 4]);
        out[u] = acc + wx[5] * static_cast<float>(p[u + 5]);
      }
    }
    for (int u = 0; u < w; ++u) col_e[u] = col_xe[u] = col_ye[u] = 0.0f;
    for (int v = 0; v < w; ++v) {
      const float* r0 = rows.data() + v * w;
      float* out = win.data() + v * w;
      const float* tv = t.data() + v * w;
      const float* gxv = gx.data() + v * w;
      const float* gyv = gy.data() + v * w;
      for (int u = 0; u < w; ++u) {
        float acc = wy[0] * r0[u];
        acc = acc + wy[1] * r0[u + w];
        acc = acc + wy[2] * r0[u + 2 * w];
        acc = acc + wy[3] * r0[u + 3 * w];
        acc = acc + wy[4] * r0[u + 4 * w];
        acc = acc + wy[5] * r0[u + 5 * w];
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
  alignas(64) std::array<float, kMaxSize> col_tw, col_ww, col_w, col_ee;
  for (int u = 0; u < w; ++u) col_tw[u] = col_ww[u] = col_w[u] = col_ee[u] = col_e[u] = 0.0f;
  for (int v = 0; v < w; ++v)
    for (int u = 0; u < w; ++u) {
      const float x = win[v * w + u], e = x - t[v * w + u];
      col_tw[u] = col_tw[u] + t[v * w + u] * x;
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

}  // namespace sightline::detail
