// The per-frame pipeline that `fly` and `replay` share: tracking with the rotation homography from the
// telemetry's attitude change, localisation, the map clustered into cylinders over the known terrain,
// and (with waypoints) the avoidance manager's decision. One class, so a recorded flight replays
// through exactly the code the live loop ran, and the two give the same bits. Private to the simulator.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "outputs.hpp"
#include "sightline/backend.hpp"
#include "sightline/geometry.hpp"
#include "sightline/guidance.hpp"
#include "sightline/localization.hpp"
#include "sightline/mapping.hpp"
#include "sightline/sim/scenario.hpp"
#include "sightline/terrain.hpp"
#include "sightline/tracking.hpp"

namespace sightline::sim::detail {

// Sets the library's thread count for a run and restores it when the run ends.
struct ThreadScope {
  int previous;
  explicit ThreadScope(int threads) : previous(num_threads()) { set_num_threads(threads); }
  ~ThreadScope() { set_num_threads(previous); }
};

// Everything the pipeline is configured with; the simulator fills it from the scenario, replay from
// the calibration, the mount file and the settings.
struct PipelineSetup {
  Camera camera;
  Gimbal gimbal;
  PipelineSpec pipeline;
  Backend backend = Backend::Auto;     // resolved by the caller
  std::vector<Waypoint> waypoints;     // empty: no avoidance decisions
  VehicleParams vehicle;
  double airspeed = 13;                // commanded airspeed, m/s
};

// The mean milliseconds of each pipeline stage, accumulated over frames.
struct StageTimes {
  double harris = 0, select = 0, track = 0, locate = 0, cluster = 0, guidance = 0;
};

class FramePipeline {
 public:
  // floors: the known terrain the cylinders stand on (when pipeline.terrain_floors); must outlive this.
  FramePipeline(const PipelineSetup& setup, const Terrain* floors);

  // One frame: `image` (CV_8UC1) taken at `time` from the telemetry pose `reported`; `state` is what
  // the navigation filter reports (position, course, speeds) and is used only with waypoints.
  // after_tracking runs between tracking and localisation (the simulator records new tracks' truth).
  void process(const cv::Mat& image, double time, const Pose& reported, const VehicleState& state,
               const std::function<void(const Tracker&)>& after_tracking = {});

  const Tracker& tracker() const noexcept { return tracker_; }
  const FeatureLocalizer& localizer() const noexcept { return localizer_; }
  bool guided() const noexcept { return manager_.has_value(); }
  const AvoidanceManager& manager() const { return *manager_; }
  int frame() const noexcept { return tracker_.frame_index(); }
  // This frame's map, its cluster labels and cylinders, and the command (with waypoints).
  const std::vector<MapPoint>& points() const noexcept { return points_; }
  const std::vector<int>& labels() const noexcept { return labels_; }
  const std::vector<Cylinder>& cylinders() const noexcept { return cylinders_; }
  const std::optional<VehicleCommand>& command() const noexcept { return command_; }
  std::optional<int> avoided_label() const;
  const StageTimes& times() const noexcept { return times_; }

  // The rows of cylinders.csv and decisions.csv for this frame, and the overlay frame.
  void cylinder_rows(CsvTable& table, double time) const;
  void decision_row(CsvTable& table, double time) const;
  cv::Mat overlay(const cv::Mat& image, double time) const;

  static std::vector<std::string> cylinder_columns();
  static std::vector<std::string> decision_columns();

 private:
  PipelineSetup setup_;
  const Terrain* floors_;
  Tracker tracker_;
  FeatureLocalizer localizer_;
  std::optional<AvoidanceManager> manager_;
  Pose reported_ = {}, previous_reported_ = {};
  std::vector<MapPoint> points_;
  std::vector<int> labels_;
  std::vector<Cylinder> cylinders_;
  std::optional<VehicleCommand> command_;
  StageTimes times_;
};

}  // namespace sightline::sim::detail
