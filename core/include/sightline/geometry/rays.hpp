// Rays through pixels, projection, the rotation homography, and the localisation of a feature
// from its rays (reference paper, II.E, eqs. 7-12, and beyond it, N rays). Frames and units:
// sightline/geometry/frames.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/geometry/frames.hpp"

namespace sightline {

struct Ray {
  Eigen::Vector3d origin;     // the camera centre, NED
  Eigen::Vector3d direction;  // unit vector through the undistorted pixel, NED
};

// The ray through pixel (u, v); the pixel is undistorted with OpenCV (iterated to 1e-12).
// Pixels lie within +-kMaxPixelCoordinate (an Error beyond: the ray would be meaningless), and a
// pixel the camera's distortion model cannot invert is an Error, never a NaN ray.
inline constexpr double kMaxPixelCoordinate = 1e9;
Ray pixel_to_ray(const Camera& camera, const Pose& pose, const Gimbal& gimbal, cv::Point2d pixel);
std::vector<Ray> pixels_to_rays(const Camera& camera, const Pose& pose, const Gimbal& gimbal,
                                std::span<const cv::Point2d> pixels);

// The pixel a point projects to (with distortion), or nullopt when it lies behind the camera.
std::optional<cv::Point2d> project(const Camera& camera, const Pose& pose, const Gimbal& gimbal,
                                   const Eigen::Vector3d& point);
std::vector<std::optional<cv::Point2d>> project(const Camera& camera, const Pose& pose,
                                                const Gimbal& gimbal,
                                                std::span<const Eigen::Vector3d> points);

// The rotation-only homography K R K^-1 that maps pixels of the first pose's image to the second's
// for points at infinity (distortion ignored): the tracker's search prediction while the vehicle
// turns.
cv::Matx33d rotation_homography(const Camera& camera, const Pose& from, const Pose& to,
                                const Gimbal& gimbal);

// Why a feature could not be localised. NoBaseline: every ray starts at the same origin, so there
// is no parallax whatever the directions (reported before Parallel and BehindCamera).
enum class RayStatus : std::uint8_t { Ok, Parallel, BehindCamera, NonFinite, NoBaseline };
std::string_view ray_status_name(RayStatus status) noexcept;

// The closest points of two rays (eqs. 7-12): k1, k2 minimise |p1 + k1 v1 - (p2 + k2 v2)|^2, the
// estimate is the midpoint, the gap the distance between the two points.
struct RayIntersection {
  RayStatus status = RayStatus::Ok;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the midpoint
  double gap = 0;
  double k1 = 0, k2 = 0;
};
// min_angle: rays closer to parallel than this (radians, in [0, pi/2]; outside is an Error) give
// RayStatus::Parallel.
RayIntersection closest_points(const Ray& a, const Ray& b, double min_angle = 1e-4);
// The same, throwing Error (a ValueError in Python) on parallel, behind-camera or non-finite rays.
RayIntersection intersect_rays(const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                               const Eigen::Vector3d& p2, const Eigen::Vector3d& v2,
                               double min_angle = 1e-4);

// Beyond the paper: the least-squares point closest to all of a feature's rays, weighted by the
// angular pixel noise at each ray's range, with its covariance
//   C = (sum_i w_i (I - v_i v_i^T))^-1,   w_i = 1 / (range_i * sigma_angle)^2,
// where sigma_angle = pixel_sigma / focal length. One reweighting pass uses the ranges of the
// unweighted solution. Fails (status) for fewer than two rays, near-parallel sets, points behind.
// sigma_angle must be in [1e-12, 1] radians, min_angle in [0, pi/2] (an Error otherwise).
struct Triangulation {
  RayStatus status = RayStatus::Ok;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};
Triangulation triangulate(std::span<const Ray> rays, double sigma_angle = 1e-3,
                          double min_angle = 1e-4);

}  // namespace sightline
