// Correlation search (reference paper, eq. 3): the contract every backend implements.
//
// For each query, the w x w template T centred at (template_x, template_y) in frame 1 is compared
// with the w x w window W centred at (search_x + dx, search_y + dy) in frame 2, for every offset
// |dx|, |dy| <= s, by Moravec's pseudo-normalised correlation
//
//   score = 2 sum(T W) / (sum(T^2) + sum(W^2))      (0 when both windows are black)
//
// The three sums are exact integers (at most 2 * 31^2 * 255^2 < 2^27, so int32 holds them). The one
// floating-point step is score(), written once below: every backend evaluates it in that order, in
// float64, then rounds to float32, so that all backends agree to the bit.
//
// Windows never leave their images: core/ gives features whose template or search area does not fit
// a status instead of passing them here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fallback/kernel_types.hpp"

namespace sightline::correlation_kernel {

inline constexpr int kMinTemplateSize = 3;
inline constexpr int kMaxTemplateSize = 31;
inline constexpr int kMinSearchRadius = 1;
inline constexpr int kMaxSearchRadius = 32;

struct Params {
  int template_size = 11;  // w: odd, kMinTemplateSize..kMaxTemplateSize
  int search_radius = 8;   // s: kMinSearchRadius..kMaxSearchRadius
  int side() const noexcept { return 2 * search_radius + 1; }
  std::size_t surface_size() const noexcept {
    return static_cast<std::size_t>(side()) * static_cast<std::size_t>(side());
  }
};

// One feature: the template's centre in frame 1 and the centre of the search area in frame 2
// (the predicted position), both integer pixels. Requirements (checked by core/):
//   template_x - w/2 >= 0, template_x + w/2 < frame1.width, and the same for y;
//   search_x - s - w/2 >= 0, search_x + s + w/2 < frame2.width, and the same for y.
struct Query {
  int template_x = 0, template_y = 0;
  int search_x = 0, search_y = 0;
};

// The normative finish: the score from the exact sums, in this order.
//   den = sum_tt + sum_ww;  score = den == 0 ? 0 : (float)((double)(2 sum_tw) / (double)den)
inline float score(std::int32_t sum_tw, std::int32_t sum_tt, std::int32_t sum_ww) noexcept {
  const std::int32_t den = sum_tt + sum_ww;
  if (den == 0) return 0.0f;
  return static_cast<float>(static_cast<double>(2 * sum_tw) / static_cast<double>(den));
}

// The reference. out holds queries.size() surfaces of params.surface_size() floats each, row-major:
// out[q * surface_size + (dy + s) * side + (dx + s)] is query q's score at offset (dx, dy).
void surfaces_reference(GrayView frame1, GrayView frame2, std::span<const Query> queries,
                        const Params& params, float* out);

}  // namespace sightline::correlation_kernel
