// The OpenCL correlation search: every query of a frame pair in one launch
// (kernels/opencl/correlation.cl).
#pragma once

#include <span>

#include <opencv2/core.hpp>

#include "fallback/correlation.hpp"

namespace sightline::opencl {

// surfaces becomes queries.size() x params.surface_size() CV_32FC1, equal to surfaces_reference's
// output to the bit. Frames are CV_8UC1 UMats on the backend's device (see runtime.hpp); queries
// are valid (core/ checks them). Errors (build, launch) are sightline::Error.
void correlation_surfaces(const cv::UMat& frame1, const cv::UMat& frame2,
                          std::span<const correlation_kernel::Query> queries,
                          const correlation_kernel::Params& params, cv::UMat& surfaces);

}  // namespace sightline::opencl
