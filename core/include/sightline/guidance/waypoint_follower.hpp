// Straight-line waypoint following (Beard & McLain ch. 10).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "sightline/guidance/vehicle_model.hpp"

namespace sightline {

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
  // The half-plane switching alone (what command() does first): every waypoint whose half plane
  // (through it, normal to its leg) the vehicle has crossed is passed, also while another law flies
  // (an avoidance), so a waypoint overtaken during a detour is skipped.
  void advance(const Eigen::Vector2d& north_east);
  // Restarts the current leg from `position` (after an avoidance manoeuvre).
  void restart_from(const Eigen::Vector2d& north_east);
  // Flies from `position` to waypoint `index` (not behind the target), skipping those before it.
  void rejoin(std::size_t index, const Eigen::Vector2d& north_east);
  const Waypoint& target() const { return (*waypoints_)[target_]; }
  std::size_t target_index() const noexcept { return target_; }
  bool finished() const noexcept { return finished_; }
  Eigen::Vector2d leg_start() const noexcept { return start_; }
  const std::vector<Waypoint>& waypoints() const noexcept { return *waypoints_; }

 private:
  // Shared, never changed: a copy of the follower (a predicted flight's) does not copy the path.
  std::shared_ptr<const std::vector<Waypoint>> waypoints_;
  PathParams params_;
  std::size_t target_ = 1;
  Eigen::Vector2d start_;
  bool finished_ = false;
};

}  // namespace sightline
