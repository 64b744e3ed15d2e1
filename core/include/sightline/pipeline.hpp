// The per-frame pipeline, as one public API: a frame and the telemetry pose it was taken from in,
// a FrameResult out. Inside, in order: the Tracker (Harris, selection, correlation tracking with
// the rotation homography from the telemetry's attitude change as prediction), the FeatureLocalizer
// (epipolar and ray checks, triangulation), the map clustered into bounding cylinders over the
// known terrain (the Mapper), and, given waypoints, the AvoidanceManager's command. Compute only:
// no file, video or clock beyond the stage timings. `sightline fly`, `sightline replay`, the loop
// benchmark and Python's `sightline.Pipeline` all run this class, so a recorded flight replays
// through exactly the code the live loop ran.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/backend.hpp"
#include "sightline/geometry/localization.hpp"
#include "sightline/geometry/rays.hpp"
#include "sightline/guidance/avoidance_manager.hpp"
#include "sightline/mapping/clustering.hpp"
#include "sightline/mapping/cylinders.hpp"
#include "sightline/mapping/feature_map.hpp"
#include "sightline/mapping/terrain.hpp"
#include "sightline/vision/tracker.hpp"

namespace sightline {

// Every parameter of the pipeline's stages (a scenario file's tracking, harris, features,
// localization, mapping and avoidance sections).
struct PipelineSpec {
  TrackerOptions tracker;  // tracking, harris, features, target_count, max_history
  LocalizationOptions localization;
  double cluster_threshold = 12;  // metres (agglomerative cut)
  Linkage linkage = Linkage::Single;
  int min_cluster_size = 8;    // smaller clusters are ignored as noise
  bool terrain_floors = true;  // cylinders stand on the known terrain (else open)
  AvoidanceParams avoidance;
};

// Wall-clock milliseconds spent in each stage (for reports; results never depend on them).
struct StageTimes {
  double harris = 0, select = 0, track = 0, locate = 0, cluster = 0, guidance = 0;
  StageTimes& operator+=(const StageTimes& other) noexcept;
};

// What the map looks like after one frame's tracks were localised.
struct MapUpdate {
  std::span<const LocatedFeature> located;  // localised this frame (the map's new or moved points)
  std::span<const int> rejected;            // track ids the epipolar or ray checks rejected
  LocalizationCounts counts;                // this frame's verdicts, by kind
  std::span<const MapPoint> points;         // the whole map, by id
  std::span<const int> labels;              // each point's cluster (-1: in no cluster kept)
  std::span<const Cylinder> cylinders;      // one per cluster kept
  double locate_ms = 0, cluster_ms = 0;     // wall-clock time of localisation and of the rest
};

// Tracks to map: the FeatureLocalizer, then the map clustered into bounding cylinders standing on
// the known terrain (or open). Shared by FramePipeline and by front ends built from other trackers.
class Mapper {
 public:
  // floors: the terrain the cylinders stand on when spec.terrain_floors (nullptr: open); it must
  // outlive the Mapper.
  Mapper(const Camera& camera, const Gimbal& gimbal, const PipelineSpec& spec,
         const Terrain* floors);

  // One frame's tracks (the Tracker's live set after frame `frame`, taken at `time` from `pose`).
  // The views in the result stay valid until the next update. Drop result.rejected from the
  // tracker.
  const MapUpdate& update(int frame, double time, const Pose& pose, std::span<const Track> tracks);

  const MapUpdate& last() const noexcept { return update_; }
  const FeatureLocalizer& localizer() const noexcept { return localizer_; }

 private:
  FeatureLocalizer localizer_;
  double cluster_threshold_;
  Linkage linkage_;
  int min_cluster_size_;
  const Terrain* floors_;
  std::vector<MapPoint> points_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<int> labels_;
  std::vector<Cylinder> cylinders_;
  MapUpdate update_;
};

// How a FramePipeline is set up: the camera and its mount, every stage's parameters, the backend,
// and (for avoidance decisions) the waypoints and the vehicle.
struct PipelineConfig {
  Camera camera;
  Gimbal gimbal;
  PipelineSpec spec;
  Backend backend = Backend::Auto;  // resolved when the pipeline is made
  std::vector<Waypoint> waypoints;  // empty: no avoidance decisions (mapping only)
  VehicleParams vehicle;
  double airspeed = 13;  // commanded airspeed, m/s
};

// A track that began this frame, at the pixel of its first observation.
struct StartedTrack {
  int id = 0;
  cv::Point2d pixel;
};

// One frame's result. The views stay valid until the next process() call.
struct FrameResult {
  int frame = -1;                         // the tracker's frame index, from 0
  double time = 0;                        // seconds, as given
  std::span<const Track> tracks;          // the live tracks after localisation dropped its rejects
  std::span<const LostTrack> lost;        // tracks the tracker ended this frame, with why
  std::span<const StartedTrack> started;  // tracks that began this frame
  MapUpdate map;                          // localisation and the map's cylinders
  std::optional<VehicleCommand> command;  // with waypoints
  const AvoidanceStatus* avoidance = nullptr;  // with waypoints: what the manager is doing
  std::optional<int> avoided_label;  // the label of the cylinder being flown around, if any
  StageTimes times;                  // this frame's
};

class FramePipeline {
 public:
  // terrain: the known terrain, which the cylinders stand on (when spec.terrain_floors) and the
  // avoidance manager's commands are checked against (null: none is known); must outlive this.
  explicit FramePipeline(const PipelineConfig& config, const Terrain* terrain = nullptr);

  // One frame: `image` (CV_8UC1, the size of the first) taken at `time` (seconds, never decreasing)
  // from the telemetry pose `reported`; `state` is what the navigation filter reports (position,
  // course, speeds) and is used only with waypoints. Frames are consecutive: every frame is given.
  const FrameResult& process(const cv::Mat& image, double time, const Pose& reported,
                             const VehicleState& state = {});

  const FrameResult& last() const noexcept { return result_; }
  const PipelineConfig& config() const noexcept { return config_; }
  Backend backend() const noexcept { return config_.backend; }  // resolved
  const Tracker& tracker() const noexcept { return tracker_; }
  const Mapper& mapper() const noexcept { return mapper_; }
  const FeatureLocalizer& localizer() const noexcept { return mapper_.localizer(); }
  bool guided() const noexcept { return manager_.has_value(); }
  const AvoidanceManager& manager() const;                     // an Error without waypoints
  const Pose& reported() const noexcept { return reported_; }  // the last frame's pose

 private:
  PipelineConfig config_;
  Tracker tracker_;
  Mapper mapper_;
  std::optional<AvoidanceManager> manager_;
  Pose reported_ = {};
  std::vector<StartedTrack> started_;
  FrameResult result_;
};

}  // namespace sightline
