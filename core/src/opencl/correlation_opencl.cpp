// TEMPORARY during development: runs the reference on the host until the OpenCL kernel lands.
#include "opencl/correlation_opencl.hpp"

namespace sightline::opencl {
void correlation_surfaces(const cv::UMat& frame1, const cv::UMat& frame2,
                          std::span<const correlation_kernel::Query> queries,
                          const correlation_kernel::Params& params, cv::UMat& surfaces) {
  const cv::Mat a = frame1.getMat(cv::ACCESS_READ), b = frame2.getMat(cv::ACCESS_READ);
  cv::Mat out(static_cast<int>(queries.size()), static_cast<int>(params.surface_size()), CV_32FC1);
  correlation_kernel::surfaces_reference({a.ptr<std::uint8_t>(), (std::ptrdiff_t)a.step, a.cols, a.rows},
                                         {b.ptr<std::uint8_t>(), (std::ptrdiff_t)b.step, b.cols, b.rows},
                                         queries, params, out.ptr<float>());
  out.copyTo(surfaces);
}
}  // namespace sightline::opencl
