// The renderer's procedural textures and image noise (private to the simulator).
//
// Every texture is a function of a surface point in its face's own 2D coordinates (walls: along the
// face and up; ground and roofs: north and east; cylinders: arc length and up), which on a planar
// face is the same as a solid texture: a surface point looks the same from every frame. It is
// band-limited to the pixel's footprint: the octave of wavelength L gets weight smoothstep(L / (2
// F) - 1), F the footprint, so octaves fade out smoothly between 4 and 2 footprints (no aliasing
// far away) and all octaves down to kFinestWavelength stay when close (no blur).
//
// The octave loop runs over 16 hits at once (TextureLanes) in plain loops that GCC vectorises; the
// function is cloned for AVX-512, AVX2 and the baseline and picked at load time. Contraction is off
// in texture.cpp, so every clone gives the same bits.
#pragma once

#include <cstdint>

namespace sightline::sim::detail {

inline constexpr int kLanes = 16;
inline constexpr float kFinestWavelength = 0.02f;  // metres: no octave finer than 2 cm
inline constexpr int kMaxOctaves = 14;

// 16 surface samples. Unused lanes must hold finite values (any).
struct alignas(64) TextureLanes {
  float u[kLanes];  // face coordinates, metres
  float v[kLanes];
  float footprint[kLanes];    // metres on the surface covered by the pixel
  float frequency[kLanes];    // 1 / wavelength of the coarsest octave
  float contrast[kLanes];     // weight of the whole sum (0: lane unused)
  std::int32_t wrap[kLanes];  // lattice cells around u at the coarsest octave (cylinders); 0: none
  std::uint32_t seed[kLanes];
};

// Sum over octaves o < octaves of contrast * a_o * n_o(u, v) * fade_o, with gradient noise n_o
// normalised so that the sum of all octaves has standard deviation `contrast`.
void noise_lanes(const TextureLanes& in, int octaves, float* out) noexcept;

// How many octaves a surface needs: those with wavelength >= max(2 footprint, kFinestWavelength).
int octaves_needed(float frequency, float footprint) noexcept;

// The window grid of a facade: 1 on wall, 0 on glass, box-filtered over the footprint (pitch
// units).
float facade_coverage(float u, float v, float pitch, float footprint) noexcept;

// Deterministic hashes (splitmix64's finaliser).
std::uint64_t mix64(std::uint64_t x) noexcept;
std::uint32_t seed_of(std::uint64_t scenario_seed, std::uint64_t object,
                      std::uint64_t face) noexcept;

// Gaussian image noise for `count` consecutive pixels starting at pixel index `first`, from a
// counter-based generator: the value of a pixel depends only on (seed, frame, pixel index), never
// on the order or the thread. Box-Muller on two 24-bit uniforms from the hash of the pixel pair
// (index / 2): the even pixel takes the cosine, the odd one the sine.
void gaussian_noise(std::uint64_t seed, std::uint64_t frame, std::uint64_t first, int count,
                    float* out) noexcept;

}  // namespace sightline::sim::detail
