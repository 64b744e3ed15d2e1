#pragma once

#include <opencv2/core.hpp>

#include "fallback/harris.hpp"

namespace sightline::opencl {

// The Harris response of `src` (CV_8UC1 UMat, already validated) inside `roi`, into `dst`
// (created as roi-sized CV_32FC1 on the device). Bit-exact with harris_kernel::response_reference.
void harris_response(const cv::UMat& src, Rect roi, const harris_kernel::Params& params,
                     cv::UMat& dst);

}  // namespace sightline::opencl
