// The SIMD Harris kernel equals fallback/harris.hpp's reference to the bit, on every compiled
// target: random sizes (widths around every vector width), ROIs, padded strides, block sizes,
// borders, k, and random splits of the rows into strips (what the core's threads do).
#include <array>
#include <vector>

#include "fallback/harris.hpp"
#include "kernel_test_support.hpp"
#include "kernels/simd/harris_simd.hpp"

namespace sightline::kernel_test {
namespace {

using harris_kernel::Params;

const Border kBorders[] = {Border::Reflect101, Border::Replicate, Border::Reflect};
const char* border_label(Border b) {
  return b == Border::Reflect101 ? "reflect101" : b == Border::Replicate ? "replicate" : "reflect";
}

std::vector<float> reference(const Image& img, Rect roi, const Params& p) {
  std::vector<float> out(static_cast<std::size_t>(roi.width) * roi.height);
  harris_kernel::response_reference(
      img.view(), roi, p,
      {out.data(), static_cast<std::ptrdiff_t>(roi.width * sizeof(float)), roi.width, roi.height});
  return out;
}

// The SIMD response, its rows split at `cuts` (strictly increasing, inside (0, height)), each strip
// with its own workspace, written into a padded output.
std::vector<float> simd(const Image& img, Rect roi, const Params& p, const std::vector<int>& cuts,
                        int out_pad) {
  const int out_stride = roi.width + out_pad;
  std::vector<float> padded(static_cast<std::size_t>(out_stride) * roi.height, -1.0f);
  const harris_kernel::simd::Job job{
      img.view(),
      roi,
      p,
      harris_kernel::response_scale(p.block_size),
      {padded.data(), static_cast<std::ptrdiff_t>(out_stride * sizeof(float)), roi.width,
       roi.height}};
  std::vector<int> bounds = {0};
  bounds.insert(bounds.end(), cuts.begin(), cuts.end());
  bounds.push_back(roi.height);
  for (std::size_t i = 0; i + 1 < bounds.size(); ++i) {
    Scratch scratch(harris_kernel::simd::workspace_bytes(job));
    harris_kernel::simd::response_rows(job, bounds[i], bounds[i + 1], scratch.data);
  }
  std::vector<float> out(static_cast<std::size_t>(roi.width) * roi.height);
  for (int y = 0; y < roi.height; ++y)
    std::copy_n(padded.data() + static_cast<std::size_t>(y) * out_stride, roi.width,
                out.data() + static_cast<std::size_t>(y) * roi.width);
  return out;
}

std::vector<int> random_cuts(std::mt19937& rng, int height) {
  std::vector<int> cuts;
  if (height < 2 || rng() % 2) return cuts;
  const int n = uniform(rng, 1, std::min(4, height - 1));
  for (int i = 0; i < n; ++i) cuts.push_back(uniform(rng, 1, height - 1));
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  return cuts;
}

class HarrisKernel : public EveryTarget {};

TEST_P(HarrisKernel, EqualsReferenceOnRandomImagesRoisStridesAndParameters) {
  const std::uint32_t seed = test_seed();
  std::mt19937 rng(seed);
  const int n = cases(80);
  for (int i = 0; i < n; ++i) {
    const int width = rng() % 2 ? special_size(rng) : uniform(rng, 1, 400);
    const int height = rng() % 3 == 0 ? special_size(rng) : uniform(rng, 1, 200);
    Params p;
    p.block_size = 3 + 2 * uniform(rng, 0, 6);
    p.border = kBorders[rng() % 3];
    p.k = std::uniform_real_distribution<double>(-0.25, 0.25)(rng);
    const Texture texture = kTextures[rng() % 5];
    const int pad = rng() % 2 ? uniform(rng, 1, 70) : 0;
    const Image img = make_image(width, height, texture, rng(), pad);
    Rect roi{0, 0, width, height};
    if (rng() % 2) {
      roi.x = uniform(rng, 0, width - 1);
      roi.y = uniform(rng, 0, height - 1);
      roi.width = uniform(rng, 1, width - roi.x);
      roi.height = uniform(rng, 1, height - roi.y);
    }
    const std::vector<int> cuts = random_cuts(rng, roi.height);
    const int out_pad = rng() % 2 ? uniform(rng, 1, 17) : 0;
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " case " << i << ": " << width << "x" << height << " pad "
                 << pad << " " << texture_name(texture) << " roi " << roi.x << "," << roi.y << " "
                 << roi.width << "x" << roi.height << " block " << p.block_size << " border "
                 << border_label(p.border) << " k " << p.k << " strips " << cuts.size() + 1);
    const std::vector<float>& expected =
        memoized_reference("harris.random", i, [&] { return reference(img, roi, p); });
    ASSERT_TRUE(same_bits(expected.data(), simd(img, roi, p, cuts, out_pad).data(), expected.size(),
                          roi.width));
  }
}

TEST_P(HarrisKernel, EveryBlockSizeAndBorderOnAVgaFrame) {
  const std::uint32_t seed = test_seed();
  const Image img = make_image(640, 480, Texture::Natural, seed);
  const Rect roi{0, 0, 640, 480};
  for (int block = harris_kernel::kMinBlockSize; block <= harris_kernel::kMaxBlockSize;
       block += 2) {
    Params p;
    p.block_size = block;
    p.border = kBorders[block / 2 % 3];
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " block " << block << " border " << border_label(p.border));
    const std::vector<float>& expected =
        memoized_reference("harris.vga", block, [&] { return reference(img, roi, p); });
    ASSERT_TRUE(
        same_bits(expected.data(), simd(img, roi, p, {}, 0).data(), expected.size(), roi.width));
  }
}

TEST_P(HarrisKernel, ExtremeValuesOfKOverflowAsTheReferenceDoes) {
  const std::uint32_t seed = test_seed();
  const Image img = make_image(67, 45, Texture::Extremes, seed);
  const Rect roi{0, 0, 67, 45};
  for (double k : {0.0, 1e-300, -1e30, 1e30, 1e300, -1e300, 0.5, -7.25}) {
    Params p;
    p.k = k;
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " k " << k);
    const std::vector<float> expected = reference(img, roi, p);
    ASSERT_TRUE(same_bits(expected.data(), simd(img, roi, p, {7, 30}, 3).data(), expected.size(),
                          roi.width));
  }
}

// The window sums (a, b, c) = (sum Ix^2, sum IxIy, sum Iy^2) of an interior pixel (at least 2 +
// block/2 from every edge, so no border rule applies), by the 3x3 Sobel operator.
std::array<std::int64_t, 3> interior_sums(const Image& img, int x, int y, int block) {
  std::array<std::int64_t, 3> sums{0, 0, 0};
  const int r = block / 2;
  const auto at = [&](int u, int v) {
    return static_cast<int>(img.pixels[static_cast<std::size_t>(v) * img.stride + u]);
  };
  for (int v = y - r; v <= y + r; ++v)
    for (int u = x - r; u <= x + r; ++u) {
      const int ix = at(u + 1, v - 1) + 2 * at(u + 1, v) + at(u + 1, v + 1) - at(u - 1, v - 1) -
                     2 * at(u - 1, v) - at(u - 1, v + 1);
      const int iy = at(u - 1, v + 1) + 2 * at(u, v + 1) + at(u + 1, v + 1) - at(u - 1, v - 1) -
                     2 * at(u, v - 1) - at(u + 1, v - 1);
      sums[0] += ix * ix;
      sums[1] += ix * iy;
      sums[2] += iy * iy;
    }
  return sums;
}

// With k = det / trace^2 of some pixel, det - k trace^2 cancels there: the response is the rounding
// of k * trace^2 alone, which a fused multiply-add (contraction, or MulAdd in a kernel) changes.
// Random k almost never shows that; these k do, at the pixel they were made for.
TEST_P(HarrisKernel, ResponsesThatCancelShowAnyFusedMultiplyAdd) {
  const std::uint32_t seed = test_seed();
  std::mt19937 rng(seed);
  const Image img = make_image(96, 64, Texture::Natural, seed);
  const Rect roi{0, 0, img.width, img.height};
  int tried = 0;
  for (int attempt = 0; attempt < 400 && tried < 12; ++attempt) {
    Params p;
    p.block_size = 3 + 2 * uniform(rng, 0, 2);
    const int margin = 2 + p.block_size / 2;
    const int x = uniform(rng, margin, img.width - 1 - margin),
              y = uniform(rng, margin, img.height - 1 - margin);
    const auto [a, b, c] = interior_sums(img, x, y, p.block_size);
    const double da = static_cast<double>(a), db = static_cast<double>(b),
                 dc = static_cast<double>(c);
    const double det = da * dc - db * db, trace = da + dc;
    if (trace == 0 || det == 0) continue;
    p.k = det / (trace * trace);
    ++tried;
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " pixel " << x << "," << y << " block "
                                      << p.block_size << " k " << p.k);
    const std::vector<float> expected = reference(img, roi, p);
    ASSERT_TRUE(
        same_bits(expected.data(), simd(img, roi, p, {}, 0).data(), expected.size(), roi.width));
  }
  EXPECT_GE(tried, 12) << "too few textured pixels in the test image";
}

INSTANTIATE_TEST_SUITE_P(Targets, HarrisKernel, ::testing::ValuesIn(targets_under_test()),
                         target_test_name);

}  // namespace
}  // namespace sightline::kernel_test
