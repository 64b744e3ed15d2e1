#include "vision/selection_opencl.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstdint>
#include <string>

#include "kernels/opencl/sources.hpp"
#include "opencl/runtime.hpp"

namespace sightline::opencl {
namespace {

// Pixels per work item: the item's atomics (peak, finiteness) are shared by this many pixels.
constexpr int kSegment = 32;

// Row-major order from the device's arbitrary one: a counting sort by row, then each row by column.
void sort_row_major(const int* triples, std::size_t count, int rows, std::vector<Feature>& out) {
  std::vector<std::size_t> start(static_cast<std::size_t>(rows) + 1, 0);
  for (std::size_t i = 0; i < count; ++i) ++start[static_cast<std::size_t>(triples[3 * i + 1]) + 1];
  for (int y = 0; y < rows; ++y) start[y + 1] += start[y];
  out.resize(count);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < count; ++i) {
    const int* t = triples + 3 * i;
    out[fill[static_cast<std::size_t>(t[1])]++] = {t[0], t[1], std::bit_cast<float>(t[2])};
  }
  for (int y = 0; y < rows; ++y) {
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(start[y]),
              out.begin() + static_cast<std::ptrdiff_t>(start[y + 1]),
              [](const Feature& a, const Feature& b) { return a.x < b.x; });
  }
}

}  // namespace

selection_kernel::StripResult selection_candidates(const cv::UMat& response, Rect area, float floor,
                                                   std::vector<Feature>& candidates) {
  const Activation active;
  const std::size_t capacity =
      std::max<std::size_t>(1, selection_kernel::max_candidates(area.width, area.height));
  if (capacity > static_cast<std::size_t>(INT_MAX / 3)) {
    throw Error("select_features: the area " + std::to_string(area.width) + "x" +
                std::to_string(area.height) + " is too large for the OpenCL backend");
  }
  cv::ocl::Kernel k = kernel("selection", sources::selection, "selection_candidates",
                             "-D SEGMENT=" + std::to_string(kSegment));
  // Uploaded rather than filled on the device: a fill is one of OpenCV's own kernels, launched
  // outside run()'s guard against PoCL's launch race (runtime.cpp).
  cv::UMat state;
  cv::Mat(1, 3, CV_32SC1, cv::Scalar(0)).copyTo(state);
  cv::UMat out(static_cast<int>(capacity), 3, CV_32SC1);
  k.args(cv::ocl::KernelArg::ReadOnly(response), area.x, area.y, area.x + area.width,
         area.y + area.height, floor, selection_kernel::pass_level(floor),
         cv::ocl::KernelArg::PtrReadWrite(state), cv::ocl::KernelArg::PtrWriteOnly(out),
         static_cast<int>(capacity));
  run_2d(k, "selection_candidates", (response.cols + kSegment - 1) / kSegment, response.rows);

  cv::Mat host_state;
  state.copyTo(host_state);
  const int found = host_state.at<int>(0), peak_bits = host_state.at<int>(1);
  selection_kernel::StripResult result;
  result.finite = host_state.at<int>(2) == 0;
  result.peak = std::bit_cast<float>(peak_bits);
  if (static_cast<std::size_t>(found) > capacity) {
    throw Error("select_features: the OpenCL pass found " + std::to_string(found) +
                " candidates, more than the bound " + std::to_string(capacity));
  }
  candidates.clear();
  if (found > 0 && result.finite) {
    cv::Mat triples;
    out.rowRange(0, found).copyTo(triples);
    sort_row_major(triples.ptr<int>(), static_cast<std::size_t>(found), response.rows, candidates);
  }
  result.count = candidates.size();
  return result;
}

}  // namespace sightline::opencl
