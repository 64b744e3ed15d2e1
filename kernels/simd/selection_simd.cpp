// SIMD candidate pass of feature selection: one Highway body compiled for every target.
//
// Per row of the area, on whole vectors of pixels c with the neighbours loaded at offsets -1, 0, +1
// in the rows above and below:
//   earlier = max(above[x-1], above[x], above[x+1], row[x-1], +0)
//   later   = max(below[x-1], below[x], below[x+1], row[x+1], floor)
//   candidate  <=>  c > earlier  and  c >= later
// which is the reference's test for non-NaN values (c > 0 and c >= floor folded into the maxima).
// With a NaN anywhere the pass reports finite = false and the caller throws, so NaN semantics never
// reach a result. Candidates are compressed in registers and stored as whole vectors (the buffers
// have slack), which is fast on every x86 (a memory-destination compress is microcoded on Zen 4).
// The finiteness check (the largest exponent field) and the peak come from the same loads.
// Columns 0 and width-1, rows 0 and height-1 and interiors narrower than a vector take the
// reference's per-pixel test; the last partial vector of a row overlaps the previous one, its
// already-tested lanes masked off.
#include "kernels/simd/selection_simd.hpp"

#include <algorithm>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/selection_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace sightline::selection_kernel::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr std::int32_t kAbsMask = 0x7fffffff;
constexpr std::int32_t kExponent = 0x7f800000;  // |bits| >= this: infinite or NaN

struct Accumulators {
  hn::Vec<hn::ScalableTag<float>> peak;         // lane-wise max with +0
  hn::Vec<hn::ScalableTag<std::int32_t>> bits;  // lane-wise max of |bits|
};

// Every value of row[begin, end) into the finiteness accumulator.
HWY_INLINE void CheckSpan(const float* row, int begin, int end, Accumulators& acc, bool& finite) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto abs_mask = hn::Set(di, kAbsMask);
  int x = begin;
  for (; x + lanes <= end; x += lanes) {
    acc.bits = hn::Max(acc.bits, hn::And(hn::BitCast(di, hn::LoadU(d, row + x)), abs_mask));
  }
  for (; x < end; ++x) finite = finite && std::isfinite(row[x]);
}

// The reference's per-pixel test with its peak and finiteness, for the edges.
HWY_INLINE void ScalarPixel(const float* above, const float* row, const float* below, int x, int y,
                            int width, float floor, StripResult& r, bool& finite,
                            CandidateBuffer out) {
  const float v = row[x];
  finite = finite && std::isfinite(v);
  if (v > r.peak) r.peak = v;
  if (!is_candidate(above, row, below, x, width, floor)) return;
  out.x[r.count] = x;
  out.y[r.count] = y;
  out.value[r.count] = v;
  ++r.count;
}

// One interior row of the area: x in [begin, end), 1 <= begin, end <= width - 1, above and below
// rows present, end - begin >= lanes.
HWY_INLINE void InteriorRow(const float* above, const float* row, const float* below, int y, int begin,
                            int end, float floor, Accumulators& acc, StripResult& r, CandidateBuffer out) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto zero = hn::Zero(d);
  const auto floor_v = hn::Set(d, floor);
  const auto abs_mask = hn::Set(di, kAbsMask);
  const auto row_y = hn::Set(di, y);
  const auto test = [&](int x, auto keep) {
    const auto c = hn::LoadU(d, row + x);
    const auto earlier = hn::Max(hn::Max(hn::Max(hn::LoadU(d, above + x - 1), hn::LoadU(d, above + x)),
                                         hn::Max(hn::LoadU(d, above + x + 1), hn::LoadU(d, row + x - 1))),
                                 zero);
    const auto later = hn::Max(hn::Max(hn::Max(hn::LoadU(d, below + x - 1), hn::LoadU(d, below + x)),
                                       hn::Max(hn::LoadU(d, below + x + 1), hn::LoadU(d, row + x + 1))),
                               floor_v);
    acc.peak = hn::Max(acc.peak, c);
    acc.bits = hn::Max(acc.bits, hn::And(hn::BitCast(di, c), abs_mask));
    const auto m = keep(hn::And(hn::Gt(c, earlier), hn::Ge(c, later)));
    if (hn::AllFalse(d, m)) return;
    const auto mi = hn::RebindMask(di, m);
    hn::StoreU(hn::Compress(hn::Iota(di, x), mi), di, out.x + r.count);
    hn::StoreU(row_y, di, out.y + r.count);
    hn::StoreU(hn::Compress(c, m), d, out.value + r.count);
    r.count += hn::CountTrue(d, m);
  };
  int x = begin;
  for (; x + lanes <= end; x += lanes) test(x, [](auto m) { return m; });
  if (x < end) {
    // The last vector ends at `end`; its first lanes were tested by the previous one.
    const auto tested = hn::FirstN(d, static_cast<std::size_t>(x - (end - lanes)));
    test(end - lanes, [&](auto m) { return hn::AndNot(tested, m); });
  }
}

StripResult Candidates(FloatView response, Rect area, int y_begin, int y_end, float floor,
                       CandidateBuffer out) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const int width = response.width, height = response.height;
  Accumulators acc{hn::Zero(d), hn::Zero(di)};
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
    if (above == nullptr || below == nullptr || in1 - in0 < lanes) {
      for (int x = x0; x < x1; ++x) ScalarPixel(above, row, below, x, y, width, floor, r, finite, out);
    } else {
      if (x0 < in0) ScalarPixel(above, row, below, x0, y, width, floor, r, finite, out);
      InteriorRow(above, row, below, y, in0, in1, floor, acc, r, out);
      if (in1 < x1) ScalarPixel(above, row, below, in1, y, width, floor, r, finite, out);
    }
    CheckSpan(row, x1, width, acc, finite);
  }
  const float peak = hn::GetLane(hn::MaxOfLanes(d, acc.peak));
  if (peak > r.peak) r.peak = peak;
  r.peak += 0.0f;  // -0 + 0 = +0
  r.finite = finite && hn::GetLane(hn::MaxOfLanes(di, acc.bits)) < kExponent;
  return r;
}

}  // namespace HWY_NAMESPACE
}  // namespace sightline::selection_kernel::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sightline::selection_kernel::simd {

HWY_EXPORT(Candidates);

StripResult candidates(FloatView response, Rect area, int y_begin, int y_end, float floor,
                       CandidateBuffer out) noexcept {
  if (y_begin >= y_end) return {};
  return HWY_DYNAMIC_DISPATCH(Candidates)(response, area, y_begin, y_end, floor, out);
}

}  // namespace sightline::selection_kernel::simd
#endif
