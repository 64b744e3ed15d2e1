// The vehicle (reference paper, IV; docs/architecture.md, "Guidance"): Beard & McLain's kinematic
// fixed-wing model with its limits, state and command. Metres, radians, seconds; NED; course from
// north, clockwise positive.
#pragma once

#include <Eigen/Core>

#include "sightline/geometry/frames.hpp"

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

}  // namespace sightline
