// The known terrain in the planner: every command is flown ahead over a short horizon with the
// vehicle model, and checked against the terrain under and beside that predicted track. The guard
// climbs when a climb at the vehicle's rate clears the terrain in time (the shorter way), and
// otherwise turns away: the smallest turn whose predicted track clears, or, when none does, the one
// that stays highest above the terrain (an escape, reported as such).
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sightline/guidance/vehicle_model.hpp"

namespace sightline {

class Terrain;

struct TerrainGuardParams {
  // The height above the known terrain the planner keeps: it climbs to stay this high over what
  // lies ahead; a predicted track that cannot stay half as high is turned away from.
  double clearance = 15.0;    // metres, >= 0
  double max_altitude = 500;  // metres: the ceiling a climb may reach
  double lookahead = 0;       // seconds flown ahead; 0: two half turns at full bank and 5 s more
};

// One predicted track and how it clears the terrain.
struct TerrainCheck {
  double margin = 0;             // least (reachable altitude - terrain - clearance / 2) over the
                                 // track, metres; >= 0 clears. +inf over no terrain.
  double violation_time = -1;    // seconds ahead of the first point with margin < 0; -1: none
  double required_altitude = 0;  // the highest terrain + clearance under the track (altitude)
  std::vector<Eigen::Vector3d> track;  // the predicted positions, NED, one per sample
};

// What the guard did to a command.
struct TerrainDecision {
  VehicleCommand command;  // the command to fly
  bool climbing = false;   // the altitude was raised over the terrain ahead
  bool turning = false;    // the course was replaced by a turn away (an escape when !clears)
  bool clears = true;      // the flown command's track clears the terrain
  double margin = 0;       // of the flown command's track (see TerrainCheck)
  double turn = 0;         // radians: the escape's course change from the vehicle's course
  std::string reason;      // empty, or why the guard changed the command
};

class TerrainGuard {
 public:
  // terrain: the known terrain (must outlive the guard); null: commands pass unchanged.
  TerrainGuard(const Terrain* terrain, VehicleModel model, TerrainGuardParams params = {});

  // The law to predict: the command for a predicted state (the avoidance manager's follower or
  // orbit, whose laws depend on the state alone).
  using Law = std::function<VehicleCommand(const VehicleState&)>;

  // The predicted track of a law from a state, and how it clears the terrain.
  TerrainCheck check(const VehicleState& state, const Law& law) const;

  // The command to fly for the nominal law's command `nominal` at `state`. Holds an escape's
  // course (hysteresis) until the nominal law's track clears again.
  TerrainDecision guard(const VehicleState& state, const VehicleCommand& nominal, const Law& law);

  double lookahead(const VehicleState& state) const;  // seconds
  bool active() const noexcept { return terrain_ != nullptr; }
  bool escaping() const noexcept { return escape_course_.has_value(); }
  const TerrainGuardParams& params() const noexcept { return params_; }

 private:
  const Terrain* terrain_;
  VehicleModel model_;
  TerrainGuardParams params_;
  std::optional<double> escape_course_;  // the course of the escape being flown
};

}  // namespace sightline
