// Harris for selection (harris.cpp): the response written through the caches, and the SIMD job for
// a caller that runs the strips itself.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "kernels/simd/harris_simd.hpp"
#include "sightline/harris.hpp"

namespace sightline::detail {

// harris() for a response that selection reads next: the same bits, written through the caches
// (a response over 1 MiB otherwise goes out with streaming stores, and selection reads it back from
// memory).
void harris_for_selection(const cv::Mat& src, cv::Mat& dst, const HarrisOptions& options);

// The SIMD job harris_for_selection runs for these options, after its checks, with dst made the
// response's size: for a caller that runs the strips itself (selection's candidate pass fused with
// them). nullopt, having checked nothing, unless the options select the SIMD backend without an
// ROI.
std::optional<harris_kernel::simd::Job> harris_selection_job(const cv::Mat& src, cv::Mat& dst,
                                                             const HarrisOptions& options);

}  // namespace sightline::detail
