// The Harris corner response (reference paper, eqs. 1-2) on any backend, bit-exact across backends.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "sightline/backend.hpp"
#include "sightline/types.hpp"

namespace sightline {

struct HarrisOptions {
  int block_size = 3;  // odd, 3..15
  double k = 0.04;     // the paper's 0.04; any finite value
  Border border = Border::Reflect101;
  std::optional<Rect> roi;  // compute only here; equals the full response cropped
  Backend backend = Backend::Auto;
};

// The response of an 8-bit one-channel image (CV_8UC1, any step, ROI views welcome) as CV_32FC1 of
// the image's size (or the ROI's). Scaled like cv::cornerHarris(src, dst, block_size, 3, k,
// border). A cv::UMat in and out with the OpenCL backend stays on the device.
void harris(cv::InputArray src, cv::OutputArray dst, const HarrisOptions& options = {});
cv::Mat harris(const cv::Mat& src, const HarrisOptions& options = {});

// The plain-data form: dst must be roi-sized (or image-sized without a ROI). CPU backends only.
void harris(GrayView src, FloatImageView dst, const HarrisOptions& options = {});

// A drop-in for cv::cornerHarris with its exact signature. A Mat runs the SIMD backend, a UMat in
// and out the OpenCL backend; parameters outside the accelerated domain (ksize != 3, input other
// than CV_8UC1, block sizes outside 3..15 or even, other borders) are delegated to
// cv::cornerHarris.
void cornerHarris(cv::InputArray src, cv::OutputArray dst, int blockSize, int ksize, double k,
                  int borderType = cv::BORDER_DEFAULT);

}  // namespace sightline
