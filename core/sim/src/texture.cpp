// Procedural textures and image noise for the renderer (see texture.hpp for the footprint rule).
// Compiled with -fno-trapping-math (core/sim/CMakeLists.txt) so that GCC vectorises the lane loops;
// contraction is switched off below so that the AVX-512, AVX2 and baseline clones agree bit for
// bit.
#include "texture.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#pragma GCC optimize("fp-contract=off")

namespace sightline::sim::detail {
namespace {

constexpr float kGain = 0.7f;  // amplitude ratio of successive octaves: fine detail stays strong
// 1 / standard deviation of the sum of 8 unfaded octaves (measured over 1.6 M samples: one octave
// of this gradient noise has sigma 0.176, eight octaves 0.246), so `contrast` is the sum's sigma.
constexpr float kNormalisation = 1.0f / 0.246f;
constexpr std::int32_t kNoWrap = 1 << 30;

// splitmix64's finaliser; internal so that it inlines into the vector loops (mix64 may be
// interposed in a shared library, and a call keeps a loop scalar).
inline std::uint64_t splitmix_finalise(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

inline std::uint32_t lattice_hash(std::uint32_t x, std::uint32_t y, std::uint32_t seed) {
  std::uint32_t h = seed ^ (x * 0x8da6b343u) ^ (y * 0xd8163841u);
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

// The gradient at a lattice point (two signed 16-bit halves of its hash) dotted with the offset.
inline float corner(std::uint32_t h, float dx, float dy) {
  const float gx = static_cast<float>(static_cast<std::int32_t>(h << 16) >> 16) * (1.0f / 32768.0f);
  const float gy = static_cast<float>(static_cast<std::int32_t>(h) >> 16) * (1.0f / 32768.0f);
  return gx * dx + gy * dy;
}

inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

// floor() that vectorises without SSE4.1 (coordinates are far below 2^31).
inline std::int32_t floor_int(float x) {
  const auto i = static_cast<std::int32_t>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}

// 2D gradient noise of one octave at lattice coordinates (x, y), wrapping x every `wrap` cells.
inline float gradient_noise(float x, float y, std::int32_t wrap, std::uint32_t seed) {
  const std::int32_t ix = floor_int(x), iy = floor_int(y);
  const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
  std::int32_t x0 = ix >= wrap ? ix - wrap : ix;
  std::int32_t x1 = x0 + 1 >= wrap ? x0 + 1 - wrap : x0 + 1;
  const auto ux0 = static_cast<std::uint32_t>(x0), ux1 = static_cast<std::uint32_t>(x1);
  const auto uy0 = static_cast<std::uint32_t>(iy), uy1 = static_cast<std::uint32_t>(iy + 1);
  const float n00 = corner(lattice_hash(ux0, uy0, seed), fx, fy);
  const float n10 = corner(lattice_hash(ux1, uy0, seed), fx - 1.0f, fy);
  const float n01 = corner(lattice_hash(ux0, uy1, seed), fx, fy - 1.0f);
  const float n11 = corner(lattice_hash(ux1, uy1, seed), fx - 1.0f, fy - 1.0f);
  const float sx = fade(fx), sy = fade(fy);
  const float a = n00 + sx * (n10 - n00), b = n01 + sx * (n11 - n01);
  return a + sy * (b - a);
}

// The integral of a pulse train that is 1 on [a, b) of every unit period, from 0 to x.
inline float pulse_integral(float x, float a, float b) {
  const float whole = std::floor(x);
  return whole * (b - a) + std::clamp(x - whole, a, b) - a;
}

// The pulse train box-filtered over width w (period units); w >= 1 gives nearly its mean b - a.
inline float filtered_pulse(float x, float w, float a, float b) {
  w = std::max(w, 1e-3f);
  return (pulse_integral(x + 0.5f * w, a, b) - pulse_integral(x - 0.5f * w, a, b)) / w;
}

}  // namespace

[[gnu::target_clones("avx512f", "avx2", "default")]] void noise_lanes(const TextureLanes& in,
                                                                      int octaves,
                                                                      float* out) noexcept {
  alignas(64) float sum[kLanes], frequency[kLanes], ratio[kLanes];
  alignas(64) std::int32_t wrap[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    sum[l] = 0.0f;
    frequency[l] = in.frequency[l];
    ratio[l] = 1.0f / (2.0f * in.footprint[l] *
                       in.frequency[l]);  // wavelength / (2 footprint), halved per octave
    wrap[l] = in.wrap[l] > 0 ? in.wrap[l] : kNoWrap;
  }
  float amplitude = 1.0f;
  for (int o = 0; o < octaves; ++o) {
    const std::uint32_t octave_seed = 0x9e3779b9u * static_cast<std::uint32_t>(o + 1);
    for (int l = 0; l < kLanes; ++l) {
      // Fade: 1 while the wavelength is at least 4 footprints, 0 at 2 footprints and below.
      float r = ratio[l] - 1.0f;
      r = std::min(std::max(r, 0.0f), 1.0f);
      float weight = r * r * (3.0f - 2.0f * r);
      weight = frequency[l] > 1.0f / kFinestWavelength ? 0.0f : weight;
      const float n = gradient_noise(in.u[l] * frequency[l], in.v[l] * frequency[l], wrap[l],
                                     in.seed[l] + octave_seed);
      sum[l] += (amplitude * weight) * n;
      frequency[l] *= 2.0f;
      ratio[l] *= 0.5f;
      wrap[l] = wrap[l] < kNoWrap / 2 ? wrap[l] * 2 : wrap[l];
    }
    amplitude *= kGain;
  }
  for (int l = 0; l < kLanes; ++l) out[l] = sum[l] * (in.contrast[l] * kNormalisation);
}

int octaves_needed(float frequency, float footprint) noexcept {
  // Octave o is needed while 2^o <= 1 / x, x = frequency * finest: o <= -log2(x), from x's exponent
  // (no division): floor(-log2 x) = -e - 1 for x = m 2^e with m > 1, -e for m = 1.
  const float x = frequency * std::max(2.0f * footprint, kFinestWavelength);
  if (!(x <= 1.0f)) return 0;
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  const int exponent = static_cast<int>(bits >> 23) - 127;
  const int deepest = -exponent - ((bits & 0x7fffffu) != 0 ? 1 : 0);
  return std::clamp(deepest + 1, 0, kMaxOctaves);
}

float facade_coverage(float u, float v, float pitch, float footprint) noexcept {
  const float w = footprint / pitch;
  const float across = filtered_pulse(u / pitch, w, 0.2f, 0.8f);
  const float up = filtered_pulse(v / pitch, w, 0.3f, 0.8f);
  return 1.0f - across * up;
}

std::uint64_t mix64(std::uint64_t x) noexcept { return splitmix_finalise(x); }

std::uint32_t seed_of(std::uint64_t scenario_seed, std::uint64_t object,
                      std::uint64_t face) noexcept {
  return static_cast<std::uint32_t>(
      mix64(mix64(scenario_seed + 0x9e3779b97f4a7c15ull) ^ (object * 64 + face)));
}

namespace {

// log(x) for normal positive x: x = m 2^e with m in [sqrt(1/2), sqrt(2)), then the atanh series of
// log(m) to s^9 (error below 1e-7). Plain arithmetic, so it vectorises and is the same on every
// target.
inline float log_approx(float x) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  auto e = static_cast<std::int32_t>(bits >> 23) - 127;
  float m = std::bit_cast<float>((bits & 0x7fffffu) | 0x3f800000u);
  e += m > 1.41421356f ? 1 : 0;
  m = m > 1.41421356f ? 0.5f * m : m;
  const float s = (m - 1.0f) / (m + 1.0f), z = s * s;
  const float series =
      1.0f + z * (1.0f / 3.0f + z * (1.0f / 5.0f + z * (1.0f / 7.0f + z * (1.0f / 9.0f))));
  return 2.0f * s * series + static_cast<float>(e) * 0.693147180559945f;
}

// cos and sin of 2 pi q for q in [0, 1): the nearest quarter turn k, then Taylor polynomials on the
// remaining [-pi/4, pi/4] (error below 1e-7), rotated by k quarter turns.
inline void cos_sin_turns(float q, float& c, float& s) {
  const float quarters = 4.0f * q;
  const auto k = static_cast<std::int32_t>(quarters + 0.5f);  // 0..4
  const float x = (quarters - static_cast<float>(k)) * 1.57079632679489662f, x2 = x * x;
  const float cx =
      1.0f - x2 * (0.5f - x2 * (1.0f / 24.0f - x2 * (1.0f / 720.0f - x2 * (1.0f / 40320.0f))));
  const float sx = x * (1.0f - x2 * (1.0f / 6.0f - x2 * (1.0f / 120.0f - x2 * (1.0f / 5040.0f))));
  const std::int32_t quadrant = k & 3;
  c = quadrant == 0 ? cx : quadrant == 1 ? -sx : quadrant == 2 ? -cx : sx;
  s = quadrant == 0 ? sx : quadrant == 1 ? cx : quadrant == 2 ? -sx : -cx;
}

// sqrt(x) for x in (0, 1e4]: the bit-trick reciprocal square root and three Newton steps (relative
// error near float rounding). std::sqrt would keep the loop scalar (its errno path).
inline float sqrt_approx(float x) {
  float y = std::bit_cast<float>(0x5f3759dfu - (std::bit_cast<std::uint32_t>(x) >> 1));
  for (int i = 0; i < 3; ++i) y = y * (1.5f - 0.5f * x * y * y);
  return x * y;
}

constexpr int kPairChunk = 64;

// Box-Muller for pairs [first_pair, first_pair + n), n <= kPairChunk: even pixel cos, odd pixel
// sin.
[[gnu::target_clones("avx512f", "avx2", "default")]] void normal_pairs(std::uint64_t key,
                                                                       std::uint64_t first_pair,
                                                                       int n, float* even,
                                                                       float* odd) noexcept {
  constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ull;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t h =
        splitmix_finalise(key + (first_pair + static_cast<std::uint64_t>(i) + 1) * kGamma);
    const float u1 = (static_cast<float>(static_cast<std::int32_t>(h >> 40)) + 0.5f) *
                     (1.0f / 16777216.0f);  // (0, 1)
    const float u2 =
        static_cast<float>(static_cast<std::int32_t>((h >> 16) & 0xffffffu)) * (1.0f / 16777216.0f);
    const float radius = sqrt_approx(-2.0f * log_approx(u1));
    float c, s;
    cos_sin_turns(u2, c, s);
    even[i] = radius * c;
    odd[i] = radius * s;
  }
}

}  // namespace

void gaussian_noise(std::uint64_t seed, std::uint64_t frame, std::uint64_t first, int count,
                    float* out) noexcept {
  // splitmix64 counter mode: output i of the stream keyed by (seed, frame) is mix64(key + i *
  // gamma); pixels 2i and 2i + 1 share output i.
  const std::uint64_t key = mix64(mix64(seed ^ 0x5157a7e5eedull) ^ (frame * 0x9e3779b97f4a7c15ull));
  const std::uint64_t end = first + static_cast<std::uint64_t>(count);
  alignas(64) float even[kPairChunk], odd[kPairChunk];
  for (std::uint64_t pair = first / 2; 2 * pair < end; pair += kPairChunk) {
    const int n = static_cast<int>(std::min<std::uint64_t>(kPairChunk, (end + 1) / 2 - pair));
    normal_pairs(key, pair, n, even, odd);
    for (int i = 0; i < n; ++i) {
      const std::uint64_t p = 2 * (pair + static_cast<std::uint64_t>(i));
      if (p >= first) out[p - first] = even[i];
      if (p + 1 >= first && p + 1 < end) out[p + 1 - first] = odd[i];
    }
  }
}

}  // namespace sightline::sim::detail
