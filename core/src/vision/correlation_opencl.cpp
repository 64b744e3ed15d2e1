#include "vision/correlation_opencl.hpp"

#include <algorithm>
#include <cstddef>
#include <string>
#include <type_traits>

#include "kernels/opencl/sources.hpp"
#include "opencl/runtime.hpp"
#include "sightline/types.hpp"

namespace sightline::opencl {
namespace {

using correlation_kernel::Params;
using correlation_kernel::Query;

// The queries go to the device as they are: four int32 per query, read as int4 by the kernel.
static_assert(std::is_standard_layout_v<Query> && sizeof(Query) == 4 * sizeof(int));

// Items along dimension 0 of a work-group: full strips along dx, then strips along dy over the
// columns left over (see correlation.cl).
int strips(int side, int vec) { return side / vec + (side + vec - 1) / vec; }

// Bytes of correlation.cl's local arrays: the template, the patch and the transposed patch.
std::size_t local_bytes(const Params& params, int vec, std::size_t pixel_bytes) {
  const std::size_t w = params.template_size, side = params.side(), patch = side + w - 1;
  const std::size_t t_rows = side % vec + w - 1, t_pitch = (side + vec - 1) / vec * vec + w - 1;
  return (w * w + patch * patch + t_rows * t_pitch) * pixel_bytes;
}

struct Build {
  cv::ocl::Kernel kernel;
  int vec = 16;
};

// CPUs: 16 lanes (one AVX-512 register, or two AVX2 ones) and int pixels in local memory, which
// spare the widening of every load. GPUs: 4 lanes, for more items per group. uchar pixels where int
// ones do not fit in local memory. A device whose groups cannot hold the strips gets 16 lanes, the
// fewest strips.
Build build(const Params& params) {
  const cv::ocl::Device& dev = device();
  const int side = params.side();
  int vec = device_is_gpu() ? 4 : 16;
  for (;;) {
    const bool int_pixels = local_bytes(params, vec, sizeof(int)) <= dev.localMemSize();
    const std::string options = "-D TEMPLATE_SIZE=" + std::to_string(params.template_size) +
                                " -D SEARCH_RADIUS=" + std::to_string(params.search_radius) +
                                " -D VEC=" + std::to_string(vec) +
                                " -D PIXEL=" + (int_pixels ? "int" : "uchar");
    cv::ocl::Kernel k =
        kernel("correlation", sources::correlation, "correlation_surfaces", options);
    if (static_cast<std::size_t>(strips(side, vec)) <= k.workGroupSize()) return {k, vec};
    if (vec == 16) {
      throw Error("OpenCL correlation: device '" + dev.name() + "' runs at most " +
                  std::to_string(k.workGroupSize()) + " items per group, the kernel needs " +
                  std::to_string(strips(side, vec)));
    }
    vec = 16;
  }
}

}  // namespace

void correlation_surfaces(const cv::UMat& frame1, const cv::UMat& frame2,
                          std::span<const correlation_kernel::Query> queries,
                          const correlation_kernel::Params& params, cv::UMat& surfaces) {
  const Activation active;
  Build b = build(params);
  const int side = params.side(), items_x = strips(side, b.vec);
  // Rows of offsets per item: all of them on CPUs, where a group's items run one after the other
  // and sum(W^2) then slides the furthest; about 4 on GPUs, more where the group would be too big.
  int rows_per_item = side;
  if (device_is_gpu()) {
    const int fit = static_cast<int>(b.kernel.workGroupSize()) / items_x;
    const int items_y = std::clamp((side + 3) / 4, 1, fit);
    rows_per_item = (side + items_y - 1) / items_y;
  }
  const int items_y = (side + rows_per_item - 1) / rows_per_item;

  const int count = static_cast<int>(queries.size());
  cv::UMat device_queries;
  cv::Mat(count, 4, CV_32SC1, const_cast<Query*>(queries.data())).copyTo(device_queries);
  surfaces.create(count, static_cast<int>(params.surface_size()), CV_32FC1);

  b.kernel.args(cv::ocl::KernelArg::ReadOnlyNoSize(frame1),
                cv::ocl::KernelArg::ReadOnlyNoSize(frame2),
                cv::ocl::KernelArg::PtrReadOnly(device_queries),
                cv::ocl::KernelArg::WriteOnlyNoSize(surfaces), rows_per_item);
  const std::size_t local[2] = {static_cast<std::size_t>(items_x),
                                static_cast<std::size_t>(items_y)};
  const std::size_t global[2] = {local[0], local[1] * static_cast<std::size_t>(count)};
  run(b.kernel, "correlation_surfaces", 2, global, local);
}

}  // namespace sightline::opencl
