// From tracks to 3D points (reference paper, II.E, and beyond it): every observation of a track
// kept with the pose it was seen from, its rays, the epipolar check against the telemetry's motion,
// triangulation once the rays have parallax enough, and the update of the feature map. One class,
// so the simulator, replay and Python users run the same bookkeeping.
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "sightline/geometry/rays.hpp"
#include "sightline/mapping/feature_map.hpp"
#include "sightline/vision/tracker.hpp"

namespace sightline {

struct LocalizationOptions {
  // The angle between a track's first and last ray needed before it is localised (radians). The
  // paper intersects rays a fixed number of frames apart; gating by parallax keeps the range error
  // bounded whatever the speed and frame rate.
  double min_parallax = 0.02;
  int min_observations = 3;  // positions in a track's history before it is localised (>= 2)
  int max_rays = 16;         // rays used per triangulation, spread evenly over the history (>= 2)
  bool two_ray = false;      // the paper's closest point of the first and last rays (eqs. 7-12)
  double pixel_sigma = 0.5;  // tracking noise (pixels) for the N-ray weights and covariance
  // A track's newest ray must lie within this angle (radians, about pixels / fx) of the epipolar
  // plane through its first ray and the two camera centres: a correlation that jumped to another
  // surface point fails it. Checked only when the baseline exceeds min_baseline.
  double max_epipolar_error = 0.004;
  double min_baseline = 0.5;  // metres
  // After triangulation every ray must pass within this many pixels (RMS over the rays, as angles
  // times fx) of the point: a track that slid along an occluding edge (a T-junction of a near and
  // a far surface) has no single point behind it. 0 turns the test off.
  double max_reprojection_error = 1.5;
  // A point is written to the map only once its standard deviation along its worst axis (from the
  // triangulation's covariance) is at most this fraction of its range: parallax alone does not see
  // that a ray set is ill-conditioned (few rays, a grazing ground point). 0 turns the test off.
  double max_relative_sigma = 0.0;
  double min_range = 1.0,
         max_range = 1000.0;  // located points outside (metres from the camera) are dropped
  // Seconds a map point survives without a new localisation. Obstacles stand still, and while the
  // vehicle orbits one it may look away from it for half a minute: keep them that long.
  double map_max_age = 60.0;
};

// What happened to one track this frame.
enum class LocalizationStatus : std::uint8_t {
  Located,             // triangulated and written to the map
  Waiting,             // too few observations or too little parallax yet
  EpipolarReject,      // the newest observation is off the epipolar plane: a wrong correlation
  ReprojectionReject,  // the rays do not meet in one point (a feature on an occluding edge)
  Failed,              // triangulation failed (parallel, behind the camera) or out of range
};
std::string_view localization_status_name(LocalizationStatus status) noexcept;

struct LocatedFeature {
  int id = 0;  // the track's id (also the map point's)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double range = 0;      // metres from the newest camera centre
  int observations = 0;  // rays used
  int track_length = 0;  // positions in the history
  int first_frame = 0;   // frame of the track's first observation
};

struct LocalizationCounts {
  int located = 0, waiting = 0, epipolar_rejected = 0, reprojection_rejected = 0, failed = 0;
};

class FeatureLocalizer {
 public:
  FeatureLocalizer(Camera camera, Gimbal gimbal, LocalizationOptions options = {});

  // One frame: `pose` is the telemetry pose the Tracker's frame `frame` was taken from (the
  // tracker's frame_index()), `time` its time in seconds, `tracks` the tracker's live tracks after
  // that frame. Poses must be given for consecutive frames (every frame the tracker saw). Tracks
  // rejected by the epipolar or reprojection test are listed in rejected() so the caller can drop
  // them from the tracker.
  const std::vector<LocatedFeature>& update(int frame, double time, const Pose& pose,
                                            std::span<const Track> tracks);

  const std::vector<LocatedFeature>& located() const noexcept { return located_; }  // this frame
  const std::vector<int>& rejected() const noexcept { return rejected_; }  // this frame, ids
  const LocalizationCounts& counts() const noexcept { return counts_; }    // this frame
  const LocalizationCounts& totals() const noexcept { return totals_; }    // since construction
  const FeatureMap& map() const noexcept { return map_; }
  const Camera& camera() const noexcept { return camera_; }
  const Gimbal& gimbal() const noexcept { return gimbal_; }
  const LocalizationOptions& options() const noexcept { return options_; }
  // The pose recorded for a frame still in the window (the tracker's max_history frames), or an
  // Error.
  const Pose& pose(int frame) const;
  void reset();

 private:
  // Locates a track that ends in the newest frame of the window.
  LocalizationStatus locate(const Track& track, LocatedFeature& out) const;

  Camera camera_;
  Gimbal gimbal_;
  LocalizationOptions options_;
  FeatureMap map_;
  // A pose of the window, and what every ray cast from it shares (computed once, when it arrives).
  struct PoseFrame {
    Pose pose;
    Eigen::Matrix3d rotation;  // camera_to_ned(pose, gimbal)
    Eigen::Vector3d origin;    // camera_centre(pose, gimbal)
  };
  const PoseFrame& frame_at(int frame) const;  // throws unless the window holds it
  Ray ray(int frame,
          cv::Point2d pixel) const;  // pixel_to_ray(camera, pose(frame), gimbal, pixel), to the bit
  std::deque<PoseFrame> poses_;      // poses_[i] is frame first_pose_frame_ + i
  int first_pose_frame_ = 0;
  std::vector<LocatedFeature> located_;
  std::vector<int> rejected_;
  LocalizationCounts counts_, totals_;
};

}  // namespace sightline
