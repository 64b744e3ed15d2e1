// SIMD Harris response: one Highway body compiled for every target (foreach_target.h).
//
// Fused row pipeline, no full-image intermediates. For each border-extended row j of the strip:
//   1. vertical Sobel pass over the three source rows: vs = a + 2b + c, vd = c - a  (int16: at most
//      1020 in magnitude, so the next pass reads half the bytes)
//   2. horizontal pass: Ix = vs[x+1] - vs[x-1], Iy = vd[x-1] + 2 vd[x] + vd[x+1]; the products
//      Ixx, Ixy, Iyy go into a ring of block_size rows, and the column sums V are updated by
//      V += new - old (exact integers, so the running sum never drifts);
//   3. once the ring holds a full window: V is border-extended, summed over block_size columns and
//      finished in float64 exactly as harris_kernel::finish() does.
// Columns outside the image are never computed: they are copies of the mapped in-image column
// (border_index), which is what cv::cornerHarris's staged borders mean.
#include "kernels/simd/harris_simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "kernels/simd/widest_vector.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/harris_simd.cpp"
#include <hwy/cache_control.h>
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#ifndef SIGHTLINE_HARRIS_SIMD_LAYOUT
#define SIGHTLINE_HARRIS_SIMD_LAYOUT
namespace sightline::harris_kernel::simd {
namespace {

// Spare elements after every scratch row, so that whole vectors may run past a row's end: four of
// the widest vectors (64 on x86).
constexpr std::size_t kSlack = 4 * sightline::simd::kWidestVectorBytes / sizeof(std::int32_t);

// Outputs at least this large bypass the caches (streaming stores).
constexpr std::size_t kStreamBytes = std::size_t{1} << 20;

constexpr std::size_t round_up(std::size_t n, std::size_t a) { return (n + a - 1) / a * a; }

// The geometry of one job: which image columns carry products, and the scratch rows' lengths.
struct Layout {
  int radius, block;
  int ext_begin;  // first border-extended column of the output window: roi.x - radius
  int ext_count;  // roi.width + 2 radius
  int col_begin;  // product columns [col_begin, col_end) = extended columns inside the image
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

// The sum of block consecutive column sums starting at row + 0 (the window's horizontal extent).
template <class D>
HWY_INLINE hn::Vec<D> WindowSum(D d, const std::int32_t* row, int block) {
  auto sum = hn::LoadU(d, row);
  for (int t = 1; t < block; ++t) sum = hn::Add(sum, hn::LoadU(d, row + t));
  return sum;
}

// harris_kernel::finish() on vectors: the same float64 operations in the same order.
template <bool kStream = false, class DD>
HWY_INLINE void Finish(DD dd, hn::Vec<DD> a, hn::Vec<DD> b, hn::Vec<DD> c, double k, double scale,
                       float* out) {
  const hn::Rebind<float, DD> df;
  const auto det = hn::Sub(hn::Mul(a, c), hn::Mul(b, b));
  const auto trace = hn::Add(a, c);
  const auto r =
      hn::Mul(hn::Sub(det, hn::Mul(hn::Set(dd, k), hn::Mul(trace, trace))), hn::Set(dd, scale));
  auto demoted = hn::DemoteTo(df, r);
#if HWY_TARGET == HWY_SCALAR || HWY_TARGET == HWY_EMU128
  // These targets' DemoteTo clamps to +-FLT_MAX (a C++ cast out of range is undefined); the
  // reference rounds as IEEE 754 does: from halfway between FLT_MAX and 2^128 on, +-inf.
  // The double mask crosses to float lanes as a demoted 0 / 1.
  const auto flag =
      hn::IfThenElseZero(hn::Ge(hn::Abs(r), hn::Set(dd, 0x1.ffffffp+127)), hn::Set(dd, 1.0));
  const auto overflow = hn::Gt(hn::DemoteTo(df, flag), hn::Zero(df));
  demoted = hn::IfThenElse(overflow, hn::CopySign(hn::Set(df, HUGE_VALF), demoted), demoted);
#endif
  if constexpr (kStream) {
    hn::Stream(demoted, df, out);
  } else {
    hn::StoreU(demoted, df, out);
  }
}

// kBlock > 0 fixes the block size at compile time (the horizontal window sum unrolls); 0 reads it
// from the job.
template <int kBlock>
HWY_INLINE void ResponseRowsFor(const Job& job, int row_begin, int row_end, void* workspace,
                                RowsWritten written) {
  const Layout L(job);
  const int block = kBlock > 0 ? kBlock : L.block;
  [[maybe_unused]] const bool stream =
      !job.cached_output &&
      static_cast<std::size_t>(job.roi.width) * job.roi.height * sizeof(float) >= kStreamBytes;
  const GrayView src = job.src;
  const Border border = job.params.border;
  const int cols = L.col_end - L.col_begin;

  std::int32_t* base = static_cast<std::int32_t*>(workspace);
  std::memset(base, 0, L.total_elements() * sizeof(std::int32_t));
  // vs[k] and vd[k] are column col_begin - 1 + k; each takes grad_len int32 slots of the workspace.
  std::int16_t* vs = reinterpret_cast<std::int16_t*>(base);
  std::int16_t* vd = reinterpret_cast<std::int16_t*>(base + L.grad_len);
  std::int32_t* ring =
      base + 2 * L.grad_len;  // ring[(slot * 3 + plane) * ring_len + (col - col_begin)]
  std::int32_t* sums = ring + 3 * static_cast<std::size_t>(L.block) *
                                  L.ring_len;  // sums[plane * sum_len + (ext - ext_begin)]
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
    for_each_lane_block<std::int16_t>(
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
    // The products and running sums of int32 lanes [i, i + lanes(d)) from their gradients.
    const auto accumulate = [&](auto d, std::size_t i, auto gx, auto gy) {
      const auto update = [&](auto product, std::int32_t* ring_row, std::int32_t* sum_row) {
        const auto old = hn::LoadU(d, ring_row + i);
        hn::StoreU(product, d, ring_row + i);
        std::int32_t* s = sum_row + sum_offset + i;
        hn::StoreU(hn::Add(hn::LoadU(d, s), hn::Sub(product, old)), d, s);
      };
      update(hn::Mul(gx, gx), ring_xx, sum_xx);
      update(hn::Mul(gx, gy), ring_xy, sum_xy);
      update(hn::Mul(gy, gy), ring_yy, sum_yy);
    };
    std::size_t i = 0;
#if HWY_TARGET != HWY_SCALAR
    {
      // Gradients in int16 (|I| <= 1020) on whole vectors, widened half by half for the products.
      const hn::ScalableTag<std::int16_t> d16;
      const hn::Half<decltype(d16)> d16h;
      const hn::Rebind<std::int32_t, decltype(d16h)> d32;
      const std::size_t lanes = hn::Lanes(d16), half = lanes / 2;
      for (; i + lanes <= static_cast<std::size_t>(cols); i += lanes) {
        const auto gx = hn::Sub(hn::LoadU(d16, vs + i + 2), hn::LoadU(d16, vs + i));
        const auto gy = hn::Add(hn::Add(hn::LoadU(d16, vd + i), hn::LoadU(d16, vd + i + 2)),
                                hn::ShiftLeft<1>(hn::LoadU(d16, vd + i + 1)));
        accumulate(d32, i, hn::PromoteTo(d32, hn::LowerHalf(d16h, gx)),
                   hn::PromoteTo(d32, hn::LowerHalf(d16h, gy)));
        accumulate(d32, i + half, hn::PromoteTo(d32, hn::UpperHalf(d16h, gx)),
                   hn::PromoteTo(d32, hn::UpperHalf(d16h, gy)));
      }
    }
#endif
    const hn::CappedTag<std::int32_t, 1> d1;
    const hn::Rebind<std::int16_t, decltype(d1)> d1_16;
    for (; i < static_cast<std::size_t>(cols); ++i) {
      const auto load = [&](const std::int16_t* p) {
        return hn::PromoteTo(d1, hn::LoadU(d1_16, p));
      };
      accumulate(
          d1, i, hn::Sub(load(vs + i + 2), load(vs + i)),
          hn::Add(hn::Add(load(vd + i), load(vd + i + 2)), hn::ShiftLeft<1>(load(vd + i + 1))));
    }

    if (step < L.block - 1) continue;  // the window of the first output row is not full yet

    // 3. Border-extend the column sums, sum block_size columns, finish in float64.
    //    Only the at most 2 radius extended columns outside the image are copies.
    const auto extend = [&](int e_begin, int e_end) {
      for (int e = e_begin; e < e_end; ++e) {
        const int from = border_index(L.ext_begin + e, src.width, border) - L.ext_begin;
        sum_xx[e] = sum_xx[from];
        sum_xy[e] = sum_xy[from];
        sum_yy[e] = sum_yy[from];
      }
    };
    extend(0, L.col_begin - L.ext_begin);
    extend(L.col_end - L.ext_begin, L.ext_count);
    float* out = job.out.row(j - L.radius - job.roi.y);
    const std::size_t width = static_cast<std::size_t>(job.roi.width);
    std::size_t x = 0;
#if HWY_TARGET != HWY_SCALAR
    {
      // Whole int32 vectors for the window sums; each half is finished in float64.
      const hn::ScalableTag<std::int32_t> di;
      const hn::Half<decltype(di)> dh;
      const hn::Rebind<double, decltype(dh)> dd;
      const std::size_t lanes = hn::Lanes(di), half = lanes / 2;
      // An output larger than the caches is written with streaming stores (no read-for-ownership
      // of lines that are only overwritten): 15% of the time at 640x480. Smaller outputs stay
      // cached for whoever reads them next.
      if (stream && half * sizeof(float) >= 16 &&
          reinterpret_cast<std::uintptr_t>(out) % (half * sizeof(float)) == 0) {
        for (; x + lanes <= width; x += lanes) {
          const auto a = WindowSum(di, sum_xx + x, block);
          const auto b = WindowSum(di, sum_xy + x, block);
          const auto c = WindowSum(di, sum_yy + x, block);
          Finish<true>(dd, hn::PromoteTo(dd, hn::LowerHalf(dh, a)),
                       hn::PromoteTo(dd, hn::LowerHalf(dh, b)),
                       hn::PromoteTo(dd, hn::LowerHalf(dh, c)), k, scale, out + x);
          Finish<true>(dd, hn::PromoteTo(dd, hn::UpperHalf(dh, a)),
                       hn::PromoteTo(dd, hn::UpperHalf(dh, b)),
                       hn::PromoteTo(dd, hn::UpperHalf(dh, c)), k, scale, out + x + half);
        }
      }
      for (; x + lanes <= width; x += lanes) {
        const auto a = WindowSum(di, sum_xx + x, block);
        const auto b = WindowSum(di, sum_xy + x, block);
        const auto c = WindowSum(di, sum_yy + x, block);
        Finish(dd, hn::PromoteTo(dd, hn::LowerHalf(dh, a)), hn::PromoteTo(dd, hn::LowerHalf(dh, b)),
               hn::PromoteTo(dd, hn::LowerHalf(dh, c)), k, scale, out + x);
        Finish(dd, hn::PromoteTo(dd, hn::UpperHalf(dh, a)), hn::PromoteTo(dd, hn::UpperHalf(dh, b)),
               hn::PromoteTo(dd, hn::UpperHalf(dh, c)), k, scale, out + x + half);
      }
    }
#endif
    const hn::CappedTag<double, 1> dd1;
    const hn::Rebind<std::int32_t, decltype(dd1)> di1;
    for (; x < width; ++x) {
      Finish(dd1, hn::PromoteTo(dd1, WindowSum(di1, sum_xx + x, block)),
             hn::PromoteTo(dd1, WindowSum(di1, sum_xy + x, block)),
             hn::PromoteTo(dd1, WindowSum(di1, sum_yy + x, block)), k, scale, out + x);
    }
    if (written.call) written.call(written.context, j - L.radius - job.roi.y + 1);
  }
}

void ResponseRows(const Job& job, int row_begin, int row_end, void* workspace,
                  RowsWritten written) {
  switch (job.params.block_size) {
    case 3:
      return ResponseRowsFor<3>(job, row_begin, row_end, workspace, written);
    case 5:
      return ResponseRowsFor<5>(job, row_begin, row_end, workspace, written);
    case 7:
      return ResponseRowsFor<7>(job, row_begin, row_end, workspace, written);
    default:
      return ResponseRowsFor<0>(job, row_begin, row_end, workspace, written);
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

void response_rows(const Job& job, int row_begin, int row_end, void* workspace,
                   RowsWritten written) noexcept {
  if (row_begin >= row_end) return;
  HWY_DYNAMIC_DISPATCH(ResponseRows)(job, row_begin, row_end, workspace, written);
  hwy::FlushStream();  // streaming stores are visible to other threads after this fence
}

}  // namespace sightline::harris_kernel::simd
#endif
