// SIMD candidate pass of feature selection: one Highway body compiled for every target.
//
// Every pixel of the area costs one load and three operations; only vectors with a lane at or above
// the row's pass level max(floor(y), smallest positive float) (a few percent of them once the floor
// has risen to the relative threshold) go further. Per vector c of a row, on its bits as int32:
//   pass   bits >= bits(pass level): for floats >= +0 the bits order as the values do, negative
//          floats are negative ints; +inf and +NaN pass too, and reach the peak
//   high   unsigned max of the bits: >= bits(-inf) means -inf/-NaN somewhere
// then, for a vector with a lane that passes,
//   peak   signed max of the passing lanes' bits (fallback/selection.hpp: the peak of pixels at or
//          above the pass level); >= bits(+inf) means +inf/+NaN somewhere
//   earlier = max(above[x-1], above[x], above[x+1], row[x-1], +0)
//   later   = max(below[x-1], below[x], below[x+1], row[x+1], floor(y))
//   candidate  <=>  c > earlier  and  c >= later
// which is the reference's test for non-NaN values (c > 0 and c >= floor folded into the maxima).
// With a NaN anywhere the pass reports finite = false and the caller throws, so NaN semantics never
// reach a result. The row's peak is reduced across lanes at the row's end, for the next row's
// floor. Columns 0 and width-1, rows 0 and height-1 and interiors narrower than a vector take the
// reference's per-pixel test; the last partial vector of a row overlaps the previous one, its
// already-tested lanes masked off.
#include "kernels/simd/selection_simd.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/selection_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace sightline::selection_kernel::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr std::int32_t kAbsMask = 0x7fffffff;
constexpr std::int32_t kPositiveInfinity = 0x7f800000;    // bits of +inf
constexpr std::uint32_t kNegativeInfinity = 0xff800000u;  // bits of -inf

#include "kernels/simd/sizeless-inl.hpp"
// Sizeless vectors cannot be members: there the accumulators refer to locals of Candidates().
#if SIGHTLINE_SIZELESS_VECTORS
template <class V>
using Accumulator = V&;
#else
template <class V>
using Accumulator = V;
#endif

struct Accumulators {
  Accumulator<hn::Vec<hn::ScalableTag<std::int32_t>>>
      peak;  // signed max of the passing lanes' bits, from +0
  Accumulator<hn::Vec<hn::ScalableTag<std::uint32_t>>> high;  // unsigned max of the area's bits
  Accumulator<hn::Vec<hn::ScalableTag<std::int32_t>>>
      other;  // signed max of |bits| outside the area
};

// Every value of row[begin, end) (outside the area) into the finiteness accumulator.
HWY_INLINE void CheckSpan(const float* row, int begin, int end, Accumulators& acc, bool& finite) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto abs_mask = hn::Set(di, kAbsMask);
  int x = begin;
  for (; x + lanes <= end; x += lanes) {
    acc.other = hn::Max(acc.other, hn::And(hn::BitCast(di, hn::LoadU(d, row + x)), abs_mask));
  }
  for (; x < end; ++x) finite = finite && std::isfinite(row[x]);
}

// The reference's per-pixel test with its peak and finiteness, for the edges.
HWY_INLINE void ScalarPixel(const float* above, const float* row, const float* below, int x, int y,
                            int width, float floor, StripResult& r, bool& finite,
                            CandidateBuffer out) {
  const float v = row[x];
  finite = finite && std::isfinite(v);
  if (v >= pass_level(floor) && v > r.peak) r.peak = v;
  if (!is_candidate(above, row, below, x, width, floor)) return;
  out.x[r.count] = x;
  out.y[r.count] = y;
  out.value[r.count] = v;
  ++r.count;
}

// One interior row of the area: x in [begin, end), 1 <= begin, end <= width - 1, above and below
// rows present, end - begin >= lanes. Blocks of four vectors share one pass test (a max and a
// compare), so a block without a passing lane costs little more than its loads.
HWY_INLINE void InteriorRow(const float* above, const float* row, const float* below, int y,
                            int begin, int end, float floor, Accumulators& acc, StripResult& r,
                            CandidateBuffer out) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::RebindToUnsigned<decltype(d)> du;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto zero = hn::Zero(d);
  const auto floor_v = hn::Set(d, floor);
  // bits > bits(pass level) - 1: the pass level is positive, so its bits are at least 1.
  const auto pass_bits = hn::Set(di, std::bit_cast<std::int32_t>(pass_level(floor)) - 1);
  // The test of the vector c at x, whose bits are already in acc.high.
  const auto test = [&](int x, hn::Vec<decltype(d)> c, auto keep) {
    const auto bits = hn::BitCast(di, c);
    const auto pass = hn::Gt(bits, pass_bits);
    if (hn::AllFalse(di, pass)) return;
    acc.peak = hn::Max(acc.peak, hn::IfThenElseZero(pass, bits));
    const auto earlier =
        hn::Max(hn::Max(hn::Max(hn::LoadU(d, above + x - 1), hn::LoadU(d, above + x)),
                        hn::Max(hn::LoadU(d, above + x + 1), hn::LoadU(d, row + x - 1))),
                zero);
    const auto later =
        hn::Max(hn::Max(hn::Max(hn::LoadU(d, below + x - 1), hn::LoadU(d, below + x)),
                        hn::Max(hn::LoadU(d, below + x + 1), hn::LoadU(d, row + x + 1))),
                floor_v);
    const auto m = keep(hn::And(hn::Gt(c, earlier), hn::Ge(c, later)));
    if (hn::AllFalse(d, m)) return;
#if HWY_TARGET <= HWY_AVX3
    // AVX-512 compresses in one instruction, without the lane loop's mispredicted exit: a dense
    // selection (relative threshold 1e-4, the closed loop's) took 0.25 ms at 640 x 480 with the
    // loop and 0.15 ms with this; a sparse one (1%) is unchanged. Stores may fill a whole vector
    // past the count: the buffers have kBufferSlack elements beyond the bound.
    const auto mi = hn::RebindMask(di, m);
    hn::CompressStore(hn::Add(hn::Iota(di, 0), hn::Set(di, x)), mi, di, out.x + r.count);
    hn::StoreU(hn::Set(di, y), di, out.y + r.count);
    r.count += hn::CompressStore(c, m, d, out.value + r.count);
#else
    // Their lanes one by one from the mask's bits: Highway 1.0.3's Compress on AVX2 and SSE4 builds
    // its lookup table on the stack at every call.
    std::uint8_t mask_bytes[8] = {};
    hn::StoreMaskBits(d, m, mask_bytes);
    std::uint64_t lanes_set = 0;
    std::memcpy(&lanes_set, mask_bytes, sizeof(lanes_set));
    for (; lanes_set != 0; lanes_set &= lanes_set - 1) {
      const int lane = std::countr_zero(lanes_set);
      out.x[r.count] = x + lane;
      out.y[r.count] = y;
      out.value[r.count] = row[x + lane];
      ++r.count;
    }
#endif
  };
  const auto all = [](auto m) { return m; };
  const auto single = [&](int x, auto keep) {
    const auto c = hn::LoadU(d, row + x);
    acc.high = hn::Max(acc.high, hn::BitCast(du, c));
    test(x, c, keep);
  };
  int x = begin;
  for (; x + 4 * lanes <= end; x += 4 * lanes) {
    const auto c0 = hn::LoadU(d, row + x), c1 = hn::LoadU(d, row + x + lanes);
    const auto c2 = hn::LoadU(d, row + x + 2 * lanes), c3 = hn::LoadU(d, row + x + 3 * lanes);
    acc.high = hn::Max(acc.high, hn::Max(hn::Max(hn::BitCast(du, c0), hn::BitCast(du, c1)),
                                         hn::Max(hn::BitCast(du, c2), hn::BitCast(du, c3))));
    const auto top = hn::Max(hn::Max(hn::BitCast(di, c0), hn::BitCast(di, c1)),
                             hn::Max(hn::BitCast(di, c2), hn::BitCast(di, c3)));
    if (hn::AllFalse(di, hn::Gt(top, pass_bits))) continue;
    test(x, c0, all);
    test(x + lanes, c1, all);
    test(x + 2 * lanes, c2, all);
    test(x + 3 * lanes, c3, all);
  }
  for (; x + lanes <= end; x += lanes) single(x, all);
  if (x < end) {
    // The last vector ends at `end`; its first lanes were tested by the previous one.
    const auto tested = hn::FirstN(d, static_cast<std::size_t>(x - (end - lanes)));
    single(end - lanes, [&](auto m) { return hn::AndNot(tested, m); });
  }
}

StripResult Candidates(FloatView response, Rect area, int y_begin, int y_end,
                       const Thresholds& thresholds, CandidateBuffer out) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::RebindToUnsigned<decltype(d)> du;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const int width = response.width, height = response.height;
  auto peak = hn::Zero(di), other = hn::Zero(di);
  auto high = hn::Zero(du);
  Accumulators acc{peak, high, other};
  StripResult r;
  bool finite = true;
  const int x0 = area.x, x1 = area.x + area.width;
  // Interior columns: both horizontal neighbours inside the image.
  const int in0 = std::max(x0, 1), in1 = std::min(x1, width - 1);
  for (int y = y_begin; y < y_end; ++y) {
    const float* row = response.row(y);
    if (area.empty() || y < area.y || y >= area.y + area.height) {
      CheckSpan(row, 0, width, acc, finite);
      continue;
    }
    CheckSpan(row, 0, x0, acc, finite);
    const float* above = y > 0 ? response.row(y - 1) : nullptr;
    const float* below = y + 1 < height ? response.row(y + 1) : nullptr;
    const float floor = row_floor(thresholds, r.peak);
    if (above == nullptr || below == nullptr || in1 - in0 < lanes) {
      for (int x = x0; x < x1; ++x)
        ScalarPixel(above, row, below, x, y, width, floor, r, finite, out);
    } else {
      if (x0 < in0) ScalarPixel(above, row, below, x0, y, width, floor, r, finite, out);
      InteriorRow(above, row, below, y, in0, in1, floor, acc, r, out);
      if (in1 < x1) ScalarPixel(above, row, below, in1, y, width, floor, r, finite, out);
      // The lanes' peak: bits of a float >= +0 (+0 when nothing positive), +inf/NaN aside.
      const std::int32_t bits = hn::GetLane(hn::MaxOfLanes(di, acc.peak));
      const float peak = std::bit_cast<float>(std::min(bits, kPositiveInfinity));
      if (peak > r.peak) r.peak = peak;
    }
    CheckSpan(row, x1, width, acc, finite);
  }
  r.finite = finite && hn::GetLane(hn::MaxOfLanes(di, acc.peak)) < kPositiveInfinity &&
             hn::GetLane(hn::MaxOfLanes(du, acc.high)) < kNegativeInfinity &&
             hn::GetLane(hn::MaxOfLanes(di, acc.other)) < kPositiveInfinity;
  return r;
}

}  // namespace HWY_NAMESPACE
}  // namespace sightline::selection_kernel::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sightline::selection_kernel::simd {

HWY_EXPORT(Candidates);

StripResult candidates(FloatView response, Rect area, int y_begin, int y_end,
                       const Thresholds& thresholds, CandidateBuffer out) noexcept {
  if (y_begin >= y_end) return {};
  return HWY_DYNAMIC_DISPATCH(Candidates)(response, area, y_begin, y_end, thresholds, out);
}

}  // namespace sightline::selection_kernel::simd
#endif
