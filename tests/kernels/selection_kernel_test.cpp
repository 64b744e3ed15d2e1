// The SIMD candidate pass equals fallback/selection.hpp's reference to the bit, on every compiled
// target: the same candidates in the same order, the same peak and finiteness, for random responses
// (Harris responses of random images, and raw values with plateaus, zeros, negatives, subnormals,
// infinities and NaNs), areas, strips and thresholds.
#include <limits>
#include <vector>

#include "fallback/harris.hpp"
#include "fallback/selection.hpp"
#include "kernel_test_support.hpp"
#include "kernels/simd/selection_simd.hpp"

namespace sightline::kernel_test {
namespace {

using namespace selection_kernel;

struct Response {
  int width, height, stride;  // stride in floats
  std::vector<float> values;
  FloatView view() const {
    return {values.data(), static_cast<std::ptrdiff_t>(stride * sizeof(float)), width, height};
  }
};

Response random_response(std::mt19937& rng, int width, int height, bool non_finite) {
  Response r{width, height, width + (rng() % 2 ? uniform(rng, 1, 9) : 0), {}};
  r.values.assign(static_cast<std::size_t>(r.stride) * height,
                  std::numeric_limits<float>::quiet_NaN());
  if (rng() % 2) {  // a Harris response: realistic peaks
    const Image img = make_image(width, height, kTextures[rng() % 5], rng());
    harris_kernel::Params p;
    p.block_size = 3 + 2 * uniform(rng, 0, 2);
    harris_kernel::response_reference(
        img.view(), {0, 0, width, height}, p,
        {r.values.data(), static_cast<std::ptrdiff_t>(r.stride * sizeof(float)), width, height});
  } else {  // small integers as floats: many plateaus and ties, some exotic values
    const float exotic[] = {0.0f,
                            -0.0f,
                            std::numeric_limits<float>::denorm_min(),
                            1e-40f,
                            -1.0f,
                            std::numeric_limits<float>::max(),
                            -std::numeric_limits<float>::max()};
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        float v = static_cast<float>(uniform(rng, -3, 12));
        if (rng() % 16 == 0) v = exotic[rng() % std::size(exotic)];
        r.values[static_cast<std::size_t>(y) * r.stride + x] = v;
      }
  }
  if (non_finite) {
    const float bad[] = {
        std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
        std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::quiet_NaN()};
    const int x = uniform(rng, 0, width - 1), y = uniform(rng, 0, height - 1);
    r.values[static_cast<std::size_t>(y) * r.stride + x] = bad[rng() % 4];
  }
  return r;
}

struct Pass {
  StripResult result;
  std::vector<std::int32_t> x, y;
  std::vector<float> value;
};

template <class Run>
Pass run_pass(const Run& run, const Response& r, Rect area, int y_begin, int y_end,
              const Thresholds& t) {
  const int area_rows =
      std::max(0, std::min(y_end, area.y + area.height) - std::max(y_begin, area.y));
  const std::size_t capacity = max_candidates(area.width, area_rows) + kBufferSlack;
  Pass p;
  p.x.assign(capacity, -1);
  p.y.assign(capacity, -1);
  p.value.assign(capacity, -1.0f);
  p.result = run(r.view(), area, y_begin, y_end, t,
                 CandidateBuffer{p.x.data(), p.y.data(), p.value.data()});
  return p;
}

::testing::AssertionResult same_pass(const Pass& e, const Pass& a) {
  if (e.result.finite != a.result.finite)
    return ::testing::AssertionFailure()
           << "finite: reference " << e.result.finite << ", simd " << a.result.finite;
  if (!e.result.finite) return ::testing::AssertionSuccess();  // nothing else is specified
  if (std::bit_cast<std::uint32_t>(e.result.peak) != std::bit_cast<std::uint32_t>(a.result.peak))
    return ::testing::AssertionFailure()
           << "peak: reference " << e.result.peak << ", simd " << a.result.peak;
  if (e.result.count != a.result.count)
    return ::testing::AssertionFailure()
           << "count: reference " << e.result.count << ", simd " << a.result.count;
  for (std::size_t i = 0; i < e.result.count; ++i)
    if (e.x[i] != a.x[i] || e.y[i] != a.y[i] ||
        std::bit_cast<std::uint32_t>(e.value[i]) != std::bit_cast<std::uint32_t>(a.value[i]))
      return ::testing::AssertionFailure()
             << "candidate " << i << ": reference (" << e.x[i] << ", " << e.y[i] << ") "
             << e.value[i] << ", simd (" << a.x[i] << ", " << a.y[i] << ") " << a.value[i];
  return ::testing::AssertionSuccess();
}

class SelectionKernel : public EveryTarget {};

TEST_P(SelectionKernel, EqualsReferenceOnRandomResponsesAreasStripsAndThresholds) {
  const std::uint32_t seed = test_seed();
  std::mt19937 rng(seed);
  const int n = cases(120);
  for (int i = 0; i < n; ++i) {
    const int width = rng() % 2 ? special_size(rng) : uniform(rng, 1, 300);
    const int height = rng() % 3 == 0 ? special_size(rng) : uniform(rng, 1, 120);
    const bool non_finite = rng() % 6 == 0;
    const Response r = random_response(rng, width, height, non_finite);
    Rect area{0, 0, width, height};
    if (rng() % 2) {
      area.x = uniform(rng, 0, width - 1);
      area.y = uniform(rng, 0, height - 1);
      area.width = uniform(rng, 0, width - area.x);
      area.height = uniform(rng, 0, height - area.y);
    }
    Thresholds t;
    t.relative = rng() % 3 == 0 ? 0.0 : std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    t.min_strength = rng() % 2 ? 0.0 : std::uniform_real_distribution<double>(-1e-6, 4.0)(rng);
    const int y_begin = rng() % 2 ? 0 : uniform(rng, 0, height - 1);
    const int y_end = rng() % 2 ? height : uniform(rng, y_begin + 1, height);
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": " << width << "x" << height << " area "
                 << area.x << "," << area.y << " " << area.width << "x" << area.height << " rows "
                 << y_begin << ".." << y_end << " min " << t.min_strength << " relative "
                 << t.relative << (non_finite ? " non-finite" : ""));
    const Pass expected = run_pass(candidates_reference, r, area, y_begin, y_end, t);
    ASSERT_TRUE(same_pass(
        expected, run_pass(selection_kernel::simd::candidates, r, area, y_begin, y_end, t)));
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, SelectionKernel, ::testing::ValuesIn(targets_under_test()),
                         target_test_name);

}  // namespace
}  // namespace sightline::kernel_test
