#include "replay_command.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "common.hpp"
#include "progress.hpp"
#include "sightline/sim/replay.hpp"

namespace sightline::cli {
namespace {

namespace fs = std::filesystem;

fs::path default_replay_folder(const std::string& video) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string base = "replay-" + fs::path(video).stem().string() + "-" + stamp;
  fs::path dir = fs::path("runs") / base;
  for (int i = 2; fs::exists(dir); ++i) dir = fs::path("runs") / (base + "-" + std::to_string(i));
  return dir;
}

}  // namespace

void ReplayCommand::add_options(CLI::App& app) {
  app.add_option("video", video_,
                 "the camera's video: a file or an image sequence (frame_%04d.png) OpenCV reads")
      ->required();
  app.add_option("telemetry", telemetry_,
                 "telemetry: the native CSV (docs/telemetry.md) or a folder of PX4 ulog2csv files")
      ->required();
  app.add_option("--calibration", calibration_,
                 "camera calibration as OpenCV writes it (camera_matrix, distortion_coefficients, "
                 "image_width, image_height)")
      ->required();
  app.add_option("--mount", mount_,
                 "the camera's mounting: YAML with azimuth_deg, elevation_deg, offset_m (default: "
                 "along the body's x axis)");
  app.add_option("--terrain", terrain_,
                 "known ground: an altitude (flat), a .obj/.ply mesh, or a scenario file's terrain "
                 "(default: flat at 0)");
  app.add_option("--waypoints", waypoints_,
                 "waypoints CSV (north,east,altitude): adds the avoidance decision at each frame");
  app.add_option(
      "--settings", settings_,
      "a scenario file whose pipeline and vehicle parameters to use (default: built-in)");
  app.add_option("--set", set_, "override a settings field: key.path=value (repeatable)");
  app.add_option("--out", out_, "output folder (default: runs/replay-<video>-<time>/)");
  app.add_option("--fps", fps_,
                 "frame rate: frame i is at i / fps seconds (default: the container's timestamps)");
  app.add_option("--time-offset", time_offset_,
                 "seconds added to the video's time to get the telemetry's time")
      ->capture_default_str();
  app.add_option("--origin", origin_,
                 "latitude, longitude (degrees) and altitude (m) of the NED origin for "
                 "lat_deg/lon_deg/alt_m "
                 "telemetry (default: its first row)")
      ->expected(3)
      ->delimiter(',');
  app.add_option("--backend", backend_, "kernel backend: auto, scalar, simd or opencl")
      ->capture_default_str();
  app.add_option("--threads", threads_, "threads for the CPU backends (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_flag("--no-video", no_video_, "do not write the overlay video");
  app.add_flag("--quiet", quiet_, "no progress lines");
}

int ReplayCommand::run() {
  sim::ReplayInputs in;
  in.video = video_;
  in.telemetry = telemetry_;
  in.calibration = calibration_;
  in.mount = mount_;
  in.terrain = terrain_;
  in.waypoints = waypoints_;
  in.settings = settings_;
  in.overrides = set_;
  in.fps = fps_;
  in.time_offset = time_offset_;
  if (!origin_.empty()) in.origin = std::array<double, 3>{origin_[0], origin_[1], origin_[2]};
  const Backend backend = resolve_backend(parse_backend(backend_));
  const fs::path out = out_.empty() ? default_replay_folder(video_) : fs::path(out_);
  if (!quiet_) {
    std::printf("Sightline replay: %s with %s\n", video_.c_str(), telemetry_.c_str());
    set_num_threads(threads_);
    std::printf("%s", environment_report().c_str());
    std::printf("  running     %s\n\n", std::string(backend_name(backend)).c_str());
    std::fflush(stdout);
  }
  Progress progress(quiet_);
  sim::ReplayOptions options;
  options.backend = backend;
  options.threads = threads_;
  options.out_dir = out;
  options.video = !no_video_;
  options.progress = [&](const sim::FlightProgress& p) { progress(p); };
  const sim::ReplayResult r = sim::replay(in, options);
  progress.finish();
  int avoidances = 0;
  for (std::size_t i = 0; i < r.decisions.size(); ++i)
    avoidances += r.decisions[i].avoiding && (i == 0 || !r.decisions[i - 1].avoiding);
  std::printf(
      "\nReplayed %d frames (%.1f s): %zu features localised, %zu cylinders in the last frame",
      r.frames, r.duration, r.features.size(),
      r.cylinders.empty() ? std::size_t{0}
                          : static_cast<std::size_t>(std::count_if(
                                r.cylinders.begin(), r.cylinders.end(), [&](const auto& c) {
                                  return c.frame == r.cylinders.back().frame;
                                })));
  if (!waypoints_.empty())
    std::printf(", %d avoidance%s commanded", avoidances, avoidances == 1 ? "" : "s");
  std::printf(
      ".\nResults in %s/ (summary.json, features.csv, cylinders.csv%s, trajectory.csv, "
      "overhead.png%s)\n",
      out.string().c_str(), waypoints_.empty() ? "" : ", decisions.csv",
      no_video_ ? "" : ", overlay.mp4");
  return 0;
}

}  // namespace sightline::cli
