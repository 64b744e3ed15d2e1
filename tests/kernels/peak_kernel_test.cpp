// The SIMD peak search equals fallback/peak.hpp's reference on every compiled target: the same
// index for random surfaces full of ties (scores on a coarse grid, +0 and -0 among them), every
// side from a single cell to wider than two 512-bit vectors, and exclusion boxes inside, across the
// edges, covering everything and absent.
#include <vector>

#include "fallback/peak.hpp"
#include "kernel_test_support.hpp"
#include "kernels/simd/peak_simd.hpp"

namespace sightline::kernel_test {
namespace {

using namespace peak_kernel;

class PeakKernel : public EveryTarget {};

TEST_P(PeakKernel, EqualsReferenceOnSurfacesWithTiesAndExclusions) {
  const std::uint32_t seed = test_seed();
  std::mt19937 rng(seed);
  const int n = cases(4000);
  int excluded_all = 0, ties = 0;
  for (int i = 0; i < n; ++i) {
    const int side = uniform(rng, 1, 41);
    const int levels = uniform(rng, 1, 64);  // few levels: many cells share the highest score
    std::vector<float> surface(static_cast<std::size_t>(side) * side);
    for (float& v : surface) {
      v = static_cast<float>(uniform(rng, 0, levels)) / static_cast<float>(levels);
      if (v == 0.0f && rng() % 2) v = -0.0f;
    }
    Exclusion box;  // none
    if (rng() % 4 != 0) {
      const int cx = uniform(rng, -3, side + 2), cy = uniform(rng, -3, side + 2),
                r = uniform(rng, 0, 4);
      box = {cx - r, cy - r, cx + r, cy + r};
    }
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": side " << side << " levels " << levels
                 << " box " << box.x0 << "," << box.y0 << ".." << box.x1 << "," << box.y1);
    const int expected = first_maximum_reference(surface.data(), side, box);
    ASSERT_EQ(peak_kernel::simd::first_maximum(surface.data(), side, box), expected);
    if (expected < 0) {
      ++excluded_all;
    } else {
      int equal = 0;
      for (float v : surface) equal += v == surface[static_cast<std::size_t>(expected)];
      ties += equal > 1;
    }
  }
  // The cases reach what they are for: boxes that cover the surface, and tied maxima.
  EXPECT_GT(excluded_all, 0);
  EXPECT_GT(ties, n / 4);
}

TEST_P(PeakKernel, FindsTheFirstOfEqualMaximaOutsideTheBox) {
  const int side = 17;  // the default search radius's surface
  std::vector<float> surface(side * side, 0.25f);
  surface[5 * side + 9] = 0.9f;  // the best, inside the box
  surface[5 * side + 12] =
      0.6f;  // just outside the box's right edge (x = 11), tied with later cells
  surface[16 * side + 16] = 0.6f;
  surface[2 * side + 3] = 0.6f;  // earliest in row-major order: the answer
  EXPECT_EQ(peak_kernel::simd::first_maximum(surface.data(), side, {}), 5 * side + 9);
  EXPECT_EQ(peak_kernel::simd::first_maximum(surface.data(), side, {7, 3, 11, 7}), 2 * side + 3);
  EXPECT_EQ(first_maximum_reference(surface.data(), side, {7, 3, 11, 7}), 2 * side + 3);
  EXPECT_EQ(peak_kernel::simd::first_maximum(surface.data(), side, {-5, -5, side + 5, side + 5}),
            -1);
}

INSTANTIATE_TEST_SUITE_P(Targets, PeakKernel, ::testing::ValuesIn(targets_under_test()),
                         target_test_name);

}  // namespace
}  // namespace sightline::kernel_test
