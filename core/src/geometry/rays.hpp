// Rays through pixels in the pieces pixels_to_rays() is made of, so that a caller casting many rays
// from few poses (the FeatureLocalizer: up to max_rays per track per frame, from the window's
// poses) computes each pose's rotation once and undistorts without OpenCV's per-call setup, to the
// same bits.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/geometry.hpp"

namespace sightline::detail {

// Throws unless p is finite and within +-kMaxPixelCoordinate (pixel_to_ray's checks).
void check_pixel(cv::Point2d p);

// The pixels on the normalised image plane (z = 1), as cv::undistortPoints() gives them (iterated
// to 1e-14): for a camera without distortion that is ((u - cx) * (1 / fx), (v - cy) * (1 / fy)),
// which is what OpenCV computes then, here without its call (tested bit for bit against it).
void normalise_pixels(const Camera& camera, std::span<const cv::Point2d> pixels,
                      std::vector<cv::Point2d>& out);
cv::Point2d normalise_pixel(const Camera& camera, cv::Point2d pixel);

// The ray through the normalised pixel n of `pixel` from a camera at `origin` (camera_centre())
// turned by `rotation` (camera_to_ned()); throws when undistortion failed (a NaN n).
Ray ray_through(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin, cv::Point2d n,
                cv::Point2d pixel);

}  // namespace sightline::detail
