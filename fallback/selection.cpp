#include "fallback/selection.hpp"

#include <algorithm>

namespace sightline::selection_kernel {

StripResult candidates_reference(FloatView response, Rect area, int y_begin, int y_end,
                                 const Thresholds& thresholds, CandidateBuffer out) noexcept {
  StripResult result;
  const int width = response.width;
  const int area_y0 = std::max(y_begin, area.y), area_y1 = std::min(y_end, area.y + area.height);
  for (int y = y_begin; y < y_end; ++y) {
    const float* row = response.row(y);
    for (int x = 0; x < width; ++x) result.finite = result.finite && std::isfinite(row[x]);
    if (area.empty() || y < area_y0 || y >= area_y1) continue;
    const float* above = y > 0 ? response.row(y - 1) : nullptr;
    const float* below = y + 1 < response.height ? response.row(y + 1) : nullptr;
    const float floor = row_floor(thresholds, result.peak), pass = pass_level(floor);
    for (int x = area.x; x < area.x + area.width; ++x) {
      if (row[x] >= pass && row[x] > result.peak) result.peak = row[x];
      if (!is_candidate(above, row, below, x, width, floor)) continue;
      out.x[result.count] = x;
      out.y[result.count] = y;
      out.value[result.count] = row[x];
      ++result.count;
    }
  }
  return result;
}

}  // namespace sightline::selection_kernel
