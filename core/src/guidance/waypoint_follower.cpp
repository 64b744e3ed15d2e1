#include "sightline/guidance.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "guidance/guidance_common.hpp"

namespace sightline {

using guidance_detail::finite_state;
using guidance_detail::kPi;
using guidance_detail::require;

void Waypoint::validate() const {
  for (const auto& [name, value] :
       {std::pair{"north", north}, std::pair{"east", east}, std::pair{"altitude", altitude}})
    require(std::isfinite(value),
            std::string("Waypoint: ") + name + " must be finite, got " + std::to_string(value));
}

void guidance_detail::check_path(const std::vector<Waypoint>& waypoints, const PathParams& params,
                                 const std::string& who) {
  require(waypoints.size() >= 2,
          who + ": needs at least two waypoints, got " + std::to_string(waypoints.size()));
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const Waypoint& w = waypoints[i];
    require(std::isfinite(w.north) && std::isfinite(w.east) && std::isfinite(w.altitude),
            who + ": waypoint " + std::to_string(i) + " is not finite");
    if (i > 0) {
      const Waypoint& v = waypoints[i - 1];
      require(
          std::hypot(w.north - v.north, w.east - v.east) > 0,
          who + ": waypoints " + std::to_string(i - 1) + " and " + std::to_string(i) + " coincide");
    }
  }
  require(params.chi_inf > 0 && params.chi_inf <= kPi / 2, who + ": chi_inf must be in (0, pi/2]");
  require(params.k_path > 0 && std::isfinite(params.k_path), who + ": k_path must be positive");
}

WaypointFollower::WaypointFollower(std::vector<Waypoint> waypoints, PathParams params)
    : params_(params) {
  guidance_detail::check_path(waypoints, params, "WaypointFollower");
  start_ = {waypoints[0].north, waypoints[0].east};
  waypoints_ = std::make_shared<const std::vector<Waypoint>>(std::move(waypoints));
}

void WaypointFollower::restart_from(const Eigen::Vector2d& ne) {
  require(ne.allFinite(), "WaypointFollower.restart_from: position is not finite");
  start_ = ne;
}

void WaypointFollower::rejoin(std::size_t index, const Eigen::Vector2d& ne) {
  require(index >= target_ && index < waypoints_->size(),
          "WaypointFollower.rejoin: waypoint " + std::to_string(index) + " is not in [" +
              std::to_string(target_) + ", " + std::to_string(waypoints_->size()) + ")");
  restart_from(ne);
  target_ = index;
}

void WaypointFollower::advance(const Eigen::Vector2d& p) {
  require(p.allFinite(), "WaypointFollower.advance: position is not finite");
  while (!finished_) {
    const Eigen::Vector2d w(target().north, target().east);
    const Eigen::Vector2d q = (w - start_).normalized();
    if ((p - w).dot(q) < 0) break;  // not yet across the half plane through the target
    if (target_ + 1 >= waypoints_->size()) {
      finished_ = true;
      break;
    }
    start_ = w;
    ++target_;
  }
}

VehicleCommand WaypointFollower::command(const VehicleState& s, double airspeed) {
  require(finite_state(s), "WaypointFollower.command: the state has a NaN or infinite value");
  const Eigen::Vector2d p(s.north, s.east);
  advance(p);
  const Eigen::Vector2d w(target().north, target().east);
  Eigen::Vector2d q = w - start_;
  if (q.norm() < 1e-9) q = w - p;  // restarted on top of the waypoint: head for it
  q.normalize();
  // The path's course, unwrapped to within pi of the vehicle's so that the command turns the short
  // way.
  double chi_q = std::atan2(q.y(), q.x());
  chi_q = s.course + wrap_angle(chi_q - s.course);
  const double e_py =
      -std::sin(chi_q) * (p.x() - start_.x()) + std::cos(chi_q) * (p.y() - start_.y());
  VehicleCommand c;
  c.course = wrap_angle(chi_q - params_.chi_inf * (2 / kPi) * std::atan(params_.k_path * e_py));
  c.altitude = target().altitude;
  c.airspeed = airspeed;
  return c;
}

}  // namespace sightline
