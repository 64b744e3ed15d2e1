#include "sightline/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "sightline/types.hpp"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;

void require(bool ok, const std::string& message) {
  if (!ok) throw Error(message);
}

bool finite_state(const VehicleState& s) {
  return std::isfinite(s.north) && std::isfinite(s.east) && std::isfinite(s.altitude) && std::isfinite(s.course) &&
         std::isfinite(s.airspeed);
}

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

VehicleModel::VehicleModel(VehicleParams p) : params_(p) {
  require(p.alpha_course > 0 && p.alpha_altitude > 0 && p.alpha_airspeed > 0 && std::isfinite(p.alpha_course) &&
              std::isfinite(p.alpha_altitude) && std::isfinite(p.alpha_airspeed),
          "VehicleModel: the response bandwidths (alpha_*) must be positive and finite");
  const VehicleLimits& l = p.limits;
  require(l.max_bank > 0 && l.max_bank < kPi / 2, "VehicleModel: max_bank must be in (0, pi/2) radians");
  require(l.max_climb_rate > 0 && std::isfinite(l.max_climb_rate), "VehicleModel: max_climb_rate must be positive");
  require(l.min_airspeed > 0 && l.max_airspeed >= l.min_airspeed && std::isfinite(l.max_airspeed),
          "VehicleModel: airspeed limits must satisfy 0 < min_airspeed <= max_airspeed");
  require(p.wind.allFinite(), "VehicleModel: wind must be finite");
  require(p.wind.norm() < l.min_airspeed, "VehicleModel: wind speed must be below min_airspeed (the vehicle must make headway)");
}

double VehicleModel::min_turn_radius(double airspeed) const {
  return airspeed * airspeed / (kGravity * std::tan(params_.limits.max_bank));
}

VehicleState VehicleModel::derive(VehicleState s, const VehicleCommand& c) const {
  const VehicleLimits& l = params_.limits;
  const Eigen::Vector2d w = params_.wind;
  // Wind triangle: the air-relative velocity Va (cos psi, sin psi) plus w lies along the course.
  const double cross = -w.x() * std::sin(s.course) + w.y() * std::cos(s.course);  // wind across the course
  const double along = w.x() * std::cos(s.course) + w.y() * std::sin(s.course);
  const double crab = std::asin(std::clamp(-cross / s.airspeed, -1.0, 1.0));       // psi - chi
  s.heading = wrap_angle(s.course + crab);
  s.ground_speed = s.airspeed * std::cos(crab) + along;
  // Course: first order, limited by the coordinated turn at full bank.
  const double max_rate = kGravity * std::tan(l.max_bank) / std::max(s.ground_speed, 1e-3);
  s.course_rate = std::clamp(params_.alpha_course * wrap_angle(c.course - s.course), -max_rate, max_rate);
  s.climb_rate = std::clamp(params_.alpha_altitude * (c.altitude - s.altitude), -l.max_climb_rate, l.max_climb_rate);
  s.roll = std::atan(s.ground_speed * s.course_rate / kGravity);
  s.pitch = std::asin(std::clamp(s.climb_rate / s.airspeed, -1.0, 1.0));
  return s;
}

VehicleState VehicleModel::step(const VehicleState& s0, const VehicleCommand& c, double dt) const {
  require(finite_state(s0), "VehicleModel.step: the state has a NaN or infinite value");
  require(s0.airspeed > 0, "VehicleModel.step: airspeed must be positive, got " + std::to_string(s0.airspeed));
  require(std::isfinite(c.course) && std::isfinite(c.altitude) && std::isfinite(c.airspeed),
          "VehicleModel.step: the command has a NaN or infinite value");
  require(dt > 0 && std::isfinite(dt), "VehicleModel.step: dt must be positive, got " + std::to_string(dt));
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
    d << s.ground_speed * std::cos(s.course), s.ground_speed * std::sin(s.course), s.climb_rate, s.course_rate,
        params_.alpha_airspeed * (cmd.airspeed - s.airspeed);
    return d;
  };
  Vec x;
  x << s0.north, s0.east, s0.altitude, s0.course, s0.airspeed;
  const int steps = static_cast<int>(std::ceil(dt / 0.05));
  const double h = dt / steps;
  for (int i = 0; i < steps; ++i) {
    const Vec k1 = rates(x), k2 = rates(x + 0.5 * h * k1), k3 = rates(x + 0.5 * h * k2), k4 = rates(x + h * k3);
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

WaypointFollower::WaypointFollower(std::vector<Waypoint> waypoints, PathParams params)
    : waypoints_(std::move(waypoints)), params_(params) {
  require(waypoints_.size() >= 2, "WaypointFollower: needs at least two waypoints, got " + std::to_string(waypoints_.size()));
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    const Waypoint& w = waypoints_[i];
    require(std::isfinite(w.north) && std::isfinite(w.east) && std::isfinite(w.altitude),
            "WaypointFollower: waypoint " + std::to_string(i) + " is not finite");
    if (i > 0) {
      const Waypoint& v = waypoints_[i - 1];
      require(std::hypot(w.north - v.north, w.east - v.east) > 0,
              "WaypointFollower: waypoints " + std::to_string(i - 1) + " and " + std::to_string(i) + " coincide");
    }
  }
  require(params.chi_inf > 0 && params.chi_inf <= kPi / 2, "WaypointFollower: chi_inf must be in (0, pi/2]");
  require(params.k_path > 0 && std::isfinite(params.k_path), "WaypointFollower: k_path must be positive");
  start_ = {waypoints_[0].north, waypoints_[0].east};
}

void WaypointFollower::restart_from(const Eigen::Vector2d& ne) {
  require(ne.allFinite(), "WaypointFollower.restart_from: position is not finite");
  start_ = ne;
}

VehicleCommand WaypointFollower::command(const VehicleState& s, double airspeed) {
  require(finite_state(s), "WaypointFollower.command: the state has a NaN or infinite value");
  const Eigen::Vector2d p(s.north, s.east);
  while (!finished_) {
    const Eigen::Vector2d w(target().north, target().east);
    const Eigen::Vector2d q = (w - start_).normalized();
    if ((p - w).dot(q) < 0) break;  // not yet across the half plane through the target
    if (target_ + 1 >= waypoints_.size()) {
      finished_ = true;
      break;
    }
    start_ = w;
    ++target_;
  }
  const Eigen::Vector2d w(target().north, target().east);
  Eigen::Vector2d q = w - start_;
  if (q.norm() < 1e-9) q = w - p;  // restarted on top of the waypoint: head for it
  q.normalize();
  // The path's course, unwrapped to within pi of the vehicle's so that the command turns the short way.
  double chi_q = std::atan2(q.y(), q.x());
  chi_q = s.course + wrap_angle(chi_q - s.course);
  const double e_py = -std::sin(chi_q) * (p.x() - start_.x()) + std::cos(chi_q) * (p.y() - start_.y());
  VehicleCommand c;
  c.course = wrap_angle(chi_q - params_.chi_inf * (2 / kPi) * std::atan(params_.k_path * e_py));
  c.altitude = target().altitude;
  c.airspeed = airspeed;
  return c;
}

OrbitController::OrbitController(OrbitParams p) : params_(p) {
  require(p.k > 0 && std::isfinite(p.k), "OrbitController: k must be positive");
  require(p.kappa > 0 && std::isfinite(p.kappa), "OrbitController: kappa must be positive");
  require(p.epsilon > 0 && std::isfinite(p.epsilon), "OrbitController: epsilon must be positive");
  require(p.alpha > 0 && std::isfinite(p.alpha), "OrbitController: alpha must be positive");
}

// The vector field (Beard & McLain's form, DESIGN.md): with gamma the angle from the centre to the
// vehicle and delta the distance,
//   chi_d = gamma + c (pi/2 + atan(k (delta - r)))
// points at the centre far away (chi_d -> gamma + c pi), is tangent on the circle (gamma + c pi/2:
// clockwise seen from above for c = +1), and points outward inside it (-> gamma at the centre).
double OrbitController::desired_course(const Eigen::Vector2d& p, const Eigen::Vector2d& centre, double r,
                                       int c) const {
  const Eigen::Vector2d d = p - centre;
  const double gamma = std::atan2(d.y(), d.x());
  return wrap_angle(gamma + c * (kPi / 2 + std::atan(params_.k * (d.norm() - r))));
}

// The sliding-mode law (eq. 13, re-derived). Let chi_tilde = chi_d - chi. Differentiating the field,
//   chi_d' = gamma' + c k delta' / (1 + (k (delta - r))^2),
// with delta' = V_g cos(chi - gamma) and gamma' = (V_g / delta) sin(chi - gamma) (the printed
// eq. 13 has 1 + k (delta - r)^2 in the denominator: a slip). With the course model
// chi' = alpha (chi_c - chi), choosing
//   chi_c = chi + (1 / alpha) (chi_d' + kappa sat(chi_tilde / epsilon))
// gives chi_tilde' = -kappa sat(chi_tilde / epsilon): outside the band |chi_tilde| falls at the rate
// kappa (V = chi_tilde^2 / 2 has V' = -kappa |chi_tilde|), so it reaches the band eps in at most
// |chi_tilde(0)| / kappa seconds, and inside it decays exponentially. kappa is divided by alpha once
// (the printed eq. 13 divides twice). The vehicle's bank limit caps chi'; the law assumes the model,
// which is why orbits tighter than the minimum turn radius are raised to it by the manager.
double OrbitController::command(const VehicleState& s, const Eigen::Vector2d& centre, double r, int c) const {
  require(finite_state(s) && std::isfinite(s.ground_speed), "OrbitController.command: the state has a NaN or infinite value");
  require(centre.allFinite(), "OrbitController.command: centre is not finite");
  require(r > 0 && std::isfinite(r), "OrbitController.command: radius must be positive, got " + std::to_string(r));
  require(c == 1 || c == -1, "OrbitController.command: direction must be +1 or -1");
  const Eigen::Vector2d d = Eigen::Vector2d(s.north, s.east) - centre;
  const double delta = std::max(d.norm(), 1e-6);
  const double gamma = std::atan2(d.y(), d.x());
  const double vg = s.ground_speed;
  const double delta_rate = vg * std::cos(s.course - gamma);
  const double gamma_rate = vg / delta * std::sin(s.course - gamma);
  const double u = params_.k * (delta - r);
  const double chi_d_rate = gamma_rate + c * params_.k * delta_rate / (1 + u * u);
  const double chi_tilde = wrap_angle(desired_course({s.north, s.east}, centre, r, c) - s.course);
  const double sat = std::clamp(chi_tilde / params_.epsilon, -1.0, 1.0);
  return wrap_angle(s.course + (chi_d_rate + params_.kappa * sat) / params_.alpha);
}

AvoidanceManager::AvoidanceManager(std::vector<Waypoint> waypoints, VehicleModel model, AvoidanceParams params)
    : model_(std::move(model)), params_(params), follower_(std::move(waypoints), params.path), orbit_([&] {
        OrbitParams o = params.orbit;
        o.alpha = model_.params().alpha_course;  // the law inverts the vehicle's own course model
        return o;
      }()) {
  require(params.safety_margin >= 0 && std::isfinite(params.safety_margin), "AvoidanceManager: safety_margin must be >= 0");
  require(params.association_distance > 0, "AvoidanceManager: association_distance must be positive");
}

VehicleCommand AvoidanceManager::update(const VehicleState& s, std::span<const Cylinder> cylinders, double airspeed) {
  require(finite_state(s), "AvoidanceManager.update: the state has a NaN or infinite value");
  require(airspeed > 0 && std::isfinite(airspeed), "AvoidanceManager.update: airspeed must be positive");
  const Eigen::Vector3d here = s.position();
  const Waypoint& target = follower_.target();
  const Eigen::Vector3d goal(target.north, target.east, -s.altitude);  // the path at the vehicle's altitude
  const double margin = params_.safety_margin;

  if (status_.avoiding) {
    // Follow the avoided obstacle's updated cylinder: the nearest one within the association distance.
    std::optional<std::size_t> same;
    double best = params_.association_distance;
    for (std::size_t i = 0; i < cylinders.size(); ++i) {
      const double d = (cylinders[i].centre - status_.obstacle->centre).norm();
      if (d <= best) best = d, same = i;
    }
    if (same) status_.obstacle = cylinders[*same];
    if (!path_crossing(*status_.obstacle, here, goal, margin)) {
      status_ = AvoidanceStatus{};
      status_.message = "path to waypoint clear: resuming waypoint following";
      follower_.restart_from({s.north, s.east});
    }
  }
  if (!status_.avoiding) {
    const auto nearest = nearest_crossing(cylinders, here, goal, margin);
    if (nearest) {
      const Cylinder& c = cylinders[*nearest];
      status_ = AvoidanceStatus{};
      status_.avoiding = true;
      status_.obstacle = c;
      // Clockwise when the obstacle lies on the right of the path (or on it).
      const Eigen::Vector2d path = Eigen::Vector2d(goal.x() - here.x(), goal.y() - here.y());
      const Eigen::Vector2d to_obstacle = c.centre - Eigen::Vector2d(here.x(), here.y());
      status_.direction = path.x() * to_obstacle.y() - path.y() * to_obstacle.x() >= 0 ? 1 : -1;
      // Can it still turn away? At full bank the vehicle turns about a centre one minimum turn radius
      // to the side it turns to (left for a clockwise orbit); that circle must pass the cylinder.
      const double rho = model_.min_turn_radius(s.airspeed + model_.params().wind.norm());
      const double forward = to_obstacle.x() * std::cos(s.course) + to_obstacle.y() * std::sin(s.course);
      const double right = -to_obstacle.x() * std::sin(s.course) + to_obstacle.y() * std::cos(s.course);
      const double side = status_.direction > 0 ? right + rho : right - rho;
      status_.cannot_avoid = std::hypot(forward, side) < rho + c.radius;
    }
  }
  if (!status_.avoiding) {
    VehicleCommand cmd = follower_.command(s, airspeed);
    return cmd;
  }
  const Cylinder& c = *status_.obstacle;
  const double wanted = c.radius + margin;
  const double min_radius = model_.min_turn_radius(s.airspeed + model_.params().wind.norm());
  status_.radius_raised = wanted < min_radius;
  status_.orbit_radius = std::max(wanted, min_radius);
  const double distance = (Eigen::Vector2d(s.north, s.east) - c.centre).norm();
  if (distance < c.radius) status_.cannot_avoid = true;  // inside the obstacle
  std::ostringstream m;
  m << "avoiding the cylinder at (" << c.centre.x() << ", " << c.centre.y() << "), radius " << c.radius << " m, "
    << (status_.direction > 0 ? "clockwise" : "counter-clockwise") << " at " << status_.orbit_radius << " m";
  if (status_.radius_raised) m << " (raised from " << wanted << " m to the minimum turn radius)";
  if (status_.cannot_avoid) m << "; too close to turn away in time: the vehicle may hit it";
  status_.message = m.str();
  VehicleCommand cmd;
  cmd.course = orbit_.command(s, c.centre, status_.orbit_radius, status_.direction);
  cmd.altitude = target.altitude;
  cmd.airspeed = airspeed;
  return cmd;
}

}  // namespace sightline
