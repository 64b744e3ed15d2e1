// Guidance (reference paper, IV; docs/architecture.md, "Guidance"): a kinematic fixed-wing model,
// straight-line waypoint following, and avoidance by the sliding-mode orbit law around the nearest
// cylinder that crosses the path. Metres, radians, seconds; NED; course from north, clockwise
// positive.
// One header per class under sightline/guidance/; this one includes them all.
#pragma once

#include "sightline/guidance/avoidance_manager.hpp"
#include "sightline/guidance/orbit_controller.hpp"
#include "sightline/guidance/terrain_guard.hpp"
#include "sightline/guidance/vehicle_model.hpp"
#include "sightline/guidance/waypoint_follower.hpp"
