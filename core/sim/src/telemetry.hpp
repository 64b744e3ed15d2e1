// A recorded flight's telemetry (docs/telemetry.md): the native CSV (time; NED position or
// latitude, longitude and altitude about a reference point; roll/pitch/yaw or a quaternion;
// optional gimbal angles and navigation) or the folder of CSV files PX4's ulog2csv writes
// (vehicle_local_position, vehicle_attitude). Interpolated to a frame's time: linear for position,
// slerp for attitude; a time that equals a sample's gives that sample's values exactly (a recorded
// flight replays bit for bit). Private to the simulator.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sightline/geometry.hpp"
#include "sightline/guidance.hpp"

namespace sightline::sim::detail {

struct GeodeticOrigin {
  double latitude = 0, longitude = 0, altitude = 0;  // degrees, degrees, metres (up)
};

struct TelemetrySample {
  Pose pose;                     // position NED, attitude
  std::optional<double> course;  // radians; with ground_speed and airspeed when the log has them
  double ground_speed = 0, airspeed = 0;
  std::optional<Eigen::Vector2d> gimbal;  // azimuth, elevation (radians) when the log has them
};

class Telemetry {
 public:
  // A file: the native CSV; a folder: PX4 ulog2csv output. `origin` places latitude/longitude rows
  // (default: the first row). Every problem is an Error naming the file, the line and the column.
  static Telemetry read(const std::filesystem::path& path,
                        const std::optional<GeodeticOrigin>& origin = std::nullopt);

  TelemetrySample at(double time) const;  // time within [start(), end()] (an Error otherwise)
  double start() const;
  double end() const;
  bool has_navigation() const noexcept { return !navigation_.times.empty(); }
  bool has_gimbal() const noexcept { return !gimbal_.times.empty(); }
  const std::string& source() const noexcept { return source_; }

 private:
  // One quantity sampled at increasing times: each row holds its values.
  struct Series {
    std::vector<double> times;
    std::vector<std::vector<double>> rows;
  };
  std::string source_;
  Series position_;  // north, east, down
  Series attitude_;  // roll, pitch, yaw (radians) or w, x, y, z
  bool quaternion_ = false;
  Series navigation_;  // course, ground_speed, airspeed
  Series gimbal_;      // azimuth, elevation

  friend class TelemetryReader;
};

// Body attitude as a quaternion (body to NED, Z-Y-X yaw, pitch, roll) and back.
Eigen::Quaterniond attitude_quaternion(double yaw, double pitch, double roll);
void attitude_angles(const Eigen::Quaterniond& q, double& yaw, double& pitch, double& roll);

}  // namespace sightline::sim::detail
