#include "sightline/guidance.hpp"

#include <limits>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "guidance/guidance_common.hpp"
#include "sightline/parameters.hpp"

namespace sightline {

using guidance_detail::finite_state;
using guidance_detail::kPi;
using guidance_detail::require;

namespace {
// The path, checked in the manager's name before it makes its follower.
std::vector<Waypoint> checked_path(std::vector<Waypoint> waypoints, const PathParams& params) {
  guidance_detail::check_path(waypoints, params, "AvoidanceManager");
  return waypoints;
}
}  // namespace

AvoidanceManager::AvoidanceManager(std::vector<Waypoint> waypoints, VehicleModel model,
                                   AvoidanceParams params, const Terrain* terrain)
    : model_(std::move(model)),
      params_(params),
      follower_(checked_path(std::move(waypoints), params.path), params.path),
      orbit_([&] {
        OrbitParams o = params.orbit;
        o.alpha = model_.params().alpha_course;  // the law inverts the vehicle's own course model
        return o;
      }()),
      guard_(terrain, model_, params.terrain) {
  // The manager's own options against their declarations (sightline/parameters.hpp); the orbit's
  // and the path's are checked by the controllers that take them.
  check_parameters([&params](auto&& visit) { visit_avoidance_parameters(params, visit); },
                   "AvoidanceManager");
}

namespace {

// Whether a cylinder stands in the way from here to the goal: the path enters it (inflated by the
// margin), and does not merely start inside the inflated circle and lead away from the centre. A
// vehicle on its orbit flies the inflated circle itself, so its path to the waypoint always starts
// on or just inside it: it is clear once the vehicle has come round to the tangent from the
// waypoint.
bool blocks_path(const Cylinder& c, const Eigen::Vector3d& here, const Eigen::Vector3d& goal,
                 double margin) {
  if (!path_crossing(c, here, goal, margin)) return false;
  const Eigen::Vector2d from_centre = Eigen::Vector2d(here.x(), here.y()) - c.centre;
  const Eigen::Vector2d along(goal.x() - here.x(), goal.y() - here.y());
  const bool leaving = from_centre.norm() > c.radius && along.dot(from_centre) >= 0;
  return !(leaving && c.spans(here.z()));
}

// The distance along the route (vehicle, waypoint flown to, the legs after it) to where a cylinder
// first blocks it; none when it does not. The first leg starts at the vehicle, so it takes the
// leaving rule above; the others are plain crossings.
std::optional<double> route_blocked(const Cylinder& c, std::span<const Eigen::Vector3d> route,
                                    double margin) {
  if (blocks_path(c, route[0], route[1], margin))
    return path_crossing(c, route[0], route[1], margin)->distance;
  double along = (route[1] - route[0]).head<2>().norm();
  for (std::size_t i = 1; i + 1 < route.size(); ++i) {
    if (const auto x = path_crossing(c, route[i], route[i + 1], margin)) return along + x->distance;
    along += (route[i + 1] - route[i]).head<2>().norm();
  }
  return std::nullopt;
}

// The avoided obstacle's grown model: the circle enclosing it and every cylinder of this cycle that
// is the same obstacle seen more fully, or one too close to it to fly between, its top the highest
// of theirs and its floor the lowest. It never shrinks: what was seen of the obstacle stays inside.
void grow(Cylinder& model, std::span<const Cylinder> cylinders, double association, double margin) {
  constexpr int kRim = 32;  // points each circle is sampled at, for the enclosing circle's centre
  std::vector<Cylinder> parts = {model};
  for (const Cylinder& c : cylinders) {
    // The same obstacle: its centre within the model (inflated by the association distance), or
    // so close that no orbit passes between them (their discs inflated by the margin overlap);
    // and not a cluster that would more than double it in one step (a chain of stray points).
    const double d = (c.centre - model.centre).norm();
    if (d > model.radius + association && d >= model.radius + c.radius + 2 * margin) continue;
    if (c.radius > 2 * model.radius + association) continue;
    parts.push_back(c);
  }
  if (parts.size() == 1) return;
  std::vector<Eigen::Vector2d> rim;
  for (const Cylinder& c : parts)
    for (int k = 0; k < kRim; ++k) {
      const double a = 2 * kPi * k / kRim;
      rim.push_back(c.centre + c.radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  const Eigen::Vector2d centre = minimum_enclosing_circle(rim).centre;
  // The radius that covers every part exactly (the sampled rims lie inside their circles), so the
  // model holds the old one: it never shrinks.
  double radius = 0;
  for (const Cylinder& c : parts) radius = std::max(radius, (c.centre - centre).norm() + c.radius);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const Cylinder& c = parts[i];
    model.top = std::min(model.top, c.top);
    model.floor =
        model.floor && c.floor ? std::optional(std::max(*model.floor, *c.floor)) : std::nullopt;
    model.count = std::max(model.count, c.count);
    model.label = c.label;
  }
  model.centre = centre;
  model.radius = radius;
}

// Legs shorter than this are merged into the next when the route is checked (a path of a million
// centimetre legs is checked as the line they draw).
constexpr double kRouteResolution = 1.0;

}  // namespace

VehicleCommand AvoidanceManager::update(const VehicleState& s, std::span<const Cylinder> cylinders,
                                        double airspeed) {
  require(finite_state(s), "AvoidanceManager.update: the state has a NaN or infinite value");
  require(airspeed > 0 && std::isfinite(airspeed),
          "AvoidanceManager.update: airspeed must be positive");
  const Eigen::Vector3d here = s.position();
  // Waypoints passed during a detour are passed here, so the route starts at the next one ahead.
  follower_.advance({s.north, s.east});
  const Waypoint& target = follower_.target();
  const double margin = params_.safety_margin;
  // The route ahead: here, the waypoint `from`, and the legs after it to route_lookahead past it.
  const std::vector<Waypoint>& w = follower_.waypoints();
  const auto route_from = [&](std::size_t from, std::vector<Eigen::Vector3d>& route) {
    route.assign({here, Eigen::Vector3d(w[from].north, w[from].east, -s.altitude)});
    double beyond = 0;
    for (std::size_t i = from + 1; i < w.size() && beyond < params_.route_lookahead; ++i) {
      const Eigen::Vector3d next(w[i].north, w[i].east, -s.altitude);
      const double leg = (next - route.back()).head<2>().norm();
      if (leg < kRouteResolution && i + 1 < w.size()) continue;
      beyond += leg;
      route.push_back(next);
    }
  };
  // A detour rejoins the route at the first waypoint at least route_lookahead metres from the
  // vehicle (the last one if none is): the waypoints before it are skipped, so a path of short legs
  // is left and rejoined as the single leg it draws would be.
  std::size_t rejoin = follower_.target_index();
  while (rejoin + 1 < w.size() &&
         std::hypot(w[rejoin].north - s.north, w[rejoin].east - s.east) < params_.route_lookahead)
    ++rejoin;
  route_from(follower_.target_index(), route_);
  route_from(rejoin, rejoin_route_);
  const Eigen::Vector3d rejoin_goal = rejoin_route_[1];

  if (status_.avoiding) {
    if (params_.model == ObstacleModel::Cylinder) {
      // The paper's: follow the avoided obstacle's updated cylinder, the nearest one within the
      // association distance.
      std::optional<std::size_t> same;
      double best = params_.association_distance;
      for (std::size_t i = 0; i < cylinders.size(); ++i) {
        const double d = (cylinders[i].centre - status_.obstacle->centre).norm();
        if (d <= best) best = d, same = i;
      }
      if (same) status_.obstacle = cylinders[*same];
    } else {
      grow(*status_.obstacle, cylinders, params_.association_distance, margin);
    }
    if (!route_blocked(*status_.obstacle, rejoin_route_, margin)) {
      status_ = AvoidanceStatus{};
      status_.message = "path to waypoint clear: resuming waypoint following";
      follower_.rejoin(rejoin, {s.north, s.east});
    }
  }
  if (!status_.avoiding) {
    std::optional<std::size_t> nearest;
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < cylinders.size(); ++i) {
      const std::optional<double> d = route_blocked(cylinders[i], route_, margin);
      if (d && *d < nearest_distance) nearest_distance = *d, nearest = i;
    }
    if (nearest && params_.horizon > 0 && nearest_distance > params_.horizon)
      nearest.reset();  // beyond the horizon: keep mapping
    if (nearest) {
      const Cylinder& c = cylinders[*nearest];
      status_ = AvoidanceStatus{};
      status_.avoiding = true;
      status_.obstacle = c;
      // Clockwise when the obstacle lies on the right of the path to the rejoining waypoint (or on
      // it).
      const Eigen::Vector2d path =
          Eigen::Vector2d(rejoin_goal.x() - here.x(), rejoin_goal.y() - here.y());
      const Eigen::Vector2d to_obstacle = c.centre - Eigen::Vector2d(here.x(), here.y());
      status_.direction = path.x() * to_obstacle.y() - path.y() * to_obstacle.x() >= 0 ? 1 : -1;
      // Can it still turn away? At full bank the vehicle turns about a centre one minimum turn
      // radius to the side it turns to (left for a clockwise orbit); that circle must pass the
      // cylinder.
      const double rho = model_.min_turn_radius(s.airspeed + model_.params().wind.norm());
      const double forward =
          to_obstacle.x() * std::cos(s.course) + to_obstacle.y() * std::sin(s.course);
      const double right =
          -to_obstacle.x() * std::sin(s.course) + to_obstacle.y() * std::cos(s.course);
      const double side = status_.direction > 0 ? right + rho : right - rho;
      status_.cannot_avoid = std::hypot(forward, side) < rho + c.radius;
    }
  }
  VehicleCommand nominal;
  TerrainGuard::Law law;
  if (!status_.avoiding) {
    nominal = follower_.command(s, airspeed);
    if (guard_.active())
      law = [follower = follower_, airspeed](const VehicleState& x) mutable {
        return follower.command(x, airspeed);
      };
  } else {
    const Cylinder& c = *status_.obstacle;
    const double wanted = c.radius + margin;
    const double min_radius = model_.min_turn_radius(s.airspeed + model_.params().wind.norm());
    status_.radius_raised = wanted < min_radius;
    status_.orbit_radius = std::max(wanted, min_radius);
    const double distance = (Eigen::Vector2d(s.north, s.east) - c.centre).norm();
    if (distance < c.radius) status_.cannot_avoid = true;  // inside the obstacle
    std::ostringstream m;
    m << "avoiding the cylinder at (" << c.centre.x() << ", " << c.centre.y() << "), radius "
      << c.radius << " m, " << (status_.direction > 0 ? "clockwise" : "counter-clockwise") << " at "
      << status_.orbit_radius << " m";
    if (status_.radius_raised) m << " (raised from " << wanted << " m to the minimum turn radius)";
    if (status_.cannot_avoid) m << "; too close to turn away in time: the vehicle may hit it";
    status_.message = m.str();
    nominal.course = orbit_.command(s, c.centre, status_.orbit_radius, status_.direction);
    nominal.altitude = target.altitude;
    nominal.airspeed = airspeed;
    if (guard_.active())
      law = [this, centre = c.centre, radius = status_.orbit_radius,
             direction = status_.direction](const VehicleState& x) {
        VehicleCommand c;
        c.course = orbit_.command(x, centre, radius, direction);
        return c;
      };
  }
  status_.climbing = false;
  status_.terrain_escape = false;
  status_.terrain.clear();
  if (!guard_.active()) return nominal;
  const TerrainDecision decision = guard_.guard(s, nominal, law);
  status_.climbing = decision.climbing;
  status_.terrain_escape = decision.turning;
  status_.terrain = decision.reason;
  if (decision.turning && !decision.clears) status_.cannot_avoid = true;
  return decision.command;
}

}  // namespace sightline
