// FeatureLocalizer: the bookkeeping between the tracker and the map (see localization.hpp).
#include "sightline/localization.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "geometry/rays.hpp"
#include "sightline/parameters.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

constexpr std::array<std::string_view, 5> kStatusNames = {"located", "waiting", "epipolar_reject",
                                                          "reprojection_reject", "failed"};

bool finite_pose(const Pose& p) {
  return p.position.allFinite() && std::isfinite(p.yaw) && std::isfinite(p.pitch) &&
         std::isfinite(p.roll);
}

void require(bool ok, const std::string& message) {
  if (!ok) throw Error("FeatureLocalizer: " + message);
}

}  // namespace

std::string_view localization_status_name(LocalizationStatus status) noexcept {
  const auto i = static_cast<std::size_t>(status);
  return i < kStatusNames.size() ? kStatusNames[i] : "unknown";
}

FeatureLocalizer::FeatureLocalizer(Camera camera, Gimbal gimbal, LocalizationOptions options)
    : camera_(std::move(camera)),
      gimbal_(std::move(gimbal)),
      options_(options),
      map_(options.map_max_age) {
  camera_.validate();
  const LocalizationOptions& o = options_;
  require(std::isfinite(gimbal_.azimuth) && std::isfinite(gimbal_.elevation) &&
              gimbal_.offset.allFinite(),
          "the gimbal has a NaN or infinite value");
  // Every option against its declaration (sightline/parameters.hpp), as the scenario reader does.
  check_parameters([&o](auto&& visit) { visit_localization_parameters(o, visit); },
                   "FeatureLocalizer");
  require(o.max_range > o.min_range, "the range limits must satisfy 0 <= min_range < max_range");
}

void FeatureLocalizer::reset() {
  map_ = FeatureMap(options_.map_max_age);
  poses_.clear();
  first_pose_frame_ = 0;
  located_.clear();
  rejected_.clear();
  counts_ = totals_ = {};
}

const FeatureLocalizer::PoseFrame& FeatureLocalizer::frame_at(int frame) const {
  const long i = static_cast<long>(frame) - first_pose_frame_;
  if (i < 0 || i >= static_cast<long>(poses_.size()))
    throw Error("FeatureLocalizer.pose: frame " + std::to_string(frame) +
                " is not in the window [" + std::to_string(first_pose_frame_) + ", " +
                std::to_string(first_pose_frame_ + static_cast<long>(poses_.size())) + ")");
  return poses_[static_cast<std::size_t>(i)];
}

const Pose& FeatureLocalizer::pose(int frame) const { return frame_at(frame).pose; }

Ray FeatureLocalizer::ray(int frame, cv::Point2d pixel) const {
  detail::check_pixel(pixel);
  const PoseFrame& f = frame_at(frame);
  return detail::ray_through(f.rotation, f.origin, detail::normalise_pixel(camera_, pixel), pixel);
}

// The epipolar test compares the newest ray with the plane through the first ray and both camera
// centres: a static point seen twice lies in it, whatever the rotation between the views; a match
// that slid to another surface point leaves it. The angle is measured at the newest camera, so it
// is about pixels / fx. Parallax is the angle between the first and newest rays: for a static point
// only the baseline makes it, so it bounds the range error (sigma_range / range ~ sigma_angle /
// parallax).
LocalizationStatus FeatureLocalizer::locate(const Track& track, LocatedFeature& out) const {
  const LocalizationOptions& o = options_;
  // Observations whose poses are still known (a track may be older than the window when it began
  // before the localizer saw its first frame).
  const int first = std::max(track.first_frame, first_pose_frame_);
  const int last = track.last_frame();
  const int n = last - first + 1;
  if (n < o.min_observations) return LocalizationStatus::Waiting;
  const auto pixel = [&](int frame) {
    return track.history[static_cast<std::size_t>(frame - track.first_frame)];
  };
  const Ray r0 = ray(first, pixel(first));
  const Ray rn = ray(last, pixel(last));
  const Eigen::Vector3d baseline = rn.origin - r0.origin;
  if (baseline.norm() > o.min_baseline && o.max_epipolar_error > 0) {
    const Eigen::Vector3d normal = r0.direction.cross(baseline);
    // Near the epipole the plane is undefined (the point lies along the baseline): no test there.
    if (normal.norm() > 1e-6 * baseline.norm()) {
      const double error =
          std::asin(std::min(1.0, std::abs(normal.normalized().dot(rn.direction))));
      if (error > o.max_epipolar_error) return LocalizationStatus::EpipolarReject;
    }
  }
  const double parallax = std::acos(std::clamp(r0.direction.dot(rn.direction), -1.0, 1.0));
  if (parallax < o.min_parallax) return LocalizationStatus::Waiting;

  const double sigma_angle = o.pixel_sigma / camera_.fx;
  std::vector<Ray> rays;
  if (o.two_ray) {
    rays = {r0, rn};
  } else {
    const int m = std::min(n, o.max_rays);
    rays.reserve(static_cast<std::size_t>(m));
    for (int k = 0; k < m; ++k) {
      // Evenly spread over [first, last], both ends included.
      const int frame = first + static_cast<int>(static_cast<long long>(k) * (n - 1) / (m - 1));
      rays.push_back(frame == first ? r0 : frame == last ? rn : ray(frame, pixel(frame)));
    }
  }
  const Triangulation t = triangulate(rays, sigma_angle, 1e-6);
  if (t.status != RayStatus::Ok) return LocalizationStatus::Failed;
  Eigen::Vector3d point = t.point;
  if (o.two_ray) {
    const RayIntersection x = closest_points(r0, rn, 1e-6);
    if (x.status != RayStatus::Ok) return LocalizationStatus::Failed;
    point = x.point;  // the paper's midpoint (eqs. 7-12); the covariance is the two rays' own
  }
  if (o.max_reprojection_error > 0) {
    double sum_sq = 0;
    for (const Ray& r : rays) {
      const Eigen::Vector3d to_point = point - r.origin;
      const double angle =
          std::atan2(to_point.cross(r.direction).norm(), to_point.dot(r.direction));
      sum_sq += angle * angle;
    }
    const double rms_pixels = std::sqrt(sum_sq / rays.size()) * camera_.fx;
    if (rms_pixels > o.max_reprojection_error) return LocalizationStatus::ReprojectionReject;
  }
  const double range = (point - rn.origin).norm();
  if (!(range >= o.min_range && range <= o.max_range)) return LocalizationStatus::Failed;
  if (o.max_relative_sigma > 0) {
    const double worst =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(t.covariance, Eigen::EigenvaluesOnly)
            .eigenvalues()
            .maxCoeff();
    if (!(std::sqrt(std::max(worst, 0.0)) <= o.max_relative_sigma * range))
      return LocalizationStatus::Waiting;
  }
  out.id = track.id;
  out.point = point;
  out.covariance = t.covariance;
  out.range = range;
  out.observations = static_cast<int>(rays.size());
  out.track_length = static_cast<int>(track.history.size());
  out.first_frame = track.first_frame;
  return LocalizationStatus::Located;
}

const std::vector<LocatedFeature>& FeatureLocalizer::update(int frame, double time,
                                                            const Pose& pose,
                                                            std::span<const Track> tracks) {
  require(finite_pose(pose), "update: the pose has a NaN or infinite value");
  require(std::isfinite(time), "update: time is not finite");
  if (poses_.empty()) {
    first_pose_frame_ = frame;
  } else {
    const int expected = first_pose_frame_ + static_cast<int>(poses_.size());
    require(frame == expected, "update: frame " + std::to_string(frame) + " follows frame " +
                                   std::to_string(expected - 1) +
                                   " (poses must be given for consecutive frames)");
  }
  poses_.push_back({pose, camera_to_ned(pose, gimbal_), camera_centre(pose, gimbal_)});
  located_.clear();
  rejected_.clear();
  counts_ = {};
  for (const Track& t : tracks) {
    if (t.history.empty() || t.last_frame() != frame) {
      throw Error("FeatureLocalizer: update: track " + std::to_string(t.id) + " ends in frame " +
                  std::to_string(t.last_frame()) + ", not the given frame " +
                  std::to_string(frame));
    }
    LocatedFeature f;
    switch (locate(t, f)) {
      case LocalizationStatus::Located:
        map_.update({f.id, f.point, f.covariance, time});
        located_.push_back(f);
        ++counts_.located;
        break;
      case LocalizationStatus::Waiting:
        ++counts_.waiting;
        break;
      case LocalizationStatus::EpipolarReject:
        rejected_.push_back(t.id);
        ++counts_.epipolar_rejected;
        break;
      case LocalizationStatus::ReprojectionReject:
        rejected_.push_back(t.id);
        ++counts_.reprojection_rejected;
        break;
      case LocalizationStatus::Failed:
        ++counts_.failed;
        break;
    }
  }
  map_.age_out(time);
  // Keep the poses back to the oldest live track's first frame (always the current one).
  int oldest = frame;
  for (const Track& t : tracks) oldest = std::min(oldest, t.first_frame);
  while (first_pose_frame_ < oldest && poses_.size() > 1) {
    poses_.pop_front();
    ++first_pose_frame_;
  }
  totals_.located += counts_.located;
  totals_.waiting += counts_.waiting;
  totals_.epipolar_rejected += counts_.epipolar_rejected;
  totals_.reprojection_rejected += counts_.reprojection_rejected;
  totals_.failed += counts_.failed;
  return located_;
}

}  // namespace sightline
