// The closed loop (see flight.hpp): one class holds the loop's state; each frame is a short
// sequence of stages, timed one by one; the truth is used only by the scorer at the end of each
// frame.
#include "sightline/sim/flight.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <system_error>

#include "json_text.hpp"
#include "recording.hpp"
#include "run_files.hpp"
#include "run_writer.hpp"
#include "scoring.hpp"
#include "sightline/geometry.hpp"
#include "sightline/guidance.hpp"
#include "sightline/pipeline.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/stopwatch.hpp"
#include "thread_scope.hpp"

namespace sightline::sim {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The stages of summary.json's stages_ms, in loop order.
enum Stage { kRender, kHarris, kSelect, kTrack, kLocate, kCluster, kGuidance, kStageCount };
constexpr const char* kStageNames[kStageCount] = {"render", "harris",  "select",  "track",
                                                  "locate", "cluster", "guidance"};

class Flight {
 public:
  Flight(const Scenario& scenario, const FlightOptions& options);
  FlightSummary run();

 private:
  bool step(int frame);
  Pose reported_pose(const Pose& truth);
  VehicleState reported_state(const VehicleState& truth) const;
  void score(const FrameResult& result, const Pose& truth, const detail::RunEvent& event);
  void record_trajectory(int frame, const VehicleState& truth, const VehicleCommand& command,
                         const detail::Scorer::Clearance& clearance);

  const Scenario& scenario_;
  const FlightOptions& options_;
  Backend backend_;
  Terrain terrain_;
  Renderer renderer_;
  FramePipeline pipeline_;
  VehicleModel model_;
  std::mt19937_64 telemetry_rng_;
  VehicleState state_;
  Pose reported_ = {};
  VehicleState reported_state_ = {};
  detail::Scorer scorer_;
  detail::RunWriter writer_;
  std::unique_ptr<detail::FlightRecorder> recorder_;
  detail::CsvTable trajectory_;
  double render_ms_ = 0;
  StageTimes pipeline_ms_;
  RenderedFrame rendered_;
};

PipelineConfig pipeline_config(const Scenario& s, Backend backend) {
  PipelineConfig p;
  p.camera = s.camera.camera;
  p.gimbal = s.camera.gimbal;
  p.spec = s.pipeline;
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
      pipeline_(pipeline_config(s, backend_), &terrain_),
      model_(s.vehicle.model),
      telemetry_rng_(s.seed ^ 0x7e1e3e7a9ULL),
      scorer_(s, terrain_),
      writer_({o.out_dir, o.video, cv::Size(s.camera.camera.width, s.camera.camera.height),
               s.camera.frame_rate, o.progress}),
      trajectory_({"frame",
                   "time",
                   "north",
                   "east",
                   "altitude",
                   "course",
                   "heading",
                   "roll",
                   "pitch",
                   "airspeed",
                   "ground_speed",
                   "reported_north",
                   "reported_east",
                   "reported_altitude",
                   "reported_yaw",
                   "reported_pitch",
                   "reported_roll",
                   "command_course",
                   "command_altitude",
                   "command_airspeed",
                   "mode",
                   "clearance",
                   "ground_altitude",
                   "terrain_clearance"}) {
  VehicleCommand hold{s.vehicle.start.course, s.vehicle.start.altitude, s.vehicle.airspeed};
  state_ = model_.derive(s.vehicle.start, hold);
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

// The truth enters here and only here: each new track's true 3D point, each localisation's error,
// the avoidance events and the avoided cylinder against the true points of its features.
void Flight::score(const FrameResult& r, const Pose& truth, const detail::RunEvent& event) {
  scorer_.count_lost(r.lost);
  for (const StartedTrack& t : r.started) scorer_.add_truth(t.id, renderer_.trace(truth, t.pixel));
  scorer_.count_localizer(r.map.counts);
  for (const LocatedFeature& f : r.map.located) scorer_.located(f, r.frame, truth.position);
  const AvoidanceStatus& status = *r.avoidance;
  if (event.changed && status.avoiding) scorer_.avoidance_began(r.time, status);
  if (event.changed && !status.avoiding) scorer_.avoidance_ended(r.time);
  if (status.avoiding && status.obstacle)
    scorer_.avoided_cylinder(*status.obstacle, r.map.points, r.map.labels, status.orbit_radius,
                             status.direction_changes);
}

void Flight::record_trajectory(int frame, const VehicleState& s, const VehicleCommand& c,
                               const detail::Scorer::Clearance& clearance) {
  using detail::number;
  const auto cell = [](double v) { return std::isfinite(v) ? number(v) : std::string(); };
  trajectory_.row({std::to_string(frame),
                   number(frame / scenario_.camera.frame_rate),
                   number(s.north),
                   number(s.east),
                   number(s.altitude),
                   number(s.course * kDeg),
                   number(s.heading * kDeg),
                   number(s.roll * kDeg),
                   number(s.pitch * kDeg),
                   number(s.airspeed),
                   number(s.ground_speed),
                   number(reported_.position.x()),
                   number(reported_.position.y()),
                   number(-reported_.position.z()),
                   number(reported_.yaw * kDeg),
                   number(reported_.pitch * kDeg),
                   number(reported_.roll * kDeg),
                   number(c.course * kDeg),
                   number(c.altitude),
                   number(c.airspeed),
                   pipeline_.manager().status().mode(),
                   cell(clearance.obstacle),
                   clearance.ground ? number(*clearance.ground) : "",
                   cell(clearance.slant)});
}

// One frame of the loop; returns false when the flight is over (final waypoint, collision).
bool Flight::step(int frame) {
  const double time = frame / scenario_.camera.frame_rate;
  const Pose truth = state_.pose();
  const Stopwatch render;
  renderer_.render(truth, static_cast<std::uint64_t>(frame), rendered_);
  render_ms_ += render.ms();

  reported_ = reported_pose(truth);
  reported_state_ = reported_state(state_);
  if (recorder_) recorder_->frame(time, rendered_.image, reported_, reported_state_);
  const FrameResult& result = pipeline_.process(rendered_.image, time, reported_, reported_state_);
  pipeline_ms_ += result.times;
  const detail::RunEvent event = writer_.frame(pipeline_, rendered_.image);
  score(result, truth, event);
  scorer_.terrain_guard(*result.avoidance, 1.0 / scenario_.camera.frame_rate);
  scorer_.view(state_, 1.0 / scenario_.camera.frame_rate);
  const VehicleCommand command = *result.command;
  record_trajectory(frame, state_, command, scorer_.clearance(state_, time));
  if (scorer_.collided() || pipeline_.manager().finished()) return false;
  state_ = model_.step(state_, command, 1.0 / scenario_.camera.frame_rate);
  return true;
}

FlightSummary Flight::run() {
  // A scenario built in code is bounded here as the reader bounds a file (kMaxFrames).
  const double frame_count = std::ceil(scenario_.duration * scenario_.camera.frame_rate);
  if (!(frame_count <= kMaxFrames))
    throw Error("Flight: duration " + std::to_string(scenario_.duration) + " s at " +
                std::to_string(scenario_.camera.frame_rate) + " frames/s is more than " +
                std::to_string(static_cast<long long>(kMaxFrames)) + " frames");
  const int max_frames = std::max(1, static_cast<int>(frame_count));
  const Stopwatch wall;
  int frames = 0;
  while (frames < max_frames) {
    const bool go_on = step(frames);
    ++frames;
    if (!go_on) break;
  }
  const double wall_s = wall.ms() / 1000;
  FlightSummary summary =
      scorer_.summary(frames, frames / scenario_.camera.frame_rate, pipeline_.manager().finished());
  summary.fps = wall_s > 0 ? frames / wall_s : 0;
  const StageTimes& t = pipeline_ms_;
  const double stage_ms[kStageCount] = {render_ms_, t.harris,  t.select,  t.track,
                                        t.locate,   t.cluster, t.guidance};
  for (int i = 0; i < kStageCount; ++i)
    summary.stages_ms.emplace_back(kStageNames[i], stage_ms[i] / frames);
  detail::JsonObject meta;
  meta.add_string("backend", backend_name(backend_));
  meta.add("threads", num_threads());
  meta.add_string("video", writer_.video_state());
  summary.json = detail::summary_json(summary, scenario_, meta, SIGHTLINE_VERSION);
  if (recorder_) recorder_->finish();
  writer_.finish({{"trajectory.csv", trajectory_.text()},
                  {"features.csv", scorer_.features_csv()},
                  {"obstacles.csv", scorer_.obstacles_csv()}},
                 summary.json);
  return summary;
}

}  // namespace

FlightSummary fly(const Scenario& scenario, const FlightOptions& options) {
  const bool existed = options.out_dir.empty() || std::filesystem::exists(options.out_dir);
  const bool record_existed =
      options.record_dir.empty() || std::filesystem::exists(options.record_dir);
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
