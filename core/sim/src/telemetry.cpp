#include "telemetry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "csv_reader.hpp"
#include "sightline/types.hpp"
#include "yaml_fields.hpp"

namespace sightline::sim::detail {
namespace fs = std::filesystem;

Eigen::Quaterniond attitude_quaternion(double yaw, double pitch, double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

void attitude_angles(const Eigen::Quaterniond& q, double& yaw, double& pitch, double& roll) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();  // R = Rz(yaw) Ry(pitch) Rx(roll)
  yaw = std::atan2(r(1, 0), r(0, 0));
  pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  roll = std::atan2(r(2, 1), r(2, 2));
}

namespace {

std::string seconds(double t) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", t);
  return buffer;
}

// The first of the alternatives whose columns are all present, or nullopt.
std::optional<std::vector<std::size_t>> columns_of(
    const CsvFile& csv, std::initializer_list<std::initializer_list<const char*>> options,
    std::size_t* which = nullptr) {
  std::size_t k = 0;
  for (const auto& option : options) {
    std::vector<std::size_t> found;
    for (const char* name : option)
      if (const auto i = csv.find(name)) found.push_back(*i);
    if (found.size() == option.size()) {
      if (which) *which = k;
      return found;
    }
    ++k;
  }
  return std::nullopt;
}

[[noreturn]] void missing(const CsvFile& csv, const std::string& what, const std::string& needs) {
  std::string columns;
  for (const std::string& h : csv.header()) columns += (columns.empty() ? "" : ",") + h;
  throw Error(csv.name() + ": missing " + what + " columns: needs " + needs +
              " (its columns: " + columns + "; see docs/telemetry.md)");
}

// WGS-84 radii of curvature at the origin: a local tangent plane, good to centimetres over
// kilometres.
Eigen::Vector3d geodetic_to_ned(double lat, double lon, double alt, const GeodeticOrigin& o) {
  constexpr double a = 6378137.0, e2 = 6.69437999014e-3;
  const double phi = yaml::deg_to_rad(o.latitude);
  const double w = 1 - e2 * std::sin(phi) * std::sin(phi);
  const double meridian = a * (1 - e2) / (w * std::sqrt(w)), normal = a / std::sqrt(w);
  return {yaml::deg_to_rad(lat - o.latitude) * meridian,
          yaml::deg_to_rad(lon - o.longitude) * normal * std::cos(phi), o.altitude - alt};
}

}  // namespace

class TelemetryReader {
 public:
  static void times(const CsvFile& csv, std::size_t column, double scale,
                    std::vector<double>& out) {
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      const double t = csv.number(r, column) * scale;
      if (!out.empty() && !(t > out.back()))
        throw Error(csv.name() + ":" + std::to_string(csv.line(r)) + ": column '" +
                    csv.header()[column] + "': time " + seconds(t) +
                    " s is not after the previous row's " + seconds(out.back()) +
                    " s (time must increase)");
      out.push_back(t);
    }
    if (out.empty()) throw Error(csv.name() + " has no rows");
  }

  static std::vector<double> row(const CsvFile& csv, std::size_t r,
                                 const std::vector<std::size_t>& columns, double scale = 1) {
    std::vector<double> v;
    for (std::size_t c : columns) v.push_back(csv.number(r, c) * scale);
    return v;
  }

  static void navigation_from_velocity(const CsvFile& csv, std::size_t vn, std::size_t ve,
                                       Telemetry::Series& out, const std::vector<double>& t) {
    out.times = t;
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      const double n = csv.number(r, vn), e = csv.number(r, ve), speed = std::hypot(n, e);
      out.rows.push_back({std::atan2(e, n), speed, speed});
    }
  }

  static Telemetry native(const fs::path& path, const std::optional<GeodeticOrigin>& origin) {
    const CsvFile csv = read_csv(path, "telemetry");
    Telemetry t;
    t.source_ = csv.name();
    std::vector<double> time;
    times(csv, csv.column("time"), 1.0, time);
    std::size_t kind = 0;
    const auto position =
        columns_of(csv, {{"north", "east", "down"}, {"lat_deg", "lon_deg", "alt_m"}}, &kind);
    if (!position)
      missing(csv, "position", "north,east,down (metres, NED) or lat_deg,lon_deg,alt_m");
    t.position_.times = time;
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      std::vector<double> p = row(csv, r, *position);
      if (kind == 1) {
        const GeodeticOrigin o = origin.value_or(GeodeticOrigin{csv.number(0, (*position)[0]),
                                                                csv.number(0, (*position)[1]),
                                                                csv.number(0, (*position)[2])});
        const Eigen::Vector3d ned = geodetic_to_ned(p[0], p[1], p[2], o);
        p = {ned.x(), ned.y(), ned.z()};
      }
      t.position_.rows.push_back(p);
    }
    const auto attitude = columns_of(csv,
                                     {{"roll_rad", "pitch_rad", "yaw_rad"},
                                      {"roll_deg", "pitch_deg", "yaw_deg"},
                                      {"qw", "qx", "qy", "qz"}},
                                     &kind);
    if (!attitude)
      missing(csv, "attitude",
              "roll_rad,pitch_rad,yaw_rad or roll_deg,pitch_deg,yaw_deg or qw,qx,qy,qz");
    t.attitude_.times = time;
    t.quaternion_ = kind == 2;
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      std::vector<double> a = row(csv, r, *attitude);
      if (kind == 1)
        for (double& angle : a) angle = yaml::deg_to_rad(angle);
      if (kind == 2) {
        const double norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3]);
        if (!(norm > 0.5 && norm < 2))
          throw Error(csv.name() + ":" + std::to_string(csv.line(r)) +
                      ": the quaternion qw,qx,qy,qz is not a rotation (norm " + seconds(norm) +
                      ")");
      }
      t.attitude_.rows.push_back(a);
    }
    if (const auto nav = columns_of(
            csv, {{"course_rad", "ground_speed"}, {"course_deg", "ground_speed"}}, &kind)) {
      const std::optional<std::size_t> airspeed = csv.find("airspeed");
      t.navigation_.times = time;
      for (std::size_t r = 0; r < csv.rows(); ++r) {
        const double course =
            kind == 0 ? csv.number(r, (*nav)[0]) : yaml::deg_to_rad(csv.number(r, (*nav)[0]));
        const double speed = csv.number(r, (*nav)[1]);
        t.navigation_.rows.push_back({course, speed, airspeed ? csv.number(r, *airspeed) : speed});
      }
    } else if (const auto v = columns_of(csv, {{"vn", "ve"}})) {
      navigation_from_velocity(csv, (*v)[0], (*v)[1], t.navigation_, time);
    }
    if (const auto g = columns_of(csv,
                                  {{"gimbal_azimuth_rad", "gimbal_elevation_rad"},
                                   {"gimbal_azimuth_deg", "gimbal_elevation_deg"}},
                                  &kind)) {
      t.gimbal_.times = time;
      for (std::size_t r = 0; r < csv.rows(); ++r) {
        std::vector<double> a = row(csv, r, *g);
        if (kind == 1)
          for (double& angle : a) angle = yaml::deg_to_rad(angle);
        t.gimbal_.rows.push_back(a);
      }
    } else if (csv.has("gimbal_azimuth_deg") || csv.has("gimbal_elevation_deg") ||
               csv.has("gimbal_azimuth_rad") || csv.has("gimbal_elevation_rad")) {
      missing(csv, "gimbal",
              "both gimbal_azimuth and gimbal_elevation, in the same unit (_deg or _rad)");
    }
    return t;
  }

  // The one file of the folder whose name ends with `topic`_0.csv (ulog2csv:
  // <log>_<topic>_<instance>.csv).
  static fs::path px4_file(const fs::path& dir, const std::string& topic) {
    const std::string suffix = topic + "_0.csv";
    std::vector<fs::path> found;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name.size() >= suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
          (name.size() == suffix.size() || name[name.size() - suffix.size() - 1] == '_'))
        found.push_back(e.path());
    }
    if (found.empty())
      throw Error("telemetry folder " + dir.string() + " has no *_" + suffix +
                  " (PX4's ulog2csv writes <log>_" + suffix +
                  "; a file is read as the native CSV, see docs/telemetry.md)");
    if (found.size() > 1)
      throw Error("telemetry folder " + dir.string() + " holds several *_" + suffix +
                  " (one log per folder)");
    return found.front();
  }

  static Telemetry px4(const fs::path& dir) {
    Telemetry t;
    t.source_ = "PX4 telemetry " + dir.string();
    const CsvFile position = read_csv(px4_file(dir, "vehicle_local_position"), "telemetry");
    const std::vector<std::size_t> p = {position.column("x"), position.column("y"),
                                        position.column("z")};
    times(position, position.column("timestamp"), 1e-6, t.position_.times);
    for (std::size_t r = 0; r < position.rows(); ++r)
      t.position_.rows.push_back(row(position, r, p));
    if (const auto v = columns_of(position, {{"vx", "vy"}}))
      navigation_from_velocity(position, (*v)[0], (*v)[1], t.navigation_, t.position_.times);

    const CsvFile attitude = read_csv(px4_file(dir, "vehicle_attitude"), "telemetry");
    const std::vector<std::size_t> q = {attitude.column("q[0]"), attitude.column("q[1]"),
                                        attitude.column("q[2]"), attitude.column("q[3]")};
    times(attitude, attitude.column("timestamp"), 1e-6, t.attitude_.times);
    t.quaternion_ = true;
    for (std::size_t r = 0; r < attitude.rows(); ++r)
      t.attitude_.rows.push_back(row(attitude, r, q));
    return t;
  }
};

Telemetry Telemetry::read(const fs::path& path, const std::optional<GeodeticOrigin>& origin) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("telemetry " + path.string() + " does not exist");
  return fs::is_directory(path, ec) ? TelemetryReader::px4(path)
                                    : TelemetryReader::native(path, origin);
}

double Telemetry::start() const {
  return std::max(position_.times.front(), attitude_.times.front());
}
double Telemetry::end() const { return std::min(position_.times.back(), attitude_.times.back()); }

namespace {

// The sample at or before t and the fraction towards the next (0: exactly that sample).
std::pair<std::size_t, double> bracket(const std::vector<double>& times, double t) {
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  if (times[i] == t || i + 1 == times.size()) return {i, 0.0};
  return {i, (t - times[i]) / (times[i + 1] - times[i])};
}

double lerp(double a, double b, double u) { return u == 0 ? a : a + (b - a) * u; }

}  // namespace

TelemetrySample Telemetry::at(double time) const {
  if (!(time >= start() && time <= end()))
    throw Error("time " + seconds(time) + " s is outside the telemetry log (" + seconds(start()) +
                " to " + seconds(end()) + " s)");
  TelemetrySample s;
  {
    const auto [i, u] = bracket(position_.times, time);
    const std::vector<double>& a = position_.rows[i];
    const std::vector<double>& b = position_.rows[std::min(i + 1, position_.rows.size() - 1)];
    s.pose.position = {lerp(a[0], b[0], u), lerp(a[1], b[1], u), lerp(a[2], b[2], u)};
  }
  {
    const auto [i, u] = bracket(attitude_.times, time);
    const std::vector<double>& a = attitude_.rows[i];
    const std::vector<double>& b = attitude_.rows[std::min(i + 1, attitude_.rows.size() - 1)];
    if (u == 0 && !quaternion_) {
      s.pose.roll = a[0];
      s.pose.pitch = a[1];
      s.pose.yaw = a[2];
    } else {
      const auto quaternion = [&](const std::vector<double>& r) {
        return quaternion_ ? Eigen::Quaterniond(r[0], r[1], r[2], r[3]).normalized()
                           : attitude_quaternion(r[2], r[1], r[0]);
      };
      const Eigen::Quaterniond q = u == 0 ? quaternion(a) : quaternion(a).slerp(u, quaternion(b));
      attitude_angles(q, s.pose.yaw, s.pose.pitch, s.pose.roll);
    }
  }
  if (has_navigation()) {
    const auto [i, u] = bracket(navigation_.times, time);
    const std::vector<double>& a = navigation_.rows[i];
    const std::vector<double>& b = navigation_.rows[std::min(i + 1, navigation_.rows.size() - 1)];
    s.course = u == 0 ? a[0] : wrap_angle(a[0] + wrap_angle(b[0] - a[0]) * u);
    s.ground_speed = lerp(a[1], b[1], u);
    s.airspeed = lerp(a[2], b[2], u);
  }
  if (has_gimbal()) {
    const auto [i, u] = bracket(gimbal_.times, time);
    const std::vector<double>& a = gimbal_.rows[i];
    const std::vector<double>& b = gimbal_.rows[std::min(i + 1, gimbal_.rows.size() - 1)];
    s.gimbal = Eigen::Vector2d(lerp(a[0], b[0], u), lerp(a[1], b[1], u));
  }
  return s;
}

}  // namespace sightline::sim::detail
