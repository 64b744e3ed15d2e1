// Avoidance (reference paper, IV): the cylinder nearest the vehicle that crosses the path is flown
// around with the orbit law until the path to the waypoint is clear; every command is then checked
// against the known terrain ahead (terrain_guard.hpp).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sightline/guidance/orbit_controller.hpp"
#include "sightline/guidance/terrain_guard.hpp"
#include "sightline/guidance/vehicle_model.hpp"
#include "sightline/guidance/waypoint_follower.hpp"
#include "sightline/mapping/cylinders.hpp"

namespace sightline {

// What the avoidance manager is doing and why.
struct AvoidanceStatus {
  bool avoiding = false;
  std::optional<Cylinder> obstacle;  // the cylinder being avoided (updated frame by frame)
  int direction = 0;                 // +1 clockwise, -1 counter-clockwise (0 when not avoiding)
  int direction_changes = 0;   // times this avoidance's direction changed (the model grew over
                               // the path, or the orbit would have entered another obstacle)
  int episode = 0;             // the avoidances begun so far: a new one when the orbit hands over
                               // to another obstacle in its way, as when one starts from the path
  double orbit_radius = 0;     // cylinder radius + margin, raised to the minimum turn radius
  bool radius_raised = false;  // the orbit was tighter than the vehicle can fly
  bool cannot_avoid = false;   // the crossing is too close to turn away in time, or we are inside,
                               // or no turn or climb clears the known terrain ahead
  std::string message;         // a human-readable account of the above
  // The terrain guard's part, refreshed every update (both false and empty without terrain):
  bool climbing = false;        // the altitude was raised over the known terrain ahead
  bool terrain_escape = false;  // the course was replaced by a turn away from the terrain
  std::string terrain;          // what the guard did and why, empty when it changed nothing

  // One word for the command's mode: "turning" (away from the terrain), "avoiding" (an obstacle),
  // "climbing" (over the terrain ahead) or "following" (the waypoint path).
  const char* mode() const noexcept {
    return terrain_escape ? "turning" : avoiding ? "avoiding" : climbing ? "climbing" : "following";
  }
};

// What the avoided obstacle's model is, frame to frame.
enum class ObstacleModel {
  Cylinder,  // the paper's: the map's updated cylinder nearest the avoided one (it may shrink)
  Grown,     // the circle enclosing every cylinder of the obstacle seen so far (never shrinks)
};

struct AvoidanceParams {
  double safety_margin = 15.0;         // metres added to the cylinder's radius, >= 0
  double association_distance = 30.0;  // an updated cylinder within this of the avoided one is it
  ObstacleModel model = ObstacleModel::Grown;
  // Only a crossing at most this far ahead along the path (metres) starts an avoidance; 0: any. An
  // obstacle straight ahead lies at the epipole, where motion gives no parallax: its middle is
  // localised last, and a horizon lets the map take the whole face before the turn is chosen.
  double horizon = 0.0;
  // The route is checked this far (metres along it) past the waypoint flown to: a path of many
  // short legs is checked as the single leg it draws would be.
  double route_lookahead = 400.0;
  TerrainGuardParams terrain;  // the known terrain's clearance, the ceiling, the look ahead
  OrbitParams orbit;
  PathParams path;
};

// Each cycle: checks the cylinders against the route ahead (from the vehicle to its next waypoint
// and on along the following legs, route_lookahead metres past it); the crossing nearest the
// vehicle is flown around with the orbit law (clockwise if it lies on the right of the path or on
// it; the grown model changes direction when its centre moves past the path, to the other side, by
// a quarter of its radius, and the vehicle can still turn that way) until the route is clear, then
// waypoint following resumes. A detour rejoins the route at the first waypoint at least
// route_lookahead metres from the vehicle (the last one if none is), skipping the ones before it,
// and waypoints are passed by the follower's half-plane rule during a detour too: a path of many
// short legs is left and rejoined as the single leg it draws would be. With known terrain, the
// command of either mode is checked against it (TerrainGuard): a climb when one clears in time,
// else a turn away.
class AvoidanceManager {
 public:
  // terrain: the known terrain the commands are checked against (must outlive the manager); null:
  // none is known.
  AvoidanceManager(std::vector<Waypoint> waypoints, VehicleModel model, AvoidanceParams params = {},
                   const Terrain* terrain = nullptr);
  VehicleCommand update(const VehicleState& state, std::span<const Cylinder> cylinders,
                        double airspeed);
  const AvoidanceStatus& status() const noexcept { return status_; }
  const WaypointFollower& follower() const noexcept { return follower_; }
  const TerrainGuard& terrain_guard() const noexcept { return guard_; }
  bool finished() const noexcept { return follower_.finished(); }

 private:
  // The first cylinder other than the avoided model that the orbit (radius around the model,
  // direction) enters, flown ahead from the state with the vehicle model until the way on to the
  // goal clears the model (half a turn at most); none when the orbit is clear.
  std::optional<std::size_t> orbit_conflict(const VehicleState& state, const Cylinder& model,
                                            double radius, int direction,
                                            const Eigen::Vector3d& goal,
                                            std::span<const Cylinder> cylinders) const;

  VehicleModel model_;
  AvoidanceParams params_;
  WaypointFollower follower_;
  OrbitController orbit_;
  TerrainGuard guard_;
  AvoidanceStatus status_;
  int episodes_ = 0;        // avoidances begun
  int clear_cycles_ = 0;    // cycles in a row the route has been clear of the avoided obstacle
  bool too_close_ = false;  // this avoidance began too close to turn away: it climbs as it turns
  // This cycle's route ahead (NED, each waypoint at the lower of its altitude and the vehicle's)
  // from the waypoint flown to, and from
  // the one a detour rejoins.
  std::vector<Eigen::Vector3d> route_, rejoin_route_;
};

}  // namespace sightline
