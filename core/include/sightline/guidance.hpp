// Guidance (reference paper, IV; docs/architecture.md, "Guidance"): a kinematic fixed-wing model,
// straight-line waypoint following, and avoidance by the sliding-mode orbit law around the nearest
// cylinder that crosses the path. Metres, radians, seconds; NED; course from north, clockwise
// positive.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sightline/geometry.hpp"
#include "sightline/mapping.hpp"

namespace sightline {

inline constexpr double kGravity = 9.80665;

// The angle wrapped into (-pi, pi].
double wrap_angle(double a) noexcept;

struct VehicleLimits {
  double max_bank = 30.0 * 3.14159265358979323846 / 180.0;  // radians, > 0 and < pi/2
  double max_climb_rate = 3.0;                              // m/s
  double min_airspeed = 8.0, max_airspeed = 25.0;           // m/s
};

// Beard & McLain's kinematic guidance model (ch. 9) with a first-order course response and wind:
//   chi' = alpha_chi (chi_c - chi)   limited to the coordinated-turn rate g tan(max_bank) / V_g
//   h'   = alpha_h (h_c - h)         limited to max_climb_rate
//   Va'  = alpha_v (Va_c - Va)
// Heading and ground speed come from the wind triangle; roll follows the turn (phi = atan(V_g chi'
// / g)), pitch the climb (theta = asin(h' / Va)), so a camera on the body banks with the aircraft.
struct VehicleState {
  double north = 0, east = 0, altitude = 0;  // altitude up positive (NED down = -altitude)
  double course = 0;                         // chi
  double airspeed = 13;                      // Va
  // Derived by the model after each step:
  double heading = 0, ground_speed = 13, roll = 0, pitch = 0, course_rate = 0, climb_rate = 0;
  Eigen::Vector3d position() const { return {north, east, -altitude}; }
  Pose pose() const;      // for the camera: position, yaw = heading, pitch, roll
  void validate() const;  // throws Error naming a non-finite field or a non-positive airspeed
};

struct VehicleCommand {
  double course = 0, altitude = 0, airspeed = 13;  // altitude up positive
  void validate() const;  // throws Error naming a non-finite field or a non-positive airspeed
};

struct VehicleParams {
  double alpha_course = 1.5, alpha_altitude = 0.8, alpha_airspeed = 1.0;  // 1/s, each in (0, 100]
  VehicleLimits limits;
  Eigen::Vector2d wind = Eigen::Vector2d::Zero();  // north, east, m/s
};

class VehicleModel {
 public:
  explicit VehicleModel(VehicleParams params = {});
  // Advances state by dt (in (0, 3600] s) with the command held, by fixed-step RK4 (sub-steps of at
  // most 0.05 s and at most 0.5 / alpha for the fastest response, so the integration stays stable).
  VehicleState step(const VehicleState& state, const VehicleCommand& command, double dt) const;
  // The derived quantities of a state (heading, ground speed, roll, pitch, rates) for a command.
  VehicleState derive(VehicleState state, const VehicleCommand& command) const;
  // The tightest turn radius at full bank for an airspeed: V^2 / (g tan max_bank).
  double min_turn_radius(double airspeed) const;
  const VehicleParams& params() const noexcept { return params_; }

 private:
  VehicleParams params_;
};

struct Waypoint {
  double north = 0, east = 0, altitude = 0;                              // altitude up positive
  Eigen::Vector3d position() const { return {north, east, -altitude}; }  // NED
  void validate() const;  // throws Error naming the non-finite field ("Waypoint: altitude ...")
};

// Straight-line path following (Beard & McLain ch. 10):
//   chi_d = chi_q - chi_inf (2 / pi) atan(k_path e_py),
// with half-plane switching to the next segment.
struct PathParams {
  double chi_inf = 1.0472;  // approach angle far from the path, (0, pi/2]
  double k_path = 0.02;     // 1/m, > 0
};

class WaypointFollower {
 public:
  WaypointFollower(std::vector<Waypoint> waypoints, PathParams params = {});
  // The command for a state; advances to the next segment when the vehicle crosses the half plane
  // through the target waypoint.
  VehicleCommand command(const VehicleState& state, double airspeed);
  // Restarts the current leg from `position` (after an avoidance manoeuvre).
  void restart_from(const Eigen::Vector2d& north_east);
  const Waypoint& target() const { return waypoints_[target_]; }
  std::size_t target_index() const noexcept { return target_; }
  bool finished() const noexcept { return finished_; }
  Eigen::Vector2d leg_start() const noexcept { return start_; }
  const std::vector<Waypoint>& waypoints() const noexcept { return waypoints_; }

 private:
  std::vector<Waypoint> waypoints_;
  PathParams params_;
  std::size_t target_ = 1;
  Eigen::Vector2d start_;
  bool finished_ = false;
};

// The sliding-mode orbit law (eqs. 13-14, derived in guidance.cpp): flies a circle of radius r
// around centre, clockwise for direction +1, counter-clockwise for -1.
struct OrbitParams {
  double k = 0.05;       // 1/m: convergence of the vector field, > 0
  double kappa = 0.6;    // rad/s: reaction to course error, > 0
  double epsilon = 0.1;  // rad: width of the sliding band, > 0
  double alpha = 1.5;    // 1/s: the course model's bandwidth (the vehicle's alpha_course)
};

class OrbitController {
 public:
  explicit OrbitController(OrbitParams params = {});
  // The field's desired course at a position.
  double desired_course(const Eigen::Vector2d& north_east, const Eigen::Vector2d& centre,
                        double radius, int direction) const;
  // The commanded course for the state (uses ground speed and course from the state).
  double command(const VehicleState& state, const Eigen::Vector2d& centre, double radius,
                 int direction) const;
  const OrbitParams& params() const noexcept { return params_; }

 private:
  OrbitParams params_;
};

// What the avoidance manager is doing and why.
struct AvoidanceStatus {
  bool avoiding = false;
  std::optional<Cylinder> obstacle;  // the cylinder being avoided (updated frame by frame)
  int direction = 0;                 // +1 clockwise, -1 counter-clockwise (0 when not avoiding)
  double orbit_radius = 0;           // cylinder radius + margin, raised to the minimum turn radius
  bool radius_raised = false;        // the orbit was tighter than the vehicle can fly
  bool cannot_avoid = false;  // the crossing is too close to turn away in time, or we are inside
  std::string message;        // a human-readable account of the above
};

struct AvoidanceParams {
  double safety_margin = 15.0;         // metres added to the cylinder's radius, >= 0
  double association_distance = 30.0;  // an updated cylinder within this of the avoided one is it
  // Only a crossing at most this far ahead along the path (metres) starts an avoidance; 0: any. An
  // obstacle straight ahead lies at the epipole, where motion gives no parallax: its middle is
  // localised last, and a horizon lets the map take the whole face before the turn is chosen.
  double horizon = 0.0;
  OrbitParams orbit;
  PathParams path;
};

// Each cycle: checks the cylinders against the path from the vehicle to its next waypoint; the
// crossing nearest the vehicle is flown around with the orbit law (direction chosen once per
// obstacle: clockwise if it lies on the right of the path or on it) until the path to the waypoint
// is clear, then waypoint following resumes toward that waypoint.
class AvoidanceManager {
 public:
  AvoidanceManager(std::vector<Waypoint> waypoints, VehicleModel model,
                   AvoidanceParams params = {});
  VehicleCommand update(const VehicleState& state, std::span<const Cylinder> cylinders,
                        double airspeed);
  const AvoidanceStatus& status() const noexcept { return status_; }
  const WaypointFollower& follower() const noexcept { return follower_; }
  bool finished() const noexcept { return follower_.finished(); }

 private:
  VehicleModel model_;
  AvoidanceParams params_;
  WaypointFollower follower_;
  OrbitController orbit_;
  AvoidanceStatus status_;
};

}  // namespace sightline
