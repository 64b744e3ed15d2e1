// Camera, gimbal and vehicle frames (docs/architecture.md, "Frames and units"), and the rotations
// between them.
//
// Metres, radians. Inertial frame north-east-down (NED). Body attitude yaw psi, pitch theta, roll
// phi (Z-Y-X): R_body_to_ned = Rz(psi) Ry(theta) Rx(phi). Gimbal azimuth (about body z, positive to
// the right) then elevation (about the gimbal's y, positive up): R_gimbal_to_body = Rz(az) Ry(el).
// The gimbal frame has x along the optical axis, y right, z down; the camera frame has x right,
// y down, z along the optical axis (Beard & McLain, Small Unmanned Aircraft, ch. 2 and 13).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace sightline {

// Pinhole intrinsics with OpenCV's distortion model (k1 k2 p1 p2 [k3 [k4 k5 k6]]).
struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  std::vector<double> distortion;  // empty, 4, 5 or 8 coefficients

  // A distortion-free camera with the given horizontal field of view, principal point at the
  // centre.
  static Camera from_fov(int width, int height, double horizontal_fov);
  cv::Matx33d matrix() const;
  void validate() const;  // throws Error naming the bad field
};

struct Gimbal {
  double azimuth = 0, elevation = 0;                 // radians
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // camera centre in the body frame, metres
  void validate() const;  // throws Error naming the non-finite field ("Gimbal: offset ...")
};

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // NED, metres (down = -altitude)
  double yaw = 0, pitch = 0, roll = 0;                 // radians
  void validate() const;  // throws Error naming the non-finite field ("Pose: position ...")
};

Eigen::Matrix3d body_to_ned(const Pose& pose);
Eigen::Matrix3d gimbal_to_body(const Gimbal& gimbal);
Eigen::Matrix3d camera_to_gimbal();
// The camera's orientation and centre in the inertial frame.
Eigen::Matrix3d camera_to_ned(const Pose& pose, const Gimbal& gimbal);
Eigen::Vector3d camera_centre(const Pose& pose, const Gimbal& gimbal);

}  // namespace sightline
