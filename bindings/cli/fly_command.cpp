#include "fly_command.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include "common.hpp"
#include "progress.hpp"
#include "sightline/sim/flight.hpp"
#include "sightline/sim/scenario.hpp"

namespace sightline::cli {
namespace {

namespace fs = std::filesystem;

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// runs/<scenario>-<local time>/, with a counter when two runs start in the same second.
fs::path default_run_folder(const std::string& scenario_name) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  fs::path dir = fs::path("runs") / (scenario_name + "-" + stamp);
  for (int i = 2; fs::exists(dir); ++i)
    dir = fs::path("runs") / (scenario_name + "-" + stamp + "-" + std::to_string(i));
  return dir;
}

// Draws the figures with the Python package (matplotlib); says how to do it later when it cannot.
void draw_figures(const fs::path& out, bool quiet) {
  const PythonHandOff python = python_hand_off();
  const fs::path& package = python.package;
  const std::string later = "draw them later with: python3 -m sightline.figures " + out.string();
  if (package.empty()) {
    std::printf("figures: the sightline Python package was not found; %s\n", later.c_str());
    return;
  }
  const std::string command = "PYTHONPATH=" + shell_quoted(package.string()) + " " +
                              shell_quoted(python.executable) + " -m sightline.figures " +
                              shell_quoted(out.string()) + (quiet ? " > /dev/null" : "");
  const int status = std::system(command.c_str());
  if (status != 0)
    std::printf("figures: not drawn (is python3-matplotlib installed?); %s\n", later.c_str());
}

std::string paragraph(const sim::FlightSummary& s, const std::string& backend) {
  char buffer[1024];
  std::string text;
  std::string outcome = "no collision";
  if (s.collision) {
    std::snprintf(buffer, sizeof buffer, "COLLIDED with %s at t = %.1f s",
                  s.collision->terrain
                      ? "the terrain"
                      : ("obstacle " + std::to_string(s.collision->obstacle)).c_str(),
                  s.collision->time);
    outcome = buffer;
  }
  std::snprintf(
      buffer, sizeof buffer, "Flew %d frames (%.1f s simulated) at %.1f frames/s on %s: %s, %s; ",
      s.frames, s.duration, s.fps, backend.c_str(), outcome.c_str(),
      s.reached_final_waypoint ? "reached the final waypoint" : "did NOT reach the final waypoint");
  text += buffer;
  if (std::isfinite(s.min_clearance))
    std::snprintf(buffer, sizeof buffer, "closest approach to an obstacle %.1f m", s.min_clearance);
  else
    std::snprintf(buffer, sizeof buffer, "never below an obstacle's top");
  text += buffer;
  if (std::isfinite(s.min_terrain_clearance))
    std::snprintf(buffer, sizeof buffer, ", lowest %.1f m above the terrain (%.1f m slant). ",
                  s.min_terrain_clearance, s.min_terrain_slant);
  else
    std::snprintf(buffer, sizeof buffer, ", no known terrain below. ");
  text += buffer;
  std::snprintf(buffer, sizeof buffer,
                "Localised %d features: %.1f%% outliers, median error %.2f m. ", s.localized,
                100 * s.outlier_fraction, s.median_error);
  text += buffer;
  for (const auto& a : s.avoidances) {
    std::snprintf(buffer, sizeof buffer, "Avoided an obstacle %s at %.1f m from t = %.1f s",
                  a.direction > 0 ? "clockwise" : "counter-clockwise", a.orbit_radius, a.began);
    text += buffer;
    if (a.resumed >= 0) {
      std::snprintf(buffer, sizeof buffer, ", resumed the path at t = %.1f s", a.resumed);
      text += buffer;
    }
    if (a.cylinder) {
      std::snprintf(
          buffer, sizeof buffer,
          ". Its cylinder: centre (%.1f, %.1f) radius %.1f m (truth of the same features: ",
          a.cylinder->center_n, a.cylinder->center_e, a.cylinder->radius);
      text += buffer;
      if (a.cylinder_truth) {
        std::snprintf(buffer, sizeof buffer, "(%.1f, %.1f) radius %.1f m)",
                      a.cylinder_truth->center_n, a.cylinder_truth->center_e,
                      a.cylinder_truth->radius);
        text += buffer;
      } else {
        text += "none)";
      }
    }
    text += ". ";
  }
  if (s.terrain_climb_s > 0 || s.terrain_turn_s > 0) {
    std::snprintf(buffer, sizeof buffer,
                  "Over the known terrain: climbed for %.1f s, turned away for %.1f s (%d escape%s "
                  "with no clear way). ",
                  s.terrain_climb_s, s.terrain_turn_s, s.terrain_escapes,
                  s.terrain_escapes == 1 ? "" : "s");
    text += buffer;
  }
  if (s.track_outside_view_s > 0) {
    std::snprintf(buffer, sizeof buffer,
                  "The ground track lay outside the camera's view for %.1f s (crabbing in wind). ",
                  s.track_outside_view_s);
    text += buffer;
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

void FlyCommand::add_options(CLI::App& app) {
  app.add_option("scenario", scenario_,
                 "scenario file (YAML, see scenarios/README.md). Default: the built-in "
                 "reproduction of the reference paper's experiment");
  app.add_option("--out", out_, "output folder (default: runs/<scenario>-<time>/)");
  app.add_option("--set", set_,
                 "override a scenario field: key.path=value (repeatable), e.g. camera.width=320");
  app.add_option("--backend", backend_, "kernel backend: auto, scalar, simd or opencl")
      ->capture_default_str();
  app.add_option("--threads", threads_,
                 "threads for the CPU backends and the renderer (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--record", record_,
                 "also write the flight as a recording that `sightline replay` reads: "
                 "video.mkv (lossless), telemetry.csv, calibration.yaml, mount.yaml, "
                 "waypoints.csv, settings.json");
  app.add_flag("--no-video", no_video_, "do not write the overlay video");
  app.add_flag("--no-figures", no_figures_, "do not draw the figures");
  app.add_flag("--quiet", quiet_, "no progress lines");
}

int FlyCommand::run() {
  sim::Scenario scenario;
  if (scenario_.empty()) {
    scenario = sim::parse_scenario("{}", "<built-in>", set_);
  } else {
    if (!fs::exists(scenario_)) throw Error("scenario " + scenario_ + " does not exist");
    scenario = sim::load_scenario(scenario_, set_);
  }
  const Backend backend = resolve_backend(parse_backend(backend_));
  const fs::path out = out_.empty() ? default_run_folder(scenario.name) : fs::path(out_);
  if (!quiet_) {
    std::printf("Sightline fly: scenario %s (%s), seed %llu\n", scenario.name.c_str(),
                scenario.source.c_str(), static_cast<unsigned long long>(scenario.seed));
    std::printf("  camera      %dx%d at %g frames/s\n", scenario.camera.camera.width,
                scenario.camera.camera.height, scenario.camera.frame_rate);
    set_num_threads(threads_);
    std::printf("%s", environment_report().c_str());
    std::printf("  running     %s\n\n", std::string(backend_name(backend)).c_str());
    std::fflush(stdout);
  }
  Progress progress(quiet_);
  sim::FlightOptions options;
  options.backend = backend;
  options.threads = threads_;
  options.out_dir = out;
  options.record_dir = record_;
  options.video = !no_video_;
  options.progress = [&](const sim::FlightProgress& p) { progress(p); };
  const sim::FlightSummary summary = sim::fly(scenario, options);
  progress.finish();
  if (!no_figures_) draw_figures(out, quiet_);
  std::printf(
      "\n%s\n\nResults in %s/ (summary.json, trajectory.csv, features.csv, cylinders.csv, "
      "decisions.csv%s%s)\n",
      paragraph(summary, std::string(backend_name(backend))).c_str(), out.string().c_str(),
      no_video_ ? "" : ", overlay.mp4", no_figures_ ? "" : ", figures/*.png");
  if (!record_.empty())
    std::printf(
        "Recording in %s/ (replay it: sightline replay %s/video.mkv %s/telemetry.csv --calibration "
        "%s/calibration.yaml "
        "--mount %s/mount.yaml --waypoints %s/waypoints.csv --settings %s/settings.json)\n",
        record_.c_str(), record_.c_str(), record_.c_str(), record_.c_str(), record_.c_str(),
        record_.c_str(), record_.c_str());
  return 0;
}

}  // namespace sightline::cli
