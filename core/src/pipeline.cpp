// FramePipeline and Mapper (see pipeline.hpp): the stages in loop order, each timed.
#include "sightline/pipeline.hpp"

#include <cmath>
#include <string>

#include "sightline/stopwatch.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

// Every field, not only those the AvoidanceManager checks (guidance_common.hpp's finite_state):
// the orbit law reads the ground speed too, and a refused frame must be refused before any stage.
bool finite_state(const VehicleState& s) {
  for (const double v : {s.north, s.east, s.altitude, s.course, s.heading, s.airspeed,
                         s.ground_speed, s.roll, s.pitch})
    if (!std::isfinite(v)) return false;
  return true;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw Error("FramePipeline: " + message);
}

TrackerOptions tracker_options(const PipelineConfig& c) {
  TrackerOptions o = c.spec.tracker;
  o.tracking.backend = c.backend;
  return o;
}

PipelineConfig resolved(PipelineConfig config) {
  config.backend = resolve_backend(config.backend);
  return config;
}

}  // namespace

StageTimes& StageTimes::operator+=(const StageTimes& o) noexcept {
  harris += o.harris;
  select += o.select;
  track += o.track;
  locate += o.locate;
  cluster += o.cluster;
  guidance += o.guidance;
  return *this;
}

Mapper::Mapper(const Camera& camera, const Gimbal& gimbal, const PipelineSpec& spec,
               const Terrain* floors)
    : localizer_(camera, gimbal, spec.localization),
      cluster_threshold_(spec.cluster_threshold),
      linkage_(spec.linkage),
      min_cluster_size_(spec.min_cluster_size),
      floors_(spec.terrain_floors ? floors : nullptr) {}

const MapUpdate& Mapper::update(int frame, double time, const Pose& pose,
                                std::span<const Track> tracks) {
  Stopwatch watch;
  localizer_.update(frame, time, pose, tracks);
  const double locate_ms = watch.lap();
  points_ = localizer_.map().points();
  positions_.clear();
  for (const MapPoint& p : points_) positions_.push_back(p.position);
  labels_ = cluster(positions_, cluster_threshold_, linkage_, min_cluster_size_);
  cylinders_ = bounding_cylinders(positions_, labels_, floors_);
  update_ = {localizer_.located(),
             localizer_.rejected(),
             localizer_.counts(),
             points_,
             labels_,
             cylinders_,
             locate_ms,
             watch.ms()};
  return update_;
}

FramePipeline::FramePipeline(const PipelineConfig& config, const Terrain* terrain)
    : config_(resolved(config)),
      tracker_(tracker_options(config_)),
      mapper_(config_.camera, config_.gimbal, config_.spec, terrain) {
  if (!config_.waypoints.empty())
    manager_.emplace(config_.waypoints, VehicleModel(config_.vehicle), config_.spec.avoidance,
                     terrain);
}

const AvoidanceManager& FramePipeline::manager() const {
  require(manager_.has_value(), "manager: the pipeline has no waypoints, so no avoidance manager");
  return *manager_;
}

const FrameResult& FramePipeline::process(const cv::Mat& image, double time, const Pose& reported,
                                          const VehicleState& state) {
  // Every input is checked before any stage changes its state, so a refused frame leaves the
  // pipeline as it was.
  const Camera& camera = config_.camera;
  require(image.cols == camera.width && image.rows == camera.height,
          "process: the frame is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
              ", the camera's images " + std::to_string(camera.width) + "x" +
              std::to_string(camera.height));
  try {
    reported.validate();  // names the field ("Pose: yaw must be finite, got nan")
  } catch (const Error& e) {
    throw Error(std::string("FramePipeline: process: ") + e.what());
  }
  require(std::isfinite(time), "process: time is not finite");
  require(result_.frame < 0 || time >= result_.time, "process: time " + std::to_string(time) +
                                                         " s is before the last frame's " +
                                                         std::to_string(result_.time) + " s");
  require(!manager_ || finite_state(state),
          "process: the vehicle state has a NaN or infinite value");

  std::optional<cv::Matx33d> homography;
  if (tracker_.frame_index() >= 0)
    homography = rotation_homography(config_.camera, reported_, reported, config_.gimbal);
  tracker_.update(image, homography);
  reported_ = reported;
  StageTimes times;
  times.harris = tracker_.timings().harris_ms;
  times.select = tracker_.timings().select_ms;
  times.track = tracker_.timings().track_ms;
  const int frame = tracker_.frame_index();
  started_.clear();
  for (const Track& t : tracker_.tracks())
    if (t.first_frame == frame && t.history.size() == 1)
      started_.push_back({t.id, t.history.front()});

  const MapUpdate& map = mapper_.update(frame, time, reported_, tracker_.tracks());
  tracker_.drop(map.rejected);
  times.locate = map.locate_ms;
  times.cluster = map.cluster_ms;

  result_.frame = frame;
  result_.time = time;
  result_.command.reset();
  result_.avoidance = nullptr;
  result_.avoided_label.reset();
  if (manager_) {
    const Stopwatch guidance;
    result_.command = manager_->update(state, map.cylinders, config_.airspeed);
    times.guidance = guidance.ms();
    const AvoidanceStatus& status = manager_->status();
    result_.avoidance = &status;
    if (status.avoiding && status.obstacle) result_.avoided_label = status.obstacle->label;
  }
  result_.tracks = tracker_.tracks();
  result_.lost = tracker_.lost();
  result_.started = started_;
  result_.map = map;
  result_.times = times;
  return result_;
}

}  // namespace sightline
