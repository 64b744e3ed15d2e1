#include "sightline/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "guidance/guidance_common.hpp"

namespace sightline {

using guidance_detail::finite_state;
using guidance_detail::kPi;
using guidance_detail::require;

namespace {
constexpr double kMaxBandwidth =
    100;  // 1/s: a small aircraft's responses take seconds, not milliseconds
constexpr double kMaxStep = 3600;  // s: one step() call at most an hour of flight
}  // namespace

double wrap_angle(double a) noexcept {
  a = std::remainder(a, 2 * kPi);  // in [-pi, pi]
  return a <= -kPi ? a + 2 * kPi : a;
}

Pose VehicleState::pose() const {
  Pose p;
  p.position = position();
  p.yaw = heading;
  p.pitch = pitch;
  p.roll = roll;
  return p;
}

namespace {
void require_finite(double v, const char* name) {
  require(std::isfinite(v), std::string(name) + " must be finite, got " + std::to_string(v));
}
}  // namespace

void VehicleState::validate() const {
  const std::pair<const char*, double> fields[] = {{"VehicleState: north", north},
                                                   {"VehicleState: east", east},
                                                   {"VehicleState: altitude", altitude},
                                                   {"VehicleState: course", course},
                                                   {"VehicleState: heading", heading},
                                                   {"VehicleState: ground_speed", ground_speed},
                                                   {"VehicleState: roll", roll},
                                                   {"VehicleState: pitch", pitch},
                                                   {"VehicleState: course_rate", course_rate},
                                                   {"VehicleState: climb_rate", climb_rate}};
  for (const auto& [name, value] : fields) require_finite(value, name);
  require(airspeed > 0 && std::isfinite(airspeed),
          "VehicleState: airspeed must be positive and finite, got " + std::to_string(airspeed));
}

void VehicleCommand::validate() const {
  require_finite(course, "VehicleCommand: course");
  require_finite(altitude, "VehicleCommand: altitude");
  require(airspeed > 0 && std::isfinite(airspeed),
          "VehicleCommand: airspeed must be positive and finite, got " + std::to_string(airspeed));
}

VehicleModel::VehicleModel(VehicleParams p) : params_(p) {
  const auto bandwidth = [](double a) { return a > 0 && a <= kMaxBandwidth; };
  require(bandwidth(p.alpha_course) && bandwidth(p.alpha_altitude) && bandwidth(p.alpha_airspeed),
          "VehicleModel: the response bandwidths (alpha_*) must be in (0, 100] 1/s, got " +
              std::to_string(p.alpha_course) + ", " + std::to_string(p.alpha_altitude) + ", " +
              std::to_string(p.alpha_airspeed));
  const VehicleLimits& l = p.limits;
  require(l.max_bank > 0 && l.max_bank < kPi / 2,
          "VehicleModel: max_bank must be in (0, pi/2) radians");
  require(l.max_climb_rate > 0 && std::isfinite(l.max_climb_rate),
          "VehicleModel: max_climb_rate must be positive");
  require(l.min_airspeed > 0 && l.max_airspeed >= l.min_airspeed && std::isfinite(l.max_airspeed),
          "VehicleModel: airspeed limits must satisfy 0 < min_airspeed <= max_airspeed");
  require(p.wind.allFinite(), "VehicleModel: wind must be finite");
  require(p.wind.norm() < l.min_airspeed,
          "VehicleModel: wind speed must be below min_airspeed (the vehicle must make headway)");
}

double VehicleModel::min_turn_radius(double airspeed) const {
  return airspeed * airspeed / (kGravity * std::tan(params_.limits.max_bank));
}

VehicleState VehicleModel::derive(VehicleState s, const VehicleCommand& c) const {
  const VehicleLimits& l = params_.limits;
  const Eigen::Vector2d w = params_.wind;
  // Wind triangle: the air-relative velocity Va (cos psi, sin psi) plus w lies along the course.
  const double cross =
      -w.x() * std::sin(s.course) + w.y() * std::cos(s.course);  // wind across the course
  const double along = w.x() * std::cos(s.course) + w.y() * std::sin(s.course);
  const double crab = std::asin(std::clamp(-cross / s.airspeed, -1.0, 1.0));  // psi - chi
  s.heading = wrap_angle(s.course + crab);
  s.ground_speed = s.airspeed * std::cos(crab) + along;
  // Course: first order, limited by the coordinated turn at full bank.
  const double max_rate = kGravity * std::tan(l.max_bank) / std::max(s.ground_speed, 1e-3);
  s.course_rate =
      std::clamp(params_.alpha_course * wrap_angle(c.course - s.course), -max_rate, max_rate);
  s.climb_rate = std::clamp(params_.alpha_altitude * (c.altitude - s.altitude), -l.max_climb_rate,
                            l.max_climb_rate);
  s.roll = std::atan(s.ground_speed * s.course_rate / kGravity);
  s.pitch = std::asin(std::clamp(s.climb_rate / s.airspeed, -1.0, 1.0));
  return s;
}

VehicleState VehicleModel::step(const VehicleState& s0, const VehicleCommand& c, double dt) const {
  require(finite_state(s0), "VehicleModel.step: the state has a NaN or infinite value");
  require(s0.airspeed > 0,
          "VehicleModel.step: airspeed must be positive, got " + std::to_string(s0.airspeed));
  require(std::isfinite(c.course) && std::isfinite(c.altitude) && std::isfinite(c.airspeed),
          "VehicleModel.step: the command has a NaN or infinite value");
  require(dt > 0 && dt <= kMaxStep,
          "VehicleModel.step: dt must be in (0, 3600] seconds, got " + std::to_string(dt));
  VehicleCommand cmd = c;
  cmd.airspeed = std::clamp(c.airspeed, params_.limits.min_airspeed, params_.limits.max_airspeed);
  // State vector: north, east, altitude, course, airspeed.
  using Vec = Eigen::Matrix<double, 5, 1>;
  const auto rates = [&](const Vec& x) {
    VehicleState s;
    s.north = x[0];
    s.east = x[1];
    s.altitude = x[2];
    s.course = x[3];
    s.airspeed = std::max(x[4], 1e-3);
    s = derive(s, cmd);
    Vec d;
    d << s.ground_speed * std::cos(s.course), s.ground_speed * std::sin(s.course), s.climb_rate,
        s.course_rate, params_.alpha_airspeed * (cmd.airspeed - s.airspeed);
    return d;
  };
  Vec x;
  x << s0.north, s0.east, s0.altitude, s0.course, s0.airspeed;
  // Sub-steps of at most 0.05 s, and short enough against the fastest response that RK4 stays
  // stable and accurate (h alpha <= 0.5; RK4 diverges past h alpha = 2.78).
  const double alpha =
      std::max({params_.alpha_course, params_.alpha_altitude, params_.alpha_airspeed});
  const double longest = std::min(0.05, 0.5 / alpha);
  const auto steps = static_cast<long long>(std::ceil(dt / longest));  // <= 3600 / 0.005
  const double h = dt / static_cast<double>(steps);
  for (long long i = 0; i < steps; ++i) {
    const Vec k1 = rates(x), k2 = rates(x + 0.5 * h * k1), k3 = rates(x + 0.5 * h * k2),
              k4 = rates(x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    x[3] = wrap_angle(x[3]);
  }
  VehicleState s;
  s.north = x[0];
  s.east = x[1];
  s.altitude = x[2];
  s.course = x[3];
  s.airspeed = x[4];
  return derive(s, cmd);
}

}  // namespace sightline
