#include "recording.hpp"

#include <fstream>
#include <sstream>
#include <system_error>

#include <opencv2/core/persistence.hpp>

#include "csv_reader.hpp"
#include "json_text.hpp"
#include "sightline/io.hpp"
#include "sightline/types.hpp"
#include "yaml_fields.hpp"

namespace sightline::sim::detail {
namespace {

namespace fs = std::filesystem;

void require_file(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(what + " " + path.string() + " does not exist");
  if (!fs::is_regular_file(path, ec)) throw Error(what + " " + path.string() + " is not a file");
}

}  // namespace

std::string calibration_text(const Camera& camera) {
  cv::FileStorage out(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "image_width" << camera.width << "image_height" << camera.height;
  out << "camera_matrix" << cv::Mat(camera.matrix());
  std::vector<double> distortion = camera.distortion;
  if (distortion.empty()) distortion.assign(5, 0.0);
  out << "distortion_coefficients" << cv::Mat(distortion, true).reshape(1, 1);
  return out.releaseAndGetString();
}

Camera read_calibration(const fs::path& path) {
  require_file(path, "calibration");
  const std::string name = "calibration " + path.string();
  cv::FileStorage in;
  try {
    in.open(path.string(), cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw Error(name + ": not a file OpenCV's FileStorage reads (YAML or XML): " + e.err);
  }
  if (!in.isOpened()) throw Error(name + ": not a file OpenCV's FileStorage reads (YAML or XML)");
  const auto node = [&](const char* key) {
    cv::FileNode n = in[key];
    if (n.empty() || n.isNone())
      throw Error(name + ": missing " + key +
                  " (OpenCV's calibration writes camera_matrix, "
                  "distortion_coefficients, image_width, image_height)");
    return n;
  };
  const auto size = [&](const char* key) {
    cv::FileNode n = node(key);
    if (!n.isInt() || static_cast<int>(n) <= 0)
      throw Error(name + ": " + key + " must be a positive integer");
    return static_cast<int>(n);
  };
  const auto matrix = [&](const char* key) {
    cv::Mat m;
    try {
      node(key) >> m;
    } catch (const cv::Exception&) {
      throw Error(name + ": " + key + " is not a matrix");
    }
    if (m.empty()) throw Error(name + ": " + key + " is not a matrix");
    m.convertTo(m, CV_64F);
    return m;
  };
  Camera c;
  c.width = size("image_width");
  c.height = size("image_height");
  const cv::Mat k = matrix("camera_matrix");
  if (k.rows != 3 || k.cols != 3)
    throw Error(name + ": camera_matrix must be 3x3, got " + std::to_string(k.rows) + "x" +
                std::to_string(k.cols));
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  const cv::Mat d = matrix("distortion_coefficients");
  if (d.rows != 1 && d.cols != 1)
    throw Error(name + ": distortion_coefficients must be a row or a column");
  bool any = false;
  for (int i = 0; i < static_cast<int>(d.total()); ++i) {
    c.distortion.push_back(d.at<double>(i));
    any = any || c.distortion.back() != 0;
  }
  if (!any) c.distortion.clear();
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(name + ": " + e.what());
  }
  return c;
}

std::string mount_text(const Gimbal& g) {
  // Degrees when they read back to the same radians (as the scenario's own numbers do), else
  // radians.
  const auto angle = [](const std::string& key, double radians) {
    const std::string degrees = yaml::format_degrees(radians);
    if (yaml::deg_to_rad(std::strtod(degrees.c_str(), nullptr)) == radians)
      return key + "_deg: " + degrees + "\n";
    return key + "_rad: " + yaml::format_number(radians) + "\n";
  };
  return "# The camera's mounting on the body (sightline replay --mount; docs/telemetry.md).\n" +
         angle("azimuth", g.azimuth) + angle("elevation", g.elevation) + "offset_m: [" +
         yaml::format_number(g.offset.x()) + ", " + yaml::format_number(g.offset.y()) + ", " +
         yaml::format_number(g.offset.z()) + "]\n";
}

Gimbal read_mount(const fs::path& path) {
  require_file(path, "mount file");
  const yaml::Origin origin{path.string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw ScenarioError(path.string(), e.mark.is_null() ? 0 : e.mark.line + 1, "",
                        "YAML syntax error: " + e.msg);
  }
  if (root.IsDefined() && !root.IsNull() && !root.IsMap())
    origin.fail(root, "",
                "a mount file is a map (azimuth_deg, elevation_deg, offset_m), got " +
                    yaml::describe(root));
  const yaml::Section s(
      yaml::Field{&origin, root, ""},
      {"azimuth_deg", "azimuth_rad", "elevation_deg", "elevation_rad", "offset_m"});
  Gimbal g;
  for (const auto& [deg, rad, out] : {std::tuple{"azimuth_deg", "azimuth_rad", &g.azimuth},
                                      std::tuple{"elevation_deg", "elevation_rad", &g.elevation}}) {
    if (s.has(deg) && s.has(rad))
      s.fail(rad, std::string("give ") + deg + " or " + rad + ", not both");
    s.read_degrees(deg, *out);
    s.read(rad, *out);
  }
  if (s.has("offset_m")) g.offset = yaml::vector<3>(s.field("offset_m"));
  return g;
}

std::string waypoints_text(const std::vector<Waypoint>& waypoints) {
  CsvTable table({"north", "east", "altitude"});
  for (const Waypoint& w : waypoints)
    table.row({number(w.north), number(w.east), number(w.altitude)});
  return table.text();
}

std::vector<Waypoint> read_waypoints(const fs::path& path) {
  require_file(path, "waypoints");
  const CsvFile csv = read_csv(path, "waypoints");
  const std::size_t n = csv.column("north"), e = csv.column("east"), a = csv.column("altitude");
  std::vector<Waypoint> out;
  for (std::size_t r = 0; r < csv.rows(); ++r)
    out.push_back({csv.number(r, n), csv.number(r, e), csv.number(r, a)});
  if (out.size() < 2)
    throw Error("waypoints " + path.string() + ": needs at least two waypoints, got " +
                std::to_string(out.size()));
  return out;
}

std::vector<std::string> recorded_telemetry_columns() {
  return {"time",      "north",   "east",       "down",         "roll_rad",
          "pitch_rad", "yaw_rad", "course_rad", "ground_speed", "airspeed"};
}

FlightRecorder::FlightRecorder(const fs::path& dir, const Scenario& scenario)
    : dir_(dir),
      scenario_(scenario),
      video_(dir / "video.mkv",
             cv::Size(scenario.camera.camera.width, scenario.camera.camera.height),
             scenario.camera.frame_rate, ffv1_gray()),
      telemetry_(recorded_telemetry_columns()) {
  if (!video_.available()) throw Error("cannot record the flight: " + video_.reason());
}

void FlightRecorder::frame(double time, const cv::Mat& image, const Pose& p,
                           const VehicleState& s) {
  video_.write(image);
  telemetry_.row({number(time), number(p.position.x()), number(p.position.y()),
                  number(p.position.z()), number(p.roll), number(p.pitch), number(p.yaw),
                  number(s.course), number(s.ground_speed), number(s.airspeed)});
}

void FlightRecorder::finish() {
  video_.finish();
  write_file_atomically(dir_ / "telemetry.csv", telemetry_.text());
  write_file_atomically(dir_ / "calibration.yaml", calibration_text(scenario_.camera.camera));
  write_file_atomically(dir_ / "mount.yaml", mount_text(scenario_.camera.gimbal));
  write_file_atomically(dir_ / "waypoints.csv", waypoints_text(scenario_.waypoints));
  write_file_atomically(dir_ / "settings.json", scenario_to_json(scenario_));
}

}  // namespace sightline::sim::detail
