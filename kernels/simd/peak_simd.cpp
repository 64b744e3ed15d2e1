// SIMD peak search of a correlation surface: one Highway body compiled for every target.
//
// The cells outside the exclusion box are, in row-major order, at most six contiguous runs of the
// flat surface (before the box, between its rows, after it). Two passes over those runs: the
// highest value by lane-wise maxima (a run shorter than a vector by scalar maxima, the last partial
// vector of a longer one overlapping the vector before it), then the first cell equal to it. With
// no NaN the first equal cell is the reference's first strictly higher one, ties included; no
// arithmetic happens, so the index is the same on every target. The branchy one-pass search it
// replaces mispredicted at every new best score and cost more than the surface's refinement.
#include "kernels/simd/peak_simd.hpp"

#include <algorithm>
#include <limits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/peak_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#ifndef SIGHTLINE_PEAK_RUNS
#define SIGHTLINE_PEAK_RUNS
namespace sightline::peak_kernel::simd {
namespace {

struct Run {
  int begin, end;
};

// The runs of cells outside the box (clipped to the surface) in row-major order; returns their count.
int outside_runs(int side, Exclusion e, Run runs[]) {
  const int count = side * side;
  const int x0 = std::max(e.x0, 0), x1 = std::min(e.x1, side - 1);
  const int y0 = std::max(e.y0, 0), y1 = std::min(e.y1, side - 1);
  int n = 0;
  if (x0 > x1 || y0 > y1) {
    runs[n++] = {0, count};
    return n;
  }
  auto add = [&](int begin, int end) {
    if (begin < end) runs[n++] = {begin, end};
  };
  add(0, y0 * side + x0);
  for (int y = y0; y < y1; ++y) add(y * side + x1 + 1, (y + 1) * side + x0);
  add(y1 * side + x1 + 1, count);
  return n;
}

}  // namespace
}  // namespace sightline::peak_kernel::simd
#endif

HWY_BEFORE_NAMESPACE();
namespace sightline::peak_kernel::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

int FirstMaximum(const float* surface, int side, Exclusion exclusion) {
  Run runs[6];
  const int n_runs = outside_runs(side, exclusion, runs);
  if (n_runs == 0) return -1;
  const hn::ScalableTag<float> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  auto vmax = hn::Set(d, -std::numeric_limits<float>::infinity());
  float smax = -std::numeric_limits<float>::infinity();
  for (int r = 0; r < n_runs; ++r) {
    const auto [begin, end] = runs[r];
    if (end - begin < lanes) {
      for (int i = begin; i < end; ++i) smax = surface[i] > smax ? surface[i] : smax;
      continue;
    }
    int i = begin;
    for (; i + lanes <= end; i += lanes) vmax = hn::Max(vmax, hn::LoadU(d, surface + i));
    if (i < end) vmax = hn::Max(vmax, hn::LoadU(d, surface + end - lanes));
  }
  const float best = std::max(hn::GetLane(hn::MaxOfLanes(d, vmax)), smax);
  const auto target = hn::Set(d, best);
  for (int r = 0; r < n_runs; ++r) {
    const auto [begin, end] = runs[r];
    if (end - begin < lanes) {
      for (int i = begin; i < end; ++i)
        if (surface[i] == best) return i;
      continue;
    }
    int i = begin;
    for (; i + lanes <= end; i += lanes) {
      const intptr_t at = hn::FindFirstTrue(d, hn::Eq(hn::LoadU(d, surface + i), target));
      if (at >= 0) return i + static_cast<int>(at);
    }
    if (i < end) {  // the lanes before i were searched above
      const intptr_t at = hn::FindFirstTrue(d, hn::Eq(hn::LoadU(d, surface + end - lanes), target));
      if (at >= 0) return end - lanes + static_cast<int>(at);
    }
  }
  return -1;  // only with a NaN in the runs, which the contract excludes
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
