// Scalar reference of the Harris response: the plainest code that meets the contract in harris.hpp.
// It is the definition of "correct", written for clarity; every other backend must equal it bit for
// bit.
#include "fallback/harris.hpp"

#include <vector>

namespace sightline::harris_kernel {

namespace {

struct Moments {
  std::int32_t xx = 0, xy = 0, yy = 0;
};

}  // namespace

void response_reference(GrayView src, Rect roi, const Params& params, FloatImageView out) {
  const int width = src.width, height = src.height;
  const Border border = params.border;
  const int radius = params.block_size / 2;
  const double scale = response_scale(params.block_size);

  auto pixel = [&](int x, int y) -> int {
    return src.row(border_index(y, height, border))[border_index(x, width, border)];
  };

  // Stage 1: Sobel derivatives of the border-extended image and their products, for every pixel.
  std::vector<Moments> products(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int ix = (pixel(x + 1, y - 1) - pixel(x - 1, y - 1)) +
                     2 * (pixel(x + 1, y) - pixel(x - 1, y)) +
                     (pixel(x + 1, y + 1) - pixel(x - 1, y + 1));
      const int iy = (pixel(x - 1, y + 1) - pixel(x - 1, y - 1)) +
                     2 * (pixel(x, y + 1) - pixel(x, y - 1)) +
                     (pixel(x + 1, y + 1) - pixel(x + 1, y - 1));
      products[static_cast<std::size_t>(y) * width + x] = {ix * ix, ix * iy, iy * iy};
    }
  }
  auto product = [&](int x, int y) -> const Moments& {
    return products[static_cast<std::size_t>(border_index(y, height, border)) * width +
                    border_index(x, width, border)];
  };

  // Stage 2: window sums over the border-extended product images (exact, so the order is free),
  // then the floating-point finish.
  for (int oy = 0; oy < roi.height; ++oy) {
    float* out_row = out.row(oy);
    for (int ox = 0; ox < roi.width; ++ox) {
      const int x = roi.x + ox, y = roi.y + oy;
      Moments sum;
      for (int dy = -radius; dy <= radius; ++dy) {
        for (int dx = -radius; dx <= radius; ++dx) {
          const Moments& m = product(x + dx, y + dy);
          sum.xx += m.xx;
          sum.xy += m.xy;
          sum.yy += m.yy;
        }
      }
      out_row[ox] = finish(sum.xx, sum.xy, sum.yy, params.k, scale);
    }
  }
}

}  // namespace sightline::harris_kernel
