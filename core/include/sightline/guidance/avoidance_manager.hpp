// Avoidance (reference paper, IV): the cylinder nearest the vehicle that crosses the path is flown
// around with the orbit law until the path to the waypoint is clear.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sightline/guidance/orbit_controller.hpp"
#include "sightline/guidance/vehicle_model.hpp"
#include "sightline/guidance/waypoint_follower.hpp"
#include "sightline/mapping/cylinders.hpp"

namespace sightline {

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
