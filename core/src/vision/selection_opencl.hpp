#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "fallback/selection.hpp"
#include "sightline/features.hpp"

namespace sightline::opencl {

// The candidate pass of fallback/selection.hpp over the whole of `response` (CV_32FC1 UMat on our
// device, already validated) with `area` inside it (possibly empty). Only the counters and the
// candidates come back to the host; `candidates` receives them in row-major order (strength = the
// unweighted response). The result's count is candidates.size(). Bit-exact with the reference.
selection_kernel::StripResult selection_candidates(const cv::UMat& response, Rect area, float floor,
                                                   std::vector<Feature>& candidates);

}  // namespace sightline::opencl
