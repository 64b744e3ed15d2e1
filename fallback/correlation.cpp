// The plain reference of fallback/correlation.hpp: every sum by direct summation.
#include "fallback/correlation.hpp"

namespace sightline::correlation_kernel {

void surfaces_reference(GrayView frame1, GrayView frame2, std::span<const Query> queries,
                        const Params& params, float* out) {
  const int half = params.template_size / 2, s = params.search_radius, side = params.side();
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const Query& query = queries[q];
    std::int32_t sum_tt = 0;
    for (int v = -half; v <= half; ++v)
      for (int u = -half; u <= half; ++u) {
        const std::int32_t t = frame1.row(query.template_y + v)[query.template_x + u];
        sum_tt += t * t;
      }
    float* surface = out + q * params.surface_size();
    for (int dy = -s; dy <= s; ++dy)
      for (int dx = -s; dx <= s; ++dx) {
        std::int32_t sum_tw = 0, sum_ww = 0;
        for (int v = -half; v <= half; ++v) {
          const std::uint8_t* t_row = frame1.row(query.template_y + v) + query.template_x;
          const std::uint8_t* w_row = frame2.row(query.search_y + dy + v) + query.search_x + dx;
          for (int u = -half; u <= half; ++u) {
            const std::int32_t t = t_row[u], w = w_row[u];
            sum_tw += t * w;
            sum_ww += w * w;
          }
        }
        surface[(dy + s) * side + (dx + s)] = score(sum_tw, sum_tt, sum_ww);
      }
  }
}

}  // namespace sightline::correlation_kernel
