#include "pipeline.hpp"

#include <chrono>
#include <cstdio>
#include <numbers>

namespace sightline::sim::detail {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = 180.0 / std::numbers::pi;

double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

TrackerOptions tracker_options(const PipelineSetup& s) {
  TrackerOptions o = s.pipeline.tracker;
  o.tracking.backend = s.backend;
  return o;
}

}  // namespace

FramePipeline::FramePipeline(const PipelineSetup& setup, const Terrain* floors)
    : setup_(setup),
      floors_(floors),
      tracker_(tracker_options(setup)),
      localizer_(setup.camera, setup.gimbal, setup.pipeline.localization) {
  if (!setup.waypoints.empty()) manager_.emplace(setup.waypoints, VehicleModel(setup.vehicle), setup.pipeline.avoidance);
}

void FramePipeline::process(const cv::Mat& image, double time, const Pose& reported, const VehicleState& state,
                            const std::function<void(const Tracker&)>& after_tracking) {
  previous_reported_ = reported_;
  reported_ = reported;
  std::optional<cv::Matx33d> homography;
  if (tracker_.frame_index() >= 0) homography = rotation_homography(setup_.camera, previous_reported_, reported_, setup_.gimbal);
  tracker_.update(image, homography);
  times_.harris += tracker_.timings().harris_ms;
  times_.select += tracker_.timings().select_ms;
  times_.track += tracker_.timings().track_ms;
  if (after_tracking) after_tracking(tracker_);

  Clock::time_point start = Clock::now();
  localizer_.update(tracker_.frame_index(), time, reported_, tracker_.tracks());
  tracker_.drop(localizer_.rejected());
  times_.locate += ms_since(start);

  start = Clock::now();
  points_ = localizer_.map().points();
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(points_.size());
  for (const MapPoint& p : points_) positions.push_back(p.position);
  const PipelineSpec& pipe = setup_.pipeline;
  labels_ = cluster(positions, pipe.cluster_threshold, pipe.linkage, pipe.min_cluster_size);
  cylinders_ = bounding_cylinders(positions, labels_, pipe.terrain_floors ? floors_ : nullptr);
  times_.cluster += ms_since(start);

  command_.reset();
  if (manager_) {
    start = Clock::now();
    command_ = manager_->update(state, cylinders_, setup_.airspeed);
    times_.guidance += ms_since(start);
  }
}

std::optional<int> FramePipeline::avoided_label() const {
  if (!manager_) return std::nullopt;
  const AvoidanceStatus& status = manager_->status();
  if (status.avoiding && status.obstacle) return status.obstacle->label;
  return std::nullopt;
}

std::vector<std::string> FramePipeline::cylinder_columns() {
  return {"frame", "time", "label", "count", "center_n", "center_e", "radius", "top", "bottom", "avoided"};
}

void FramePipeline::cylinder_rows(CsvTable& table, double time) const {
  const std::optional<int> avoided_label = this->avoided_label();
  for (const Cylinder& c : cylinders_) {
    const bool avoided = avoided_label && c.label == *avoided_label;
    table.row({std::to_string(frame()), number(time), std::to_string(c.label), std::to_string(c.count), number(c.centre.x()),
               number(c.centre.y()), number(c.radius), number(-c.top), c.floor ? number(-*c.floor) : "", avoided ? "1" : "0"});
  }
}

std::vector<std::string> FramePipeline::decision_columns() {
  return {"frame", "time", "mode", "command_course", "command_altitude", "command_airspeed", "target_waypoint",
          "obstacle_label", "obstacle_n", "obstacle_e", "obstacle_radius", "direction", "orbit_radius", "cannot_avoid"};
}

// Angles in degrees; the obstacle columns are empty while following the path.
void FramePipeline::decision_row(CsvTable& table, double time) const {
  if (!manager_ || !command_) return;
  const AvoidanceStatus& s = manager_->status();
  const VehicleCommand& c = *command_;
  const bool obstacle = s.avoiding && s.obstacle;
  table.row({std::to_string(frame()), number(time), s.avoiding ? "avoiding" : "following", number(c.course * kDeg),
             number(c.altitude), number(c.airspeed), std::to_string(manager_->follower().target_index()),
             obstacle ? std::to_string(s.obstacle->label) : "", obstacle ? number(s.obstacle->centre.x()) : "",
             obstacle ? number(s.obstacle->centre.y()) : "", obstacle ? number(s.obstacle->radius) : "",
             s.avoiding ? std::to_string(s.direction) : "", s.avoiding ? number(s.orbit_radius) : "",
             s.cannot_avoid ? "1" : "0"});
}

cv::Mat FramePipeline::overlay(const cv::Mat& image, double time) const {
  std::vector<int> located_ids;
  for (const MapPoint& p : points_) located_ids.push_back(p.id);
  const bool avoiding = manager_ && manager_->status().avoiding;
  OverlayContent content;
  content.tracks = &tracker_.tracks();
  content.located_ids = &located_ids;
  if (avoiding) content.cylinder = manager_->status().obstacle;
  char caption[160];
  std::snprintf(caption, sizeof caption, "t %.2f s  %s  tracks %zu  map %zu", time, avoiding ? "AVOIDING" : "following",
                tracker_.tracks().size(), points_.size());
  content.caption = caption;
  return draw_overlay(image, content, setup_.camera, reported_, setup_.gimbal);
}

}  // namespace sightline::sim::detail
