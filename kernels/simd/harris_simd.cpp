// SIMD Harris response: one Highway body compiled for every target (foreach_target.h).
//
// Fused row pipeline, no full-image intermediates. For each border-extended row j of the strip:
//   1. vertical Sobel pass over the three source rows: vs = a + 2b + c, vd = c - a  (int32)
//   2. horizontal pass: Ix = vs[x+1] - vs[x-1], Iy = vd[x-1] + 2 vd[x] + vd[x+1]; the products
//      Ixx, Ixy, Iyy go into a ring of block_size rows, and the column sums V are updated by
//      V += new - old (exact integers, so the running sum never drifts);
//   3. once the ring holds a full window: V is border-extended, summed over block_size columns and
//      finished in float64 exactly as harris_kernel::finish() does.
// Columns outside the image are never computed: they are copies of the mapped in-image column
// (border_index), which is what cv::cornerHarris's staged borders mean.
#include "kernels/simd/harris_simd.hpp"

#include <algorithm>
#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/harris_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#ifndef SIGHTLINE_HARRIS_SIMD_LAYOUT
#define SIGHTLINE_HARRIS_SIMD_LAYOUT
namespace sightline::harris_kernel::simd {
namespace {

// Spare elements after every scratch row, so that whole vectors may run past a row's end.
constexpr std::size_t kSlack = 64;

constexpr std::size_t round_up(std::size_t n, std::size_t a) { return (n + a - 1) / a * a; }

// The geometry of one job: which image columns carry products, and the scratch rows' lengths.
struct Layout {
  int radius, block;
  int ext_begin;    // first border-extended column of the output window: roi.x - radius
  int ext_count;    // roi.width + 2 radius
  int col_begin;    // product columns [col_begin, col_end) = extended columns inside the image
  int col_end;
  std::size_t grad_len, ring_len, sum_len;  // int32 elements per scratch row, slack included

  explicit Layout(const Job& job) {
    radius = job.params.block_size / 2;
    block = job.params.block_size;
    ext_begin = job.roi.x - radius;
    ext_count = job.roi.width + 2 * radius;
    col_begin = std::max(0, ext_begin);
    col_end = std::min(job.src.width, ext_begin + ext_count);
    const std::size_t cols = static_cast<std::size_t>(col_end - col_begin);
    grad_len = round_up(cols + 2 + kSlack, 16);
    ring_len = round_up(cols + kSlack, 16);
    sum_len = round_up(static_cast<std::size_t>(ext_count) + kSlack, 16);
  }
  std::size_t total_elements() const {
    return 2 * grad_len + 3 * static_cast<std::size_t>(block) * ring_len + 3 * sum_len;
  }
};

}  // namespace
}  // namespace sightline::harris_kernel::simd
#endif

HWY_BEFORE_NAMESPACE();
namespace sightline::harris_kernel::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Runs body(d, i) over [0, n): whole vectors, then the tail one lane at a time with the same body.
template <typename T, class Body>
HWY_INLINE void for_each_lane_block(std::size_t n, const Body& body) {
  const hn::ScalableTag<T> d;
  const std::size_t lanes = hn::Lanes(d);
  std::size_t i = 0;
  for (; i + lanes <= n; i += lanes) body(d, i);
  const hn::CappedTag<T, 1> d1;
  for (; i < n; ++i) body(d1, i);
}

void ResponseRows(const Job& job, int row_begin, int row_end, void* workspace) {
  const Layout L(job);
  const GrayView src = job.src;
  const Border border = job.params.border;
  const int cols = L.col_end - L.col_begin;

  std::int32_t* base = static_cast<std::int32_t*>(workspace);
  std::memset(base, 0, L.total_elements() * sizeof(std::int32_t));
  std::int32_t* vs = base;                  // vs[k] is column col_begin - 1 + k
  std::int32_t* vd = vs + L.grad_len;
  std::int32_t* ring = vd + L.grad_len;     // ring[(slot * 3 + plane) * ring_len + (col - col_begin)]
  std::int32_t* sums = ring + 3 * static_cast<std::size_t>(L.block) * L.ring_len;  // sums[plane * sum_len + (ext - ext_begin)]
  std::int32_t* sum_xx = sums;
  std::int32_t* sum_xy = sums + L.sum_len;
  std::int32_t* sum_yy = sums + 2 * L.sum_len;
  const int sum_offset = L.col_begin - L.ext_begin;

  // Columns of the vertical pass that lie in the image; the one or two outside are border copies.
  const int vert_begin = std::max(L.col_begin - 1, 0);
  const int vert_end = std::min(L.col_end + 1, src.width);
  const int vert_shift = vert_begin - (L.col_begin - 1);

  const double k = job.params.k, scale = job.scale;
  const int first_ext_row = job.roi.y + row_begin - L.radius;
  const int last_ext_row = job.roi.y + row_end + L.radius;  // exclusive

  for (int j = first_ext_row; j < last_ext_row; ++j) {
    const int step = j - first_ext_row;
    const int y = border_index(j, src.height, border);
    const std::uint8_t* above = src.row(border_index(y - 1, src.height, border));
    const std::uint8_t* centre = src.row(y);
    const std::uint8_t* below = src.row(border_index(y + 1, src.height, border));

    // 1. Vertical Sobel pass.
    for_each_lane_block<std::int32_t>(
        static_cast<std::size_t>(vert_end - vert_begin), [&](auto d, std::size_t i) {
          const hn::Rebind<std::uint8_t, decltype(d)> d8;
          const std::size_t x = vert_begin + i;
          const auto a = hn::PromoteTo(d, hn::LoadU(d8, above + x));
          const auto b = hn::PromoteTo(d, hn::LoadU(d8, centre + x));
          const auto c = hn::PromoteTo(d, hn::LoadU(d8, below + x));
          hn::StoreU(hn::Add(hn::Add(a, c), hn::ShiftLeft<1>(b)), d, vs + vert_shift + i);
          hn::StoreU(hn::Sub(c, a), d, vd + vert_shift + i);
        });
    if (L.col_begin - 1 < 0) {
      const int from = border_index(-1, src.width, border) - (L.col_begin - 1);
      vs[0] = vs[from];
      vd[0] = vd[from];
    }
    if (L.col_end + 1 > src.width) {
      const int to = L.col_end - L.col_begin + 1;
      const int from = border_index(src.width, src.width, border) - (L.col_begin - 1);
      vs[to] = vs[from];
      vd[to] = vd[from];
    }

    // 2. Horizontal pass, products into the ring, running column sums.
    const int slot = step % L.block;
    std::int32_t* ring_xx = ring + (static_cast<std::size_t>(slot) * 3 + 0) * L.ring_len;
    std::int32_t* ring_xy = ring_xx + L.ring_len;
    std::int32_t* ring_yy = ring_xy + L.ring_len;
    for_each_lane_block<std::int32_t>(static_cast<std::size_t>(cols), [&](auto d, std::size_t i) {
      const auto gx = hn::Sub(hn::LoadU(d, vs + i + 2), hn::LoadU(d, vs + i));
      const auto gy = hn::Add(hn::Add(hn::LoadU(d, vd + i), hn::LoadU(d, vd + i + 2)),
                              hn::ShiftLeft<1>(hn::LoadU(d, vd + i + 1)));
      const auto update = [&](auto product, std::int32_t* ring_row, std::int32_t* sum_row) {
        const auto old = hn::LoadU(d, ring_row + i);
        hn::StoreU(product, d, ring_row + i);
        std::int32_t* s = sum_row + sum_offset + i;
        hn::StoreU(hn::Add(hn::LoadU(d, s), hn::Sub(product, old)), d, s);
      };
      update(hn::Mul(gx, gx), ring_xx, sum_xx);
      update(hn::Mul(gx, gy), ring_xy, sum_xy);
      update(hn::Mul(gy, gy), ring_yy, sum_yy);
    });

    if (step < L.block - 1) continue;  // the window of the first output row is not full yet

    // 3. Border-extend the column sums, sum block_size columns, finish in float64.
    for (int e = 0; e < L.ext_count; ++e) {
      const int x = L.ext_begin + e;
      if (x >= 0 && x < src.width) continue;
      const int from = border_index(x, src.width, border) - L.ext_begin;
      sum_xx[e] = sum_xx[from];
      sum_xy[e] = sum_xy[from];
      sum_yy[e] = sum_yy[from];
    }
    float* out = job.out.row(j - L.radius - job.roi.y);
    for_each_lane_block<double>(static_cast<std::size_t>(job.roi.width), [&](auto dd,
                                                                              std::size_t x) {
      const hn::Rebind<std::int32_t, decltype(dd)> di;
      const hn::Rebind<float, decltype(dd)> df;
      auto a = hn::LoadU(di, sum_xx + x);
      auto b = hn::LoadU(di, sum_xy + x);
      auto c = hn::LoadU(di, sum_yy + x);
      for (int t = 1; t < L.block; ++t) {
        a = hn::Add(a, hn::LoadU(di, sum_xx + x + t));
        b = hn::Add(b, hn::LoadU(di, sum_xy + x + t));
        c = hn::Add(c, hn::LoadU(di, sum_yy + x + t));
      }
      const auto ad = hn::PromoteTo(dd, a);
      const auto bd = hn::PromoteTo(dd, b);
      const auto cd = hn::PromoteTo(dd, c);
      const auto det = hn::Sub(hn::Mul(ad, cd), hn::Mul(bd, bd));
      const auto trace = hn::Add(ad, cd);
      const auto r = hn::Mul(hn::Sub(det, hn::Mul(hn::Set(dd, k), hn::Mul(trace, trace))),
                             hn::Set(dd, scale));
      hn::StoreU(hn::DemoteTo(df, r), df, out + x);
    });
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace sightline::harris_kernel::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sightline::harris_kernel::simd {

HWY_EXPORT(ResponseRows);

std::size_t workspace_bytes(const Job& job) noexcept {
  return Layout(job).total_elements() * sizeof(std::int32_t);
}

void response_rows(const Job& job, int row_begin, int row_end, void* workspace) noexcept {
  if (row_begin >= row_end) return;
  HWY_DYNAMIC_DISPATCH(ResponseRows)(job, row_begin, row_end, workspace);
}

}  // namespace sightline::harris_kernel::simd
#endif
