#include "sightline/geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>

#include "geometry/rays.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
// Exactly zero (a subnormal direction is a direction: its squared norm would underflow to 0).
bool is_zero(const Eigen::Vector3d& v) { return v.cwiseAbs().maxCoeff() == 0; }

void check_pose(const Pose& pose, const char* who) {
  if (!pose.position.allFinite() || !std::isfinite(pose.yaw) || !std::isfinite(pose.pitch) ||
      !std::isfinite(pose.roll))
    throw Error(std::string(who) + ": pose has a NaN or infinite position or angle");
}

void check_gimbal(const Gimbal& g, const char* who) {
  if (!std::isfinite(g.azimuth) || !std::isfinite(g.elevation) || !g.offset.allFinite())
    throw Error(std::string(who) + ": gimbal has a NaN or infinite angle or offset");
}

cv::Mat distortion_of(const Camera& c) {
  return c.distortion.empty() ? cv::Mat() : cv::Mat(c.distortion, true).reshape(1, 1);
}

}  // namespace

Camera Camera::from_fov(int width, int height, double horizontal_fov) {
  if (width <= 0 || height <= 0) throw Error("Camera.from_fov: width and height must be positive");
  if (!(horizontal_fov > 0 && horizontal_fov < CV_PI))
    throw Error("Camera.from_fov: horizontal_fov must be in (0, pi) radians, got " +
                std::to_string(horizontal_fov));
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * horizontal_fov);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

cv::Matx33d Camera::matrix() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }

void Camera::validate() const {
  if (!(std::isfinite(fx) && fx > 0))
    throw Error("Camera: fx must be positive and finite, got " + std::to_string(fx));
  if (!(std::isfinite(fy) && fy > 0))
    throw Error("Camera: fy must be positive and finite, got " + std::to_string(fy));
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw Error("Camera: cx and cy must be finite");
  if (width <= 0 || height <= 0) throw Error("Camera: width and height must be positive");
  const std::size_t n = distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8)
    throw Error("Camera: distortion must have 0, 4, 5 or 8 coefficients, got " + std::to_string(n));
  for (double d : distortion)
    if (!std::isfinite(d)) throw Error("Camera: distortion coefficients must be finite");
}

namespace {

std::string text(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         ")";
}

void require_finite(double v, const char* name) {
  if (!std::isfinite(v))
    throw Error(std::string(name) + " must be finite, got " + std::to_string(v));
}

}  // namespace

void Gimbal::validate() const {
  require_finite(azimuth, "Gimbal: azimuth");
  require_finite(elevation, "Gimbal: elevation");
  if (!offset.allFinite()) throw Error("Gimbal: offset must be finite, got " + text(offset));
}

void Pose::validate() const {
  if (!position.allFinite()) throw Error("Pose: position must be finite, got " + text(position));
  require_finite(yaw, "Pose: yaw");
  require_finite(pitch, "Pose: pitch");
  require_finite(roll, "Pose: roll");
}

Eigen::Matrix3d body_to_ned(const Pose& p) {
  return (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d gimbal_to_body(const Gimbal& g) {
  return (Eigen::AngleAxisd(g.azimuth, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(g.elevation, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

Eigen::Matrix3d camera_to_gimbal() {
  Eigen::Matrix3d m;
  // Columns: the camera's x (right), y (down) and z (optical axis) in gimbal axes (x forward, y
  // right, z down).
  m << 0, 0, 1,  //
      1, 0, 0,   //
      0, 1, 0;
  return m;
}

Eigen::Matrix3d camera_to_ned(const Pose& pose, const Gimbal& gimbal) {
  return body_to_ned(pose) * gimbal_to_body(gimbal) * camera_to_gimbal();
}

Eigen::Vector3d camera_centre(const Pose& pose, const Gimbal& gimbal) {
  return pose.position + body_to_ned(pose) * gimbal.offset;
}

void detail::check_pixel(cv::Point2d p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y))
    throw Error("pixel_to_ray: pixel has a NaN or infinite coordinate");
  if (std::abs(p.x) > kMaxPixelCoordinate || std::abs(p.y) > kMaxPixelCoordinate)
    throw Error("pixel_to_ray: pixel (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                ") lies beyond +-1e9 px");
}

namespace {

bool without_distortion(const Camera& camera) {
  return std::all_of(camera.distortion.begin(), camera.distortion.end(),
                     [](double k) { return k == 0; });
}

// OpenCV's own arithmetic without distortion (cvUndistortPointsInternal: x = (u - cx) * ifx, ifx
// = 1. / fx, then nothing changes it).
cv::Point2d plane_point(const Camera& camera, cv::Point2d p) {
  return {(p.x - camera.cx) * (1. / camera.fx), (p.y - camera.cy) * (1. / camera.fy)};
}

}  // namespace

void detail::normalise_pixels(const Camera& camera, std::span<const cv::Point2d> pixels,
                              std::vector<cv::Point2d>& out) {
  out.resize(pixels.size());
  if (without_distortion(camera)) {
    for (std::size_t i = 0; i < pixels.size(); ++i) out[i] = plane_point(camera, pixels[i]);
    return;
  }
  const std::vector<cv::Point2d> in(pixels.begin(), pixels.end());
  cv::undistortPoints(
      in, out, camera.matrix(), distortion_of(camera), cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
}

cv::Point2d detail::normalise_pixel(const Camera& camera, cv::Point2d pixel) {
  if (without_distortion(camera)) return plane_point(camera, pixel);
  std::vector<cv::Point2d> out;
  normalise_pixels(camera, {&pixel, 1}, out);
  return out.front();
}

Ray detail::ray_through(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin,
                        cv::Point2d n, cv::Point2d pixel) {
  // OpenCV's iterative undistortion diverges where a lens model does not invert: say so rather
  // than return a NaN ray.
  if (!std::isfinite(n.x) || !std::isfinite(n.y))
    throw Error("pixel_to_ray: pixel (" + std::to_string(pixel.x) + ", " + std::to_string(pixel.y) +
                ") cannot be undistorted: the camera's distortion model does not invert there");
  // stableNormalized: a far pixel's (x, y, 1) would overflow the plain norm.
  return {origin, (rotation * Eigen::Vector3d(n.x, n.y, 1.0)).stableNormalized()};
}

std::vector<Ray> pixels_to_rays(const Camera& camera, const Pose& pose, const Gimbal& gimbal,
                                std::span<const cv::Point2d> pixels) {
  camera.validate();
  check_pose(pose, "pixel_to_ray");
  check_gimbal(gimbal, "pixel_to_ray");
  for (const cv::Point2d& p : pixels) detail::check_pixel(p);
  std::vector<Ray> rays;
  if (pixels.empty()) return rays;
  std::vector<cv::Point2d> normalised;
  detail::normalise_pixels(camera, pixels, normalised);
  const Eigen::Matrix3d rotation = camera_to_ned(pose, gimbal);
  const Eigen::Vector3d origin = camera_centre(pose, gimbal);
  rays.reserve(pixels.size());
  for (std::size_t i = 0; i < normalised.size(); ++i)
    rays.push_back(detail::ray_through(rotation, origin, normalised[i], pixels[i]));
  return rays;
}

Ray pixel_to_ray(const Camera& camera, const Pose& pose, const Gimbal& gimbal, cv::Point2d pixel) {
  const cv::Point2d one[1] = {pixel};
  return pixels_to_rays(camera, pose, gimbal, one).front();
}

std::vector<std::optional<cv::Point2d>> project(const Camera& camera, const Pose& pose,
                                                const Gimbal& gimbal,
                                                std::span<const Eigen::Vector3d> points) {
  camera.validate();
  check_pose(pose, "project");
  check_gimbal(gimbal, "project");
  const Eigen::Matrix3d to_camera = camera_to_ned(pose, gimbal).transpose();
  const Eigen::Vector3d origin = camera_centre(pose, gimbal);
  std::vector<std::optional<cv::Point2d>> out(points.size());
  std::vector<cv::Point3d> in_front;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite(points[i])) throw Error("project: point " + std::to_string(i) + " is not finite");
    const Eigen::Vector3d c = to_camera * (points[i] - origin);
    if (!(c.z() > 0)) continue;
    in_front.emplace_back(c.x(), c.y(), c.z());
    index.push_back(i);
  }
  if (in_front.empty()) return out;
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(in_front, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera.matrix(),
                    distortion_of(camera), pixels);
  for (std::size_t k = 0; k < index.size(); ++k) out[index[k]] = pixels[k];
  return out;
}

std::optional<cv::Point2d> project(const Camera& camera, const Pose& pose, const Gimbal& gimbal,
                                   const Eigen::Vector3d& point) {
  const Eigen::Vector3d one[1] = {point};
  return project(camera, pose, gimbal, one).front();
}

cv::Matx33d rotation_homography(const Camera& camera, const Pose& from, const Pose& to,
                                const Gimbal& gimbal) {
  camera.validate();
  check_pose(from, "rotation_homography");
  check_pose(to, "rotation_homography");
  check_gimbal(gimbal, "rotation_homography");
  // A direction d_ned seen as camera1 coordinates c1 = R1^T d is c2 = R2^T R1 c1 in camera 2.
  const Eigen::Matrix3d r = camera_to_ned(to, gimbal).transpose() * camera_to_ned(from, gimbal);
  Eigen::Matrix3d k;
  k << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  const Eigen::Matrix3d h = k * r * k.inverse();
  cv::Matx33d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = h(i, j) / h(2, 2);
  return out;
}

namespace {
// Beyond pi/2 the sine the parallel test compares with falls again, and a NaN passes every test.
void check_min_angle(const char* who, double min_angle) {
  if (!(min_angle >= 0 && min_angle <= std::numbers::pi / 2))
    throw Error(std::string(who) + ": min_angle must be in [0, pi/2] radians, got " +
                std::to_string(min_angle));
}
}  // namespace

std::string_view ray_status_name(RayStatus status) noexcept {
  static constexpr std::array<std::string_view, 5> names = {"ok", "parallel", "behind_camera",
                                                            "non_finite", "no_baseline"};
  const auto i = static_cast<std::size_t>(status);
  return i < names.size() ? names[i] : "unknown";
}

RayIntersection closest_points(const Ray& a, const Ray& b, double min_angle) {
  check_min_angle("closest_points", min_angle);
  RayIntersection r;
  if (!finite(a.origin) || !finite(a.direction) || !finite(b.origin) || !finite(b.direction) ||
      is_zero(a.direction) || is_zero(b.direction)) {
    r.status = RayStatus::NonFinite;
    return r;
  }
  if (a.origin == b.origin) {  // one viewpoint: the rays meet there, but nothing is located
    r.status = RayStatus::NoBaseline;
    return r;
  }
  // stableNormalized: directions of length 1e300 are as good as unit ones (the plain norm
  // overflows).
  const Eigen::Vector3d v1 = a.direction.stableNormalized(), v2 = b.direction.stableNormalized();
  // Eq. 7-12: d/dk1 and d/dk2 of |p1 + k1 v1 - p2 - k2 v2|^2 = 0 give
  //   [ v1.v1  -v1.v2 ] [k1]   [ (p2 - p1).v1 ]
  //   [ v1.v2  -v2.v2 ] [k2] = [ (p2 - p1).v2 ]
  const double b12 = v1.dot(v2);
  const Eigen::Vector3d w = b.origin - a.origin;
  const double d1 = w.dot(v1), d2 = w.dot(v2);
  const double det = b12 * b12 - 1.0;  // of [[1, -b], [b, -1]] with unit directions
  // Exactly parallel rays (det 0) are parallel whatever min_angle says, 0 included.
  const double sin_angle = std::sqrt(std::max(0.0, 1.0 - b12 * b12));
  if (sin_angle < std::sin(min_angle) || !(det < 0)) {
    r.status = RayStatus::Parallel;
    return r;
  }
  r.k1 = (-d1 + b12 * d2) / det;
  r.k2 = (-b12 * d1 + d2) / det;
  const Eigen::Vector3d q1 = a.origin + r.k1 * v1, q2 = b.origin + r.k2 * v2;
  r.point = 0.5 * (q1 + q2);
  r.gap = (q1 - q2).norm();
  if (r.k1 <= 0 || r.k2 <= 0) r.status = RayStatus::BehindCamera;
  return r;
}

RayIntersection intersect_rays(const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                               const Eigen::Vector3d& p2, const Eigen::Vector3d& v2,
                               double min_angle) {
  check_min_angle("intersect_rays", min_angle);
  if (v1.allFinite() && is_zero(v1)) throw Error("intersect_rays: v1 has zero length");
  if (v2.allFinite() && is_zero(v2)) throw Error("intersect_rays: v2 has zero length");
  const RayIntersection r = closest_points({p1, v1}, {p2, v2}, min_angle);
  switch (r.status) {
    case RayStatus::Ok:
      return r;
    case RayStatus::Parallel:
      throw Error("intersect_rays: the rays are parallel (less than min_angle apart)");
    case RayStatus::BehindCamera:
      throw Error("intersect_rays: the closest points lie behind a ray's origin");
    case RayStatus::NonFinite:
      throw Error("intersect_rays: p1, v1, p2 or v2 is not finite");
    case RayStatus::NoBaseline:
      throw Error("intersect_rays: p1 and p2 coincide (no baseline, so no parallax)");
  }
  return r;
}

Triangulation triangulate(std::span<const Ray> rays, double sigma_angle, double min_angle) {
  // Outside this range the weights 1 / (range sigma)^2 overflow or underflow to a NaN covariance.
  if (!(sigma_angle >= 1e-12 && sigma_angle <= 1))
    throw Error("triangulate: sigma_angle must be in [1e-12, 1] radians, got " +
                std::to_string(sigma_angle));
  check_min_angle("triangulate", min_angle);
  Triangulation t;
  if (rays.size() < 2) {
    t.status = RayStatus::Parallel;  // one ray has no parallax
    return t;
  }
  for (const Ray& r : rays)
    if (!finite(r.origin) || !finite(r.direction) || is_zero(r.direction)) {
      t.status = RayStatus::NonFinite;
      return t;
    }
  if (std::all_of(rays.begin(), rays.end(),
                  [&](const Ray& r) { return r.origin == rays[0].origin; })) {
    t.status = RayStatus::NoBaseline;
    return t;
  }
  const auto solve = [&](auto weight) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double total = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Eigen::Vector3d v = rays[i].direction.stableNormalized();
      const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - v * v.transpose();
      const double w = weight(i);
      a += w * p;
      b += w * p * rays[i].origin;
      total += w;
    }
    return std::tuple{a, b, total};
  };
  auto [a0, b0, n0] = solve([](std::size_t) { return 1.0; });
  // Near-parallel: the smallest eigenvalue of the mean projector is 1 - cos(angle) for two rays.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a0 / n0);
  // Below ~1e-15 (rays within about 5e-8 rad) the system is singular in float64, whatever
  // min_angle.
  if (!(eig.eigenvalues()(0) >= std::max(0.5 * (1.0 - std::cos(min_angle)), 1e-15))) {
    t.status = RayStatus::Parallel;
    return t;
  }
  const Eigen::Vector3d x0 = a0.ldlt().solve(b0);
  std::vector<double> range(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    range[i] = (x0 - rays[i].origin).dot(rays[i].direction.stableNormalized());
    if (range[i] <= 0) {
      t.status = RayStatus::BehindCamera;
      t.point = x0;
      return t;
    }
  }
  auto [a, b, n] = solve(
      [&](std::size_t i) { return 1.0 / ((range[i] * sigma_angle) * (range[i] * sigma_angle)); });
  (void)n;
  t.point = a.ldlt().solve(b);
  t.covariance = a.inverse();
  return t;
}

}  // namespace sightline
