// The sliding-mode orbit law of the reference paper (eqs. 13-14), around a circle.
#pragma once

#include <Eigen/Core>

#include "sightline/guidance/vehicle_model.hpp"

namespace sightline {

// The sliding-mode orbit law (eqs. 13-14, derived in core/src/guidance/orbit_controller.cpp): flies
// a circle of radius r around centre, clockwise for direction +1, counter-clockwise for -1.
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

}  // namespace sightline
