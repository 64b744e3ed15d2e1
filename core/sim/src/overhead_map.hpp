// The replay's overhead map (overhead.png), drawn with OpenCV so it needs no Python: north up, east
// right; the telemetry path, the waypoints, the located features, the last frame's cylinders and
// every cylinder the avoidance flew around. Private to the simulator.
#pragma once

#include <string>
#include <vector>

#include "sightline/guidance.hpp"
#include "sightline/sim/replay.hpp"

namespace sightline::sim::detail {

std::string overhead_map_png(const ReplayResult& result, const std::vector<Waypoint>& waypoints);

}  // namespace sightline::sim::detail
