#include "fallback/peak.hpp"

namespace sightline::peak_kernel {

int first_maximum_reference(const float* surface, int side, Exclusion e) noexcept {
  int best = -1;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      if (x >= e.x0 && x <= e.x1 && y >= e.y0 && y <= e.y1) continue;
      const int i = y * side + x;
      if (best < 0 || surface[i] > surface[best]) best = i;
    }
  return best;
}

}  // namespace sightline::peak_kernel
