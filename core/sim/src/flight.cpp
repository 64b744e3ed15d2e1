// The closed loop (see flight.hpp): one class holds the loop's state; each frame is a short sequence
// of stages, timed one by one; the truth is used only by the scorer at the end of each frame.
#include "sightline/sim/flight.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <system_error>

#include "outputs.hpp"
#include "scoring.hpp"
#include "sightline/geometry.hpp"
#include "sightline/guidance.hpp"
#include "sightline/io.hpp"
#include "sightline/localization.hpp"
#include "sightline/mapping.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/tracking.hpp"

namespace sightline::sim {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = 180.0 / std::numbers::pi;

double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

// The stages of summary.json's stages_ms, in loop order.
enum Stage { kRender, kHarris, kSelect, kTrack, kLocate, kCluster, kGuidance, kStageCount };
constexpr const char* kStageNames[kStageCount] = {"render", "harris", "select", "track", "locate", "cluster", "guidance"};

// Restores the library's thread count when the flight ends.
struct ThreadScope {
  int previous;
  explicit ThreadScope(int threads) : previous(num_threads()) { set_num_threads(threads); }
  ~ThreadScope() { set_num_threads(previous); }
};

// Fails before the flight when the folder cannot be made or written (nothing is left behind).
void check_output_folder(const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw Error("output folder " + dir.string() + " cannot be created: " + error.message());
  const std::filesystem::path probe = dir / ".sightline-write-check";
  try {
    write_file_atomically(probe, std::string_view("ok"));
  } catch (const Error&) {
    throw Error("output folder " + dir.string() + " is not writable");
  }
  std::filesystem::remove(probe, error);
}

class Flight {
 public:
  Flight(const Scenario& scenario, const FlightOptions& options);
  FlightSummary run();

 private:
  bool step(int frame);
  Pose reported_pose(const Pose& truth);
  VehicleState reported_state(const VehicleState& truth) const;
  void record_new_tracks(const Pose& truth);
  void record_trajectory(int frame, const VehicleState& truth, const VehicleCommand& command, double clearance);
  void write_outputs(const FlightSummary& summary) const;

  const Scenario& scenario_;
  const FlightOptions& options_;
  Backend backend_;
  Terrain terrain_;
  Renderer renderer_;
  Tracker tracker_;
  FeatureLocalizer localizer_;
  VehicleModel model_;
  AvoidanceManager manager_;
  std::mt19937_64 telemetry_rng_;
  VehicleState state_;
  Pose reported_ = {}, previous_reported_ = {};
  VehicleState reported_state_ = {};
  detail::Scorer scorer_;
  std::unique_ptr<detail::OverlayVideo> video_;
  detail::CsvTable trajectory_, cylinders_csv_;
  double stage_ms_[kStageCount] = {};
  bool was_avoiding_ = false;
  RenderedFrame rendered_;
};

TrackerOptions tracker_options(const Scenario& s, Backend backend) {
  TrackerOptions o = s.pipeline.tracker;
  o.tracking.backend = backend;
  return o;
}

Flight::Flight(const Scenario& s, const FlightOptions& o)
    : scenario_(s),
      options_(o),
      backend_(resolve_backend(o.backend)),
      terrain_(make_terrain(s)),
      renderer_(s),
      tracker_(tracker_options(s, backend_)),
      localizer_(s.camera.camera, s.camera.gimbal, s.pipeline.localization),
      model_(s.vehicle.model),
      manager_(s.waypoints, model_, s.pipeline.avoidance),
      telemetry_rng_(s.seed ^ 0x7e1e3e7a9ULL),
      scorer_(s, terrain_),
      trajectory_({"frame", "time", "north", "east", "altitude", "course", "heading", "roll", "pitch", "airspeed",
                   "ground_speed", "reported_north", "reported_east", "reported_altitude", "reported_yaw",
                   "reported_pitch", "reported_roll", "command_course", "command_altitude", "command_airspeed",
                   "mode", "clearance"}),
      cylinders_csv_({"frame", "time", "label", "count", "center_n", "center_e", "radius", "top", "bottom", "avoided"}) {
  VehicleCommand hold{s.vehicle.start.course, s.vehicle.start.altitude, s.vehicle.airspeed};
  state_ = model_.derive(s.vehicle.start, hold);
  if (!o.out_dir.empty() && o.video)
    video_ = std::make_unique<detail::OverlayVideo>(o.out_dir / "overlay.mp4", cv::Size(s.camera.camera.width, s.camera.camera.height),
                                                    s.camera.frame_rate);
}

Pose Flight::reported_pose(const Pose& truth) {
  const TelemetryNoise& n = scenario_.telemetry;
  Pose p = truth;
  if (n.position_sigma > 0) {
    std::normal_distribution<double> d(0.0, n.position_sigma);
    for (int i = 0; i < 3; ++i) p.position[i] += d(telemetry_rng_);
  }
  if (n.attitude_sigma > 0) {
    std::normal_distribution<double> d(0.0, n.attitude_sigma);
    p.yaw = wrap_angle(p.yaw + d(telemetry_rng_));
    p.pitch += d(telemetry_rng_);
    p.roll += d(telemetry_rng_);
  }
  return p;
}

// Guidance is told the same (noisy) position the pipeline is; course and speeds come from the
// navigation filter of a real vehicle and are taken as given.
VehicleState Flight::reported_state(const VehicleState& truth) const {
  VehicleState s = truth;
  s.north = reported_.position.x();
  s.east = reported_.position.y();
  s.altitude = -reported_.position.z();
  return s;
}

void Flight::record_new_tracks(const Pose& truth) {
  for (const Track& t : tracker_.tracks())
    if (t.first_frame == tracker_.frame_index() && t.history.size() == 1) scorer_.add_truth(t.id, renderer_.trace(truth, t.history.front()));
}

void Flight::record_trajectory(int frame, const VehicleState& s, const VehicleCommand& c, double clearance) {
  using detail::number;
  trajectory_.row({std::to_string(frame), number(frame / scenario_.camera.frame_rate), number(s.north), number(s.east),
                   number(s.altitude), number(s.course * kDeg), number(s.heading * kDeg), number(s.roll * kDeg),
                   number(s.pitch * kDeg), number(s.airspeed), number(s.ground_speed), number(reported_.position.x()),
                   number(reported_.position.y()), number(-reported_.position.z()), number(reported_.yaw * kDeg),
                   number(reported_.pitch * kDeg), number(reported_.roll * kDeg), number(c.course * kDeg),
                   number(c.altitude), number(c.airspeed), manager_.status().avoiding ? "avoiding" : "following",
                   std::isfinite(clearance) ? number(clearance) : ""});
}

// One frame of the loop; returns false when the flight is over (final waypoint, collision).
bool Flight::step(int frame) {
  const double time = frame / scenario_.camera.frame_rate;
  const Pose truth = state_.pose();
  Clock::time_point start = Clock::now();
  renderer_.render(truth, static_cast<std::uint64_t>(frame), rendered_);
  stage_ms_[kRender] += ms_since(start);

  previous_reported_ = reported_;
  reported_ = reported_pose(truth);
  reported_state_ = reported_state(state_);
  std::optional<cv::Matx33d> homography;
  if (frame > 0) homography = rotation_homography(scenario_.camera.camera, previous_reported_, reported_, scenario_.camera.gimbal);
  tracker_.update(rendered_.image, homography);
  stage_ms_[kHarris] += tracker_.timings().harris_ms;
  stage_ms_[kSelect] += tracker_.timings().select_ms;
  stage_ms_[kTrack] += tracker_.timings().track_ms;
  scorer_.count_lost(tracker_.lost());
  record_new_tracks(truth);

  start = Clock::now();
  localizer_.update(tracker_.frame_index(), time, reported_, tracker_.tracks());
  tracker_.drop(localizer_.rejected());
  stage_ms_[kLocate] += ms_since(start);
  scorer_.count_localizer(localizer_.counts());
  for (const LocatedFeature& f : localizer_.located()) scorer_.located(f, frame, truth.position);

  start = Clock::now();
  const std::vector<MapPoint> points = localizer_.map().points();
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(points.size());
  for (const MapPoint& p : points) positions.push_back(p.position);
  const PipelineSpec& pipe = scenario_.pipeline;
  const std::vector<int> labels = cluster(positions, pipe.cluster_threshold, pipe.linkage, pipe.min_cluster_size);
  const std::vector<Cylinder> cylinders = bounding_cylinders(positions, labels, pipe.terrain_floors ? &terrain_ : nullptr);
  stage_ms_[kCluster] += ms_since(start);

  start = Clock::now();
  const VehicleCommand command = manager_.update(reported_state_, cylinders, scenario_.vehicle.airspeed);
  stage_ms_[kGuidance] += ms_since(start);

  const AvoidanceStatus& status = manager_.status();
  const bool event = status.avoiding != was_avoiding_;
  if (event && status.avoiding) scorer_.avoidance_began(time, status);
  if (event && !status.avoiding) scorer_.avoidance_ended(time);
  was_avoiding_ = status.avoiding;
  std::optional<int> avoided_label;
  if (status.avoiding && status.obstacle) {
    avoided_label = status.obstacle->label;
    scorer_.avoided_cylinder(*status.obstacle, points, labels, status.orbit_radius);
  }
  for (const Cylinder& c : cylinders) {
    using detail::number;
    const bool avoided = avoided_label && c.label == *avoided_label;
    cylinders_csv_.row({std::to_string(frame), number(time), std::to_string(c.label), std::to_string(c.count),
                        number(c.centre.x()), number(c.centre.y()), number(c.radius), number(-c.top),
                        c.floor ? number(-*c.floor) : "", avoided ? "1" : "0"});
  }
  const double clearance = scorer_.clearance(state_);
  record_trajectory(frame, state_, command, clearance);

  if (video_ && video_->available()) {
    std::vector<int> located_ids;
    for (const MapPoint& p : points) located_ids.push_back(p.id);
    detail::OverlayContent content;
    content.tracks = &tracker_.tracks();
    content.located_ids = &located_ids;
    if (status.avoiding) content.cylinder = status.obstacle;
    char caption[160];
    std::snprintf(caption, sizeof caption, "t %.2f s  %s  tracks %zu  map %zu", time, status.avoiding ? "AVOIDING" : "following",
                  tracker_.tracks().size(), points.size());
    content.caption = caption;
    video_->write(detail::draw_overlay(rendered_.image, content, scenario_.camera.camera, reported_, scenario_.camera.gimbal));
  }
  if (options_.progress) {
    FlightProgress p;
    p.frame = frame;
    p.time = time;
    p.avoiding = status.avoiding;
    p.event = event;
    p.message = status.avoiding ? status.message : frame > 0 && event ? "path clear: resumed waypoint following" : "following the waypoint path";
    options_.progress(p);
  }
  if (scorer_.collided() || manager_.finished()) return false;
  state_ = model_.step(state_, command, 1.0 / scenario_.camera.frame_rate);
  return true;
}

FlightSummary Flight::run() {
  const int max_frames = std::max(1, static_cast<int>(std::ceil(scenario_.duration * scenario_.camera.frame_rate)));
  const Clock::time_point start = Clock::now();
  int frames = 0;
  while (frames < max_frames) {
    const bool go_on = step(frames);
    ++frames;
    if (!go_on) break;
  }
  const double wall_s = ms_since(start) / 1000;
  FlightSummary summary = scorer_.summary(frames, frames / scenario_.camera.frame_rate, manager_.finished());
  summary.fps = wall_s > 0 ? frames / wall_s : 0;
  for (int i = 0; i < kStageCount; ++i) summary.stages_ms.emplace_back(kStageNames[i], stage_ms_[i] / frames);
  detail::JsonObject meta;
  meta.add_string("backend", backend_name(backend_));
  meta.add("threads", num_threads());
  meta.add_string("video", !video_ ? "off" : video_->available() ? "overlay.mp4" : video_->reason());
  summary.json = detail::summary_json(summary, scenario_, meta, SIGHTLINE_VERSION);
  if (!options_.out_dir.empty()) write_outputs(summary);
  return summary;
}

void Flight::write_outputs(const FlightSummary& summary) const {
  const std::filesystem::path& dir = options_.out_dir;
  write_file_atomically(dir / "trajectory.csv", trajectory_.text());
  write_file_atomically(dir / "cylinders.csv", cylinders_csv_.text());
  write_file_atomically(dir / "features.csv", scorer_.features_csv());
  write_file_atomically(dir / "obstacles.csv", scorer_.obstacles_csv());
  if (video_) video_->finish();
  write_file_atomically(dir / "summary.json", summary.json);  // last: its presence marks a complete run
}

}  // namespace

FlightSummary fly(const Scenario& scenario, const FlightOptions& options) {
  const bool existed = options.out_dir.empty() || std::filesystem::exists(options.out_dir);
  if (!options.out_dir.empty()) check_output_folder(options.out_dir);
  try {
    const ThreadScope threads(options.threads);
    Flight flight(scenario, options);
    return flight.run();
  } catch (...) {
    // A failed run leaves nothing: the files are written only at its end, the video's temporary
    // file is removed by its owner, and a folder this run made goes too (if still empty).
    std::error_code ignored;
    if (!existed) std::filesystem::remove(options.out_dir, ignored);
    throw;
  }
}

}  // namespace sightline::sim
