// Recorded flights on disk: the files `fly --record` writes and `replay` reads (docs/telemetry.md).
// The camera calibration in OpenCV's cv::FileStorage format, the replay's mount file, waypoints as
// CSV, and the recorder that writes a simulated flight in these forms. Private to the simulator.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "run_files.hpp"
#include "sightline/geometry.hpp"
#include "sightline/guidance.hpp"
#include "sightline/sim/scenario.hpp"
#include "video_file.hpp"

namespace sightline::sim::detail {

// calibration.yaml as OpenCV's calibration writes it: image_width, image_height, camera_matrix
// (3x3), distortion_coefficients (1xN; zeros when the camera has none). Doubles keep all 17 digits.
std::string calibration_text(const Camera& camera);
// Reads one (YAML or XML); every problem is an Error naming the file and the field. All-zero
// distortion coefficients give a camera without distortion (the same rays, computed the same way).
Camera read_calibration(const std::filesystem::path& path);

// mount.yaml: the camera's mounting on the body. Keys: azimuth_deg (or azimuth_rad), elevation_deg
// (or elevation_rad), offset_m: [x, y, z] (body frame, metres). Every key is optional (0).
std::string mount_text(const Gimbal& gimbal);
Gimbal read_mount(const std::filesystem::path& path);

// waypoints.csv: north,east,altitude (metres, altitude up positive), one waypoint a row, at least
// two.
std::string waypoints_text(const std::vector<Waypoint>& waypoints);
std::vector<Waypoint> read_waypoints(const std::filesystem::path& path);

// The native telemetry columns the recorder writes (radians, so every value reads back exactly).
std::vector<std::string> recorded_telemetry_columns();

// Writes a simulated flight as a recording: the rendered frames as they come (video.mkv, FFV1), the
// telemetry rows, and at finish() the rest. Nothing is in place before finish().
class FlightRecorder {
 public:
  FlightRecorder(const std::filesystem::path& dir, const Scenario& scenario);
  // One frame: its time, the image the pipeline saw, the telemetry pose and navigation state.
  void frame(double time, const cv::Mat& image, const Pose& reported, const VehicleState& state);
  void finish();

 private:
  std::filesystem::path dir_;
  const Scenario& scenario_;
  OverlayVideo video_;
  CsvTable telemetry_;
};

}  // namespace sightline::sim::detail
