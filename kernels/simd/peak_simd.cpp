// SIMD peak search of a correlation surface: one Highway body compiled for every target.
//
// The cells outside the exclusion box are, in row-major order, contiguous runs of the flat surface
// (before the box, between its rows, after it: six for the tracker's 5 x 5 box). Two passes over
// those runs: the highest value by lane-wise maxima (a run shorter than a vector by scalar maxima,
// the last partial vector of a longer one overlapping the vector before it), then the first cell
// equal to it. With no NaN the first equal cell is the reference's first strictly higher one, ties
// included; no arithmetic happens, so the index is the same on every target. The branchy one-pass
// search it replaces mispredicted at every new best score and cost more than the refinement.
#include "kernels/simd/peak_simd.hpp"

#include <algorithm>
#include <limits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/peak_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace sightline::peak_kernel::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Calls visit(begin, end) for each run of cells outside the box (clipped to the surface), in
// row-major order, until it returns true; returns whether one did. Compiled per target like its
// callers, so that their visits inline.
template <class Visit>
HWY_INLINE bool ForEachOutsideRun(int side, Exclusion e, Visit&& visit) {
  const int count = side * side;
  const int x0 = std::max(e.x0, 0), x1 = std::min(e.x1, side - 1);
  const int y0 = std::max(e.y0, 0), y1 = std::min(e.y1, side - 1);
  if (x0 > x1 || y0 > y1) return visit(0, count);
  auto run = [&](int begin, int end) { return begin < end && visit(begin, end); };
  if (run(0, y0 * side + x0)) return true;
  for (int y = y0; y < y1; ++y)
    if (run(y * side + x1 + 1, (y + 1) * side + x0)) return true;
  return run(y1 * side + x1 + 1, count);
}

int FirstMaximum(const float* surface, int side, Exclusion exclusion) {
  const hn::ScalableTag<float> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  auto vmax = hn::Set(d, -std::numeric_limits<float>::infinity());
  float smax = -std::numeric_limits<float>::infinity();
  bool any = false;
  ForEachOutsideRun(side, exclusion, [&](int begin, int end) {
    any = true;
    if (end - begin < lanes) {
      for (int i = begin; i < end; ++i) smax = surface[i] > smax ? surface[i] : smax;
      return false;
    }
    int i = begin;
    for (; i + lanes <= end; i += lanes) vmax = hn::Max(vmax, hn::LoadU(d, surface + i));
    if (i < end) vmax = hn::Max(vmax, hn::LoadU(d, surface + end - lanes));
    return false;
  });
  if (!any) return -1;
  const float best = std::max(hn::GetLane(hn::MaxOfLanes(d, vmax)), smax);
  const auto target = hn::Set(d, best);
  int found = -1;  // stays -1 only with a NaN in the runs, which the contract excludes
  ForEachOutsideRun(side, exclusion, [&](int begin, int end) {
    if (end - begin < lanes) {
      for (int i = begin; i < end; ++i)
        if (surface[i] == best) {
          found = i;
          return true;
        }
      return false;
    }
    int i = begin;
    for (; i + lanes <= end; i += lanes) {
      const intptr_t at = hn::FindFirstTrue(d, hn::Eq(hn::LoadU(d, surface + i), target));
      if (at >= 0) {
        found = i + static_cast<int>(at);
        return true;
      }
    }
    if (i < end) {  // the lanes before i were searched above
      const intptr_t at = hn::FindFirstTrue(d, hn::Eq(hn::LoadU(d, surface + end - lanes), target));
      if (at >= 0) {
        found = end - lanes + static_cast<int>(at);
        return true;
      }
    }
    return false;
  });
  return found;
}

}  // namespace HWY_NAMESPACE
}  // namespace sightline::peak_kernel::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sightline::peak_kernel::simd {

HWY_EXPORT(FirstMaximum);

int first_maximum(const float* surface, int side, Exclusion exclusion) noexcept {
  return HWY_DYNAMIC_DISPATCH(FirstMaximum)(surface, side, exclusion);
}

}  // namespace sightline::peak_kernel::simd
#endif
