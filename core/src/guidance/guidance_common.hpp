// Private helpers shared by the guidance sources (not installed).
#pragma once

#include <cmath>
#include <numbers>
#include <string>

#include "sightline/guidance.hpp"
#include "sightline/types.hpp"

namespace sightline::guidance_detail {

inline constexpr double kPi = std::numbers::pi;

inline void require(bool ok, const std::string& message) {
  if (!ok) throw Error(message);
}

inline bool finite_state(const VehicleState& s) {
  return std::isfinite(s.north) && std::isfinite(s.east) && std::isfinite(s.altitude) && std::isfinite(s.course) &&
         std::isfinite(s.airspeed);
}

}  // namespace sightline::guidance_detail
