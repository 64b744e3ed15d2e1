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
#include "pipeline.hpp"
#include "recording.hpp"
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

class Flight {
 public:
  Flight(const Scenario& scenario, const FlightOptions& options);
  FlightSummary run();

 private:
  bool step(int frame);
  Pose reported_pose(const Pose& truth);
  VehicleState reported_state(const VehicleState& truth) const;
  void record_new_tracks(const Tracker& tracker, const Pose& truth);
  void record_trajectory(int frame, const VehicleState& truth, const VehicleCommand& command, double clearance);
  void write_outputs(const FlightSummary& summary) const;

  const Scenario& scenario_;
  const FlightOptions& options_;
  Backend backend_;
  Terrain terrain_;
  Renderer renderer_;
  detail::FramePipeline pipeline_;
  VehicleModel model_;
  std::mt19937_64 telemetry_rng_;
  VehicleState state_;
  Pose reported_ = {};
  VehicleState reported_state_ = {};
  detail::Scorer scorer_;
  std::unique_ptr<detail::OverlayVideo> video_;
  std::unique_ptr<detail::FlightRecorder> recorder_;
  detail::CsvTable trajectory_, cylinders_csv_, decisions_csv_;
  double stage_ms_[kStageCount] = {};
  bool was_avoiding_ = false;
  RenderedFrame rendered_;
};

detail::PipelineSetup pipeline_setup(const Scenario& s, Backend backend) {
  detail::PipelineSetup p;
  p.camera = s.camera.camera;
  p.gimbal = s.camera.gimbal;
  p.pipeline = s.pipeline;
  p.backend = backend;
  p.waypoints = s.waypoints;
  p.vehicle = s.vehicle.model;
  p.airspeed = s.vehicle.airspeed;
  return p;
}

Flight::Flight(const Scenario& s, const FlightOptions& o)
    : scenario_(s),
      options_(o),
      backend_(resolve_backend(o.backend)),
      terrain_(make_terrain(s)),
      renderer_(s),
      pipeline_(pipeline_setup(s, backend_), &terrain_),
      model_(s.vehicle.model),
      telemetry_rng_(s.seed ^ 0x7e1e3e7a9ULL),
      scorer_(s, terrain_),
      trajectory_({"frame", "time", "north", "east", "altitude", "course", "heading", "roll", "pitch", "airspeed",
                   "ground_speed", "reported_north", "reported_east", "reported_altitude", "reported_yaw",
                   "reported_pitch", "reported_roll", "command_course", "command_altitude", "command_airspeed",
                   "mode", "clearance"}),
      cylinders_csv_(detail::FramePipeline::cylinder_columns()),
      decisions_csv_(detail::FramePipeline::decision_columns()) {
  VehicleCommand hold{s.vehicle.start.course, s.vehicle.start.altitude, s.vehicle.airspeed};
  state_ = model_.derive(s.vehicle.start, hold);
  if (!o.out_dir.empty() && o.video)
    video_ = std::make_unique<detail::OverlayVideo>(o.out_dir / "overlay.mp4", cv::Size(s.camera.camera.width, s.camera.camera.height),
                                                    s.camera.frame_rate);
  if (!o.record_dir.empty()) recorder_ = std::make_unique<detail::FlightRecorder>(o.record_dir, s);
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

void Flight::record_new_tracks(const Tracker& tracker, const Pose& truth) {
  for (const Track& t : tracker.tracks())
    if (t.first_frame == tracker.frame_index() && t.history.size() == 1) scorer_.add_truth(t.id, renderer_.trace(truth, t.history.front()));
}

void Flight::record_trajectory(int frame, const VehicleState& s, const VehicleCommand& c, double clearance) {
  using detail::number;
  trajectory_.row({std::to_string(frame), number(frame / scenario_.camera.frame_rate), number(s.north), number(s.east),
                   number(s.altitude), number(s.course * kDeg), number(s.heading * kDeg), number(s.roll * kDeg),
                   number(s.pitch * kDeg), number(s.airspeed), number(s.ground_speed), number(reported_.position.x()),
                   number(reported_.position.y()), number(-reported_.position.z()), number(reported_.yaw * kDeg),
                   number(reported_.pitch * kDeg), number(reported_.roll * kDeg), number(c.course * kDeg),
                   number(c.altitude), number(c.airspeed), pipeline_.manager().status().avoiding ? "avoiding" : "following",
                   std::isfinite(clearance) ? number(clearance) : ""});
}

// One frame of the loop; returns false when the flight is over (final waypoint, collision).
bool Flight::step(int frame) {
  const double time = frame / scenario_.camera.frame_rate;
  const Pose truth = state_.pose();
  Clock::time_point start = Clock::now();
  renderer_.render(truth, static_cast<std::uint64_t>(frame), rendered_);
  stage_ms_[kRender] += ms_since(start);

  reported_ = reported_pose(truth);
  reported_state_ = reported_state(state_);
  if (recorder_) recorder_->frame(time, rendered_.image, reported_, reported_state_);
  pipeline_.process(rendered_.image, time, reported_, reported_state_, [&](const Tracker& tracker) {
    scorer_.count_lost(tracker.lost());
    record_new_tracks(tracker, truth);
  });
  const FeatureLocalizer& localizer = pipeline_.localizer();
  scorer_.count_localizer(localizer.counts());
  for (const LocatedFeature& f : localizer.located()) scorer_.located(f, frame, truth.position);
  const VehicleCommand command = *pipeline_.command();

  const AvoidanceStatus& status = pipeline_.manager().status();
  const bool event = status.avoiding != was_avoiding_;
  if (event && status.avoiding) scorer_.avoidance_began(time, status);
  if (event && !status.avoiding) scorer_.avoidance_ended(time);
  was_avoiding_ = status.avoiding;
  if (status.avoiding && status.obstacle)
    scorer_.avoided_cylinder(*status.obstacle, pipeline_.points(), pipeline_.labels(), status.orbit_radius);
  pipeline_.cylinder_rows(cylinders_csv_, time);
  pipeline_.decision_row(decisions_csv_, time);
  const double clearance = scorer_.clearance(state_);
  record_trajectory(frame, state_, command, clearance);

  if (video_ && video_->available()) video_->write(pipeline_.overlay(rendered_.image, time));
  if (options_.progress) {
    FlightProgress p;
    p.frame = frame;
    p.time = time;
    p.avoiding = status.avoiding;
    p.event = event;
    p.message = status.avoiding ? status.message : frame > 0 && event ? "path clear: resumed waypoint following" : "following the waypoint path";
    options_.progress(p);
  }
  if (scorer_.collided() || pipeline_.manager().finished()) return false;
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
  FlightSummary summary = scorer_.summary(frames, frames / scenario_.camera.frame_rate, pipeline_.manager().finished());
  summary.fps = wall_s > 0 ? frames / wall_s : 0;
  const detail::StageTimes& t = pipeline_.times();
  stage_ms_[kHarris] = t.harris;
  stage_ms_[kSelect] = t.select;
  stage_ms_[kTrack] = t.track;
  stage_ms_[kLocate] = t.locate;
  stage_ms_[kCluster] = t.cluster;
  stage_ms_[kGuidance] = t.guidance;
  for (int i = 0; i < kStageCount; ++i) summary.stages_ms.emplace_back(kStageNames[i], stage_ms_[i] / frames);
  detail::JsonObject meta;
  meta.add_string("backend", backend_name(backend_));
  meta.add("threads", num_threads());
  meta.add_string("video", !video_ ? "off" : video_->available() ? "overlay.mp4" : video_->reason());
  summary.json = detail::summary_json(summary, scenario_, meta, SIGHTLINE_VERSION);
  if (recorder_) recorder_->finish();
  if (!options_.out_dir.empty()) write_outputs(summary);
  return summary;
}

void Flight::write_outputs(const FlightSummary& summary) const {
  const std::filesystem::path& dir = options_.out_dir;
  write_file_atomically(dir / "trajectory.csv", trajectory_.text());
  write_file_atomically(dir / "cylinders.csv", cylinders_csv_.text());
  write_file_atomically(dir / "decisions.csv", decisions_csv_.text());
  write_file_atomically(dir / "features.csv", scorer_.features_csv());
  write_file_atomically(dir / "obstacles.csv", scorer_.obstacles_csv());
  if (video_) video_->finish();
  write_file_atomically(dir / "summary.json", summary.json);  // last: its presence marks a complete run
}

}  // namespace

FlightSummary fly(const Scenario& scenario, const FlightOptions& options) {
  const bool existed = options.out_dir.empty() || std::filesystem::exists(options.out_dir);
  const bool record_existed = options.record_dir.empty() || std::filesystem::exists(options.record_dir);
  if (!options.out_dir.empty()) detail::check_output_folder(options.out_dir);
  if (!options.record_dir.empty()) detail::check_output_folder(options.record_dir);
  try {
    const detail::ThreadScope threads(options.threads);
    Flight flight(scenario, options);
    return flight.run();
  } catch (...) {
    // A failed run leaves nothing: the files are written only at its end, the video's temporary
    // file is removed by its owner, and a folder this run made goes too (if still empty).
    std::error_code ignored;
    if (!existed) std::filesystem::remove(options.out_dir, ignored);
    if (!record_existed) std::filesystem::remove(options.record_dir, ignored);
    throw;
  }
}

}  // namespace sightline::sim
