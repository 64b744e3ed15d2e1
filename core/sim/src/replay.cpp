// Replay (see replay.hpp): every input is read and checked first (the video's frame times against
// the telemetry log included, from one pass over the video that decodes nothing but the first
// frame), then the frames go through the same FramePipeline the live loop runs.
#include "sightline/sim/replay.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <system_error>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "json_text.hpp"
#include "overhead_map.hpp"
#include "recording.hpp"
#include "run_files.hpp"
#include "run_writer.hpp"
#include "sightline/pipeline.hpp"
#include "sightline/sim/scenario.hpp"
#include "sightline/stopwatch.hpp"
#include "telemetry.hpp"
#include "thread_scope.hpp"

namespace sightline::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / std::numbers::pi;

std::string seconds(double t) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", t);
  return buffer;
}

// An image sequence pattern ("frame_%04d.png") names no one file.
bool is_pattern(const fs::path& p) { return p.filename().string().find('%') != std::string::npos; }

cv::VideoCapture open_video(const fs::path& path) {
  std::error_code ec;
  if (!is_pattern(path) && !fs::exists(path, ec))
    throw Error("video " + path.string() + " does not exist");
  cv::VideoCapture capture;
  try {
    capture.open(path.string(), cv::CAP_ANY);
  } catch (const cv::Exception&) {
  }
  if (!capture.isOpened())
    throw Error(
        "video " + path.string() +
        " cannot be opened by OpenCV's VideoCapture (not a video or image sequence it decodes)");
  return capture;
}

cv::Mat to_gray(const cv::Mat& frame) {
  cv::Mat gray;
  if (frame.channels() == 3)
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4)
    cv::cvtColor(frame, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = frame;
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U, gray.depth() == CV_16U ? 1.0 / 257 : 1.0);
  return gray;
}

// The frame times (video seconds) and size, from one pass that decodes only the first frame. With a
// container frame rate and timestamps that agree with it to the container's rounding, the times are
// i / fps exactly (a constant-rate video); other timestamps are taken as they are.
struct VideoTimes {
  std::vector<double> times;
  cv::Size size;
};

VideoTimes scan_video(const fs::path& path, const std::optional<double>& fps) {
  cv::VideoCapture capture = open_video(path);
  VideoTimes v;
  std::vector<double> stamps;
  cv::Mat first;
  while (capture.grab()) {
    if (stamps.empty() && !capture.retrieve(first)) break;
    stamps.push_back(capture.get(cv::CAP_PROP_POS_MSEC) / 1000);
  }
  if (stamps.empty() || first.empty())
    throw Error("video " + path.string() + " has no frames OpenCV can decode");
  v.size = first.size();
  const std::size_t n = stamps.size();
  if (fps) {
    for (std::size_t i = 0; i < n; ++i) v.times.push_back(static_cast<double>(i) / *fps);
    return v;
  }
  if (is_pattern(path) || capture.getBackendName() == "CV_IMAGES")
    throw Error("video " + path.string() +
                " is an image sequence, which has no timestamps: give the frame rate (--fps)");
  const double rate = capture.get(cv::CAP_PROP_FPS);
  bool constant = rate > 0 && std::isfinite(rate);
  for (std::size_t i = 0; constant && i < n; ++i)
    constant = std::abs(stamps[i] - static_cast<double>(i) / rate) <= 1e-3;
  bool increasing = true;
  for (std::size_t i = 1; i < n; ++i) increasing = increasing && stamps[i] > stamps[i - 1];
  if (constant) {
    for (std::size_t i = 0; i < n; ++i) v.times.push_back(static_cast<double>(i) / rate);
  } else if (increasing) {
    v.times = stamps;
  } else {
    throw Error("video " + path.string() +
                " has no usable timestamps: give the frame rate (--fps)");
  }
  return v;
}

Scenario settings_of(const ReplayInputs& in) {
  std::error_code ec;
  if (in.settings.empty()) return parse_scenario("{}", "<built-in>", in.overrides);
  if (!fs::exists(in.settings, ec))
    throw Error("settings " + in.settings.string() + " does not exist");
  return load_scenario(in.settings, in.overrides);
}

// --terrain: a number (flat ground at that altitude), a mesh, or a scenario file's terrain.
void apply_terrain(const std::string& terrain, Scenario& s) {
  if (terrain.empty()) return;
  char* end = nullptr;
  const double altitude = std::strtod(terrain.c_str(), &end);
  if (end == terrain.c_str() + terrain.size() && std::isfinite(altitude)) {
    s.terrain = TerrainSpec{};
    s.terrain.altitude = altitude;
    return;
  }
  const fs::path path(terrain);
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw Error("terrain " + terrain +
                " does not exist (give an altitude, a .obj/.ply mesh or a scenario file)");
  const std::string ext = path.extension().string();
  if (ext == ".yaml" || ext == ".yml" || ext == ".json") {
    s.terrain = load_scenario(path).terrain;
  } else {
    s.terrain = TerrainSpec{};
    s.terrain.kind = TerrainSpec::Kind::Mesh;
    s.terrain.path = path;
  }
}

// Everything replay needs, read and checked before the first frame.
struct Prepared {
  Scenario settings;
  PipelineConfig setup;
  detail::Telemetry telemetry;
  VideoTimes video;
  bool guided = false;
};

Prepared prepare(const ReplayInputs& in, Backend backend) {
  if (in.fps && !(*in.fps > 0 && std::isfinite(*in.fps)))
    throw Error("fps must be positive, got " + seconds(*in.fps));
  if (!std::isfinite(in.time_offset)) throw Error("time offset must be finite");
  std::optional<detail::GeodeticOrigin> origin;
  if (in.origin) origin = detail::GeodeticOrigin{(*in.origin)[0], (*in.origin)[1], (*in.origin)[2]};
  Prepared p{settings_of(in), {}, detail::Telemetry::read(in.telemetry, origin), {}, false};
  apply_terrain(in.terrain, p.settings);
  PipelineConfig& setup = p.setup;
  setup.camera = detail::read_calibration(in.calibration);
  if (!in.mount.empty()) setup.gimbal = detail::read_mount(in.mount);
  setup.spec = p.settings.pipeline;
  setup.backend = backend;
  setup.vehicle = p.settings.vehicle.model;
  setup.airspeed = p.settings.vehicle.airspeed;
  if (!in.waypoints.empty()) {
    setup.waypoints = detail::read_waypoints(in.waypoints);
    if (!p.telemetry.has_navigation())
      throw Error(
          p.telemetry.source() +
          ": the avoidance decisions need the vehicle's course and speed: add course_deg (or "
          "course_rad) and ground_speed, or vn and ve columns (docs/telemetry.md)");
    p.guided = true;
  }
  p.video = scan_video(in.video, in.fps);
  if (p.video.size.width != setup.camera.width || p.video.size.height != setup.camera.height)
    throw Error("calibration " + in.calibration.string() + " is for " +
                std::to_string(setup.camera.width) + "x" + std::to_string(setup.camera.height) +
                " images, but the video's frames are " + std::to_string(p.video.size.width) + "x" +
                std::to_string(p.video.size.height));
  for (std::size_t i = 0; i < p.video.times.size(); ++i) {
    const double t = p.video.times[i] + in.time_offset;
    if (!(t >= p.telemetry.start() && t <= p.telemetry.end()))
      throw Error("frame " + std::to_string(i) + " at video time " + seconds(p.video.times[i]) +
                  " s (telemetry time " + seconds(t) + " s with the time offset " +
                  seconds(in.time_offset) + " s) is outside the telemetry log, " +
                  seconds(p.telemetry.start()) + " to " + seconds(p.telemetry.end()) + " s (" +
                  p.telemetry.source() + ")");
  }
  return p;
}

// A gimbal that moves (angles in the telemetry): the pose of a camera mounted with zero angles at
// the same offset that looks the same way from the same centre, so the pipeline's fixed mount
// holds.
Pose through_gimbal(const Pose& body, const Eigen::Vector2d& angles, const Gimbal& mount) {
  Gimbal g = mount;
  g.azimuth = angles.x();
  g.elevation = angles.y();
  const Eigen::Matrix3d r = body_to_ned(body) * gimbal_to_body(g);
  Pose p = body;
  detail::attitude_angles(Eigen::Quaterniond(r), p.yaw, p.pitch, p.roll);
  p.position = camera_centre(body, g) - r * mount.offset;
  return p;
}

class Replayer {
 public:
  Replayer(const ReplayInputs& in, const ReplayOptions& options, Prepared prepared);
  ReplayResult run();

 private:
  void frame(int index, const cv::Mat& image);
  std::string features_csv() const;

  const ReplayInputs& in_;
  const ReplayOptions& options_;
  Prepared p_;
  Gimbal mount_;
  Terrain terrain_;
  FramePipeline pipeline_;
  detail::RunWriter writer_;
  std::map<int, ReplayResult::Feature> latest_;
  ReplayResult result_;
  detail::CsvTable trajectory_csv_;
};

PipelineConfig fixed_mount(PipelineConfig setup, bool moving_gimbal) {
  if (moving_gimbal) setup.gimbal.azimuth = setup.gimbal.elevation = 0;
  return setup;
}

// The overlay video's rate: the video's own mean frame rate.
double frame_rate(const VideoTimes& video) {
  return video.times.size() > 1
             ? (video.times.size() - 1) / (video.times.back() - video.times.front())
             : 30.0;
}

Replayer::Replayer(const ReplayInputs& in, const ReplayOptions& options, Prepared prepared)
    : in_(in),
      options_(options),
      p_(std::move(prepared)),
      mount_(p_.setup.gimbal),
      terrain_(make_terrain(p_.settings)),
      pipeline_(fixed_mount(p_.setup, p_.telemetry.has_gimbal()), &terrain_),
      writer_({options.out_dir, options.video, p_.video.size, frame_rate(p_.video),
               options.progress, "path clear: would resume waypoint following"}),
      trajectory_csv_(
          {"frame", "time", "video_time", "north", "east", "altitude", "yaw", "pitch", "roll"}) {}

void Replayer::frame(int index, const cv::Mat& image) {
  using detail::number;
  const double video_time = p_.video.times[index];
  const double time = video_time + in_.time_offset;
  const detail::TelemetrySample sample = p_.telemetry.at(time);
  const Pose pose =
      sample.gimbal ? through_gimbal(sample.pose, *sample.gimbal, mount_) : sample.pose;
  VehicleState state;  // what the navigation filter reports: the body's position, course and speeds
  state.north = sample.pose.position.x();
  state.east = sample.pose.position.y();
  state.altitude = -sample.pose.position.z();
  state.heading = sample.pose.yaw;
  state.course = sample.course.value_or(sample.pose.yaw);
  state.ground_speed = sample.ground_speed;
  state.airspeed = sample.airspeed;
  const FrameResult& r = pipeline_.process(image, time, pose, state);

  for (const LocatedFeature& f : r.map.located)
    latest_[f.id] = {f.id, f.point, f.range, f.track_length, f.observations, index};
  for (const Cylinder& c : r.map.cylinders)
    result_.cylinders.push_back({index, time, c, r.avoided_label && c.label == *r.avoided_label});
  if (p_.guided) {
    const AvoidanceStatus& s = *r.avoidance;
    const VehicleCommand& c = *r.command;
    result_.decisions.push_back({index, time, s.avoiding, c.course, c.altitude, c.airspeed,
                                 static_cast<int>(pipeline_.manager().follower().target_index()),
                                 s.avoiding ? s.obstacle : std::nullopt,
                                 s.avoiding ? s.direction : 0, s.avoiding ? s.orbit_radius : 0.0,
                                 s.cannot_avoid});
  }
  result_.trajectory.push_back({time, video_time, pose});
  trajectory_csv_.row({std::to_string(index), number(time), number(video_time),
                       number(pose.position.x()), number(pose.position.y()),
                       number(-pose.position.z()), number(pose.yaw * kDeg),
                       number(pose.pitch * kDeg), number(pose.roll * kDeg)});
  writer_.frame(pipeline_, image);
}

ReplayResult Replayer::run() {
  const Stopwatch wall;
  cv::VideoCapture capture = open_video(in_.video);
  cv::Mat raw;
  const int frames = static_cast<int>(p_.video.times.size());
  for (int i = 0; i < frames; ++i) {
    if (!capture.read(raw) || raw.empty())
      throw Error("video " + in_.video.string() + ": frame " + std::to_string(i) +
                  " cannot be decoded");
    cv::Mat gray = to_gray(raw);
    if (gray.size() != p_.video.size)
      throw Error("video " + in_.video.string() + ": frame " + std::to_string(i) + " changes size");
    frame(i, gray);
  }
  for (const auto& [id, f] : latest_) result_.features.push_back(f);
  result_.frames = frames;
  result_.duration = p_.video.times.back() - p_.video.times.front();
  const double wall_s = wall.ms() / 1000;

  detail::JsonObject json;
  json.add("frames", frames);
  json.add("duration_s", result_.duration);
  json.add("fps", wall_s > 0 ? frames / wall_s : 0.0);
  json.add("localized", static_cast<int>(result_.features.size()));
  json.add("cylinders_last_frame", static_cast<int>(pipeline_.last().map.cylinders.size()));
  int avoidances = 0;
  for (std::size_t i = 0; i < result_.decisions.size(); ++i)
    avoidances += result_.decisions[i].avoiding && (i == 0 || !result_.decisions[i - 1].avoiding);
  json.add("avoidances", avoidances);
  detail::JsonObject inputs;
  inputs.add_string("video", in_.video.string());
  inputs.add_string("telemetry", in_.telemetry.string());
  inputs.add_string("calibration", in_.calibration.string());
  inputs.add_string("mount", in_.mount.string());
  inputs.add_string("waypoints", in_.waypoints.string());
  inputs.add_string("settings", in_.settings.empty() ? "<built-in>" : in_.settings.string());
  inputs.add("time_offset_s", in_.time_offset);
  json.add("inputs", std::string_view(inputs.str(2)));
  json.add_string("backend", backend_name(pipeline_.backend()));
  json.add_string("version", SIGHTLINE_VERSION);
  result_.json = json.str() + "\n";
  if (!options_.out_dir.empty())
    writer_.finish({{"features.csv", features_csv()},
                    {"trajectory.csv", trajectory_csv_.text()},
                    {"overhead.png", detail::overhead_map_png(result_, p_.setup.waypoints)}},
                   result_.json);
  return result_;
}

std::string Replayer::features_csv() const {
  using detail::number;
  detail::CsvTable features(
      {"id", "north", "east", "down", "range", "track_length", "observations", "frame"});
  for (const ReplayResult::Feature& f : result_.features)
    features.row({std::to_string(f.id), number(f.point.x()), number(f.point.y()),
                  number(f.point.z()), number(f.range), std::to_string(f.track_length),
                  std::to_string(f.observations), std::to_string(f.frame)});
  return features.text();
}

}  // namespace

ReplayResult replay(const ReplayInputs& inputs, const ReplayOptions& options) {
  if (options.threads < 0)
    throw Error("replay: threads must be >= 0, got " + std::to_string(options.threads));
  const Backend backend = resolve_backend(options.backend);
  Prepared prepared = prepare(inputs, backend);
  const bool existed = options.out_dir.empty() || fs::exists(options.out_dir);
  if (!options.out_dir.empty()) detail::check_output_folder(options.out_dir);
  try {
    const detail::ThreadScope threads(options.threads);
    Replayer replayer(inputs, options, std::move(prepared));
    return replayer.run();
  } catch (...) {
    std::error_code ignored;
    if (!existed) fs::remove(options.out_dir, ignored);
    throw;
  }
}

}  // namespace sightline::sim
