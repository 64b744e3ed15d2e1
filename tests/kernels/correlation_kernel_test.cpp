// The SIMD correlation search equals fallback/correlation.hpp's reference to the bit, on every
// compiled target: random template sizes and radii (the bounds included), frames, padded strides,
// query counts, and random splits of the queries into calls (what the core's threads do).
#include <vector>

#include "fallback/correlation.hpp"
#include "kernel_test_support.hpp"
#include "kernels/simd/correlation_simd.hpp"

namespace sightline::kernel_test {
namespace {

using correlation_kernel::Params;
using correlation_kernel::Query;

// Frame 2: frame 1 shifted by (dx, dy) (clamped at the edges) with a little noise, so the
// surfaces have real peaks.
Image shifted(const Image& a, int dx, int dy, std::uint32_t seed, int pad) {
  std::mt19937 rng(seed);
  Image b(a.width, a.height, pad);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const int sx = std::clamp(x - dx, 0, a.width - 1), sy = std::clamp(y - dy, 0, a.height - 1);
      const int v =
          a.pixels[static_cast<std::size_t>(sy) * a.stride + sx] + static_cast<int>(rng() % 5) - 2;
      b.at(x, y) = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
    }
  return b;
}

// Queries whose template and search area fit (fallback/correlation.hpp's requirements), some at the
// very edges.
std::vector<Query> random_queries(std::mt19937& rng, int width, int height, const Params& p,
                                  int count) {
  const int h = p.template_size / 2, reach = h + p.search_radius;
  std::vector<Query> q(static_cast<std::size_t>(count));
  for (Query& f : q) {
    f.template_x = rng() % 8 == 0 ? h : uniform(rng, h, width - 1 - h);
    f.template_y = rng() % 8 == 0 ? height - 1 - h : uniform(rng, h, height - 1 - h);
    f.search_x = rng() % 8 == 0 ? width - 1 - reach : uniform(rng, reach, width - 1 - reach);
    f.search_y = rng() % 8 == 0 ? reach : uniform(rng, reach, height - 1 - reach);
  }
  return q;
}

std::vector<float> reference(const Image& a, const Image& b, const std::vector<Query>& q,
                             const Params& p) {
  std::vector<float> out(q.size() * p.surface_size());
  correlation_kernel::surfaces_reference(a.view(), b.view(), q, p, out.data());
  return out;
}

std::vector<float> simd(const Image& a, const Image& b, const std::vector<Query>& q,
                        const Params& p, int calls) {
  std::vector<float> out(q.size() * p.surface_size(), -1.0f);
  const std::size_t per_call =
      (q.size() + static_cast<std::size_t>(calls) - 1) / static_cast<std::size_t>(calls);
  for (std::size_t begin = 0; begin < q.size(); begin += per_call) {
    const std::size_t n = std::min(per_call, q.size() - begin);
    Scratch scratch(correlation_kernel::simd::workspace_bytes(p));
    correlation_kernel::simd::surfaces(a.view(), b.view(),
                                       std::span<const Query>(q).subspan(begin, n), p,
                                       out.data() + begin * p.surface_size(), scratch.data);
  }
  return out;
}

class CorrelationKernel : public EveryTarget {};

TEST_P(CorrelationKernel, EqualsReferenceOnRandomFramesWindowsAndRadii) {
  const std::uint32_t seed = test_seed();
  std::mt19937 rng(seed);
  const int rounds = cases(24);
  for (int round = 0; round < rounds; ++round) {
    Params p;
    p.template_size = 2 * uniform(rng, 1, 15) + 1;
    // The bounds first: the smallest and largest radius with the smallest and largest template.
    p.search_radius = round < 4 ? std::array{1, 2, 31, 32}[round] : uniform(rng, 1, 20);
    if (round < 4) p.template_size = std::array{3, 31, 3, 31}[round];
    const int reach = p.template_size / 2 + p.search_radius;
    const int width = uniform(rng, 2 * reach + 1, 2 * reach + 160),
              height = uniform(rng, 2 * reach + 1, 2 * reach + 120);
    const Texture texture = kTextures[round % 5];
    const int pad_a = rng() % 2 ? uniform(rng, 1, 40) : 0,
              pad_b = rng() % 2 ? uniform(rng, 1, 40) : 0;
    const Image a = make_image(width, height, texture, rng(), pad_a);
    const Image b = shifted(a, uniform(rng, -3, 3), uniform(rng, -3, 3), rng(), pad_b);
    const std::vector<Query> q = random_queries(rng, width, height, p, uniform(rng, 1, 40));
    const int calls = uniform(rng, 1, 3);
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " round " << round << " " << width << "x" << height << " "
                 << texture_name(texture) << " w " << p.template_size << " s " << p.search_radius
                 << " queries " << q.size() << " calls " << calls);
    const std::vector<float>& expected =
        memoized_reference("correlation.random", round, [&] { return reference(a, b, q, p); });
    ASSERT_TRUE(
        same_bits(expected.data(), simd(a, b, q, p, calls).data(), expected.size(), p.side()));
  }
}

TEST_P(CorrelationKernel, BlackAndSaturatedWindows) {
  // Both windows black: score 0; all 255: sums at their largest (w = 31).
  for (int value : {0, 255}) {
    Image a(120, 110), b(120, 110);
    std::fill(a.pixels.begin(), a.pixels.end(), static_cast<std::uint8_t>(value));
    std::fill(b.pixels.begin(), b.pixels.end(), static_cast<std::uint8_t>(value));
    Params p;
    p.template_size = 31;
    p.search_radius = 32;
    const std::vector<Query> q = {{60, 55, 55, 50}, {15, 15, 47, 47}};
    SCOPED_TRACE(::testing::Message() << "value " << value);
    const std::vector<float> expected = reference(a, b, q, p);
    ASSERT_TRUE(same_bits(expected.data(), simd(a, b, q, p, 1).data(), expected.size(), p.side()));
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, CorrelationKernel, ::testing::ValuesIn(targets_under_test()),
                         target_test_name);

}  // namespace
}  // namespace sightline::kernel_test
