// Private helpers shared by the guidance sources (not installed).
#pragma once

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sightline/guidance.hpp"
#include "sightline/types.hpp"

namespace sightline::guidance_detail {

inline constexpr double kPi = std::numbers::pi;

inline void require(bool ok, const std::string& message) {
  if (!ok) throw Error(message);
}

// The checks of a planned path (at least two finite waypoints, consecutive ones apart, gains in
// range), naming `who`: the WaypointFollower, or the AvoidanceManager that makes one.
void check_path(const std::vector<Waypoint>& waypoints, const PathParams& params,
                const std::string& who);

inline bool finite_state(const VehicleState& s) {
  return std::isfinite(s.north) && std::isfinite(s.east) && std::isfinite(s.altitude) &&
         std::isfinite(s.course) && std::isfinite(s.airspeed);
}

}  // namespace sightline::guidance_detail
