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
// is the same obstacle seen more fully, or one too close to it to fly between, at the height flown
// (NED `down`), its top the highest of theirs and its floor the lowest. It never shrinks: what was
// seen of the obstacle stays inside.
void grow(Cylinder& model, std::span<const Cylinder> cylinders, double down, double association,
          double margin) {
  constexpr int kRim = 32;  // points each circle is sampled at, for the enclosing circle's centre
  std::vector<Cylinder> parts = {model};
  for (const Cylinder& c : cylinders) {
    // Clutter on the ground below the flight (or anything above it) is not in the way: merged, a
    // chain of it grew a wall's model by 400 m (scenarios/encounters.yaml).
    if (!c.spans(down)) continue;
    // The same obstacle: its centre within the model (inflated by the association distance), or
    // so close that no orbit passes between them (their discs inflated by the margin overlap;
    // farther neighbours are the orbit's corridor check's, orbit_conflict); and not a cluster that
    // would more than double it in one step (a chain of stray points).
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

// The share of the avoided model's radius its centre must move past the path, to the other side,
// before the direction of the orbit is changed (so a model that grows about the path does not make
// the vehicle weave).
constexpr double kDirectionHysteresis = 0.25;

// The cycles in a row the route must be clear of the avoided obstacle before following resumes.
constexpr int kResumeCycles = 3;

}  // namespace

std::optional<std::size_t> AvoidanceManager::orbit_conflict(
    const VehicleState& state, const Cylinder& model, double radius, int direction,
    const Eigen::Vector3d& goal, std::span<const Cylinder> cylinders) const {
  constexpr double kStep = 0.5;  // seconds between predicted positions
  const double margin = params_.safety_margin;
  const double speed = std::max(state.airspeed - model_.params().wind.norm(), 1.0);
  // To the orbit, half round it, and 5 s more; a minute at most.
  const double to_orbit =
      std::max((state.position().head<2>() - model.centre).norm() - radius, 0.0);
  const double horizon = std::min((to_orbit + kPi * radius) / speed + 5.0, 60.0);
  VehicleState x = state;
  for (double t = kStep; t <= horizon + 1e-9; t += kStep) {
    VehicleCommand c;
    c.course = orbit_.command(x, model.centre, radius, direction);
    c.altitude = x.altitude;
    c.airspeed = x.airspeed;
    const Eigen::Vector3d from = x.position();
    x = model_.step(x, c, kStep);
    const Eigen::Vector3d to = x.position();
    std::optional<std::size_t> first;
    double first_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < cylinders.size(); ++i) {
      const Cylinder& other = cylinders[i];
      if ((other.centre - model.centre).norm() <= model.radius + params_.association_distance)
        continue;  // the model itself, seen again
      const auto crossing = path_crossing(other, from, to, margin);
      if (crossing && crossing->distance < first_distance && blocks_path(other, from, to, margin))
        first_distance = crossing->distance, first = i;
    }
    if (first) return first;
    if (!blocks_path(model, to, goal, margin)) return std::nullopt;  // round to the way on
  }
  return std::nullopt;
}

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
  // The route ahead: here, the waypoint `from`, and the legs after it to route_lookahead past it,
  // each waypoint at the vehicle's altitude or its own, the lower: a vehicle that climbed (over an
  // obstacle's top, or the terrain) comes back down to it, so the route above an obstacle is not
  // clear of it.
  const std::vector<Waypoint>& w = follower_.waypoints();
  const auto at = [&](const Waypoint& p) {
    return Eigen::Vector3d(p.north, p.east, -std::min(s.altitude, p.altitude));
  };
  const auto route_from = [&](std::size_t from, std::vector<Eigen::Vector3d>& route) {
    route.assign({here, at(w[from])});
    double beyond = 0;
    for (std::size_t i = from + 1; i < w.size() && beyond < params_.route_lookahead; ++i) {
      const Eigen::Vector3d next = at(w[i]);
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

  // Where an obstacle lies across the path to the rejoining waypoint: the signed distance of its
  // centre from the line to it, positive on the right.
  const Eigen::Vector2d to_goal = (rejoin_goal - here).head<2>();
  const auto lateral = [&](const Cylinder& c) {
    const Eigen::Vector2d to_c = c.centre - here.head<2>();
    const double n = to_goal.norm();
    return n > 0 ? (to_goal.x() * to_c.y() - to_goal.y() * to_c.x()) / n : 0.0;
  };
  // Can the vehicle still turn away that way? At full bank it turns about a centre one minimum
  // turn radius to the side it turns to (left for a clockwise orbit); that circle must pass the
  // cylinder.
  const double rho = model_.min_turn_radius(s.airspeed + model_.params().wind.norm());
  const auto can_turn_away = [&](int direction, const Cylinder& c) {
    const Eigen::Vector2d to_c = c.centre - here.head<2>();
    const double forward = to_c.x() * std::cos(s.course) + to_c.y() * std::sin(s.course);
    const double right = -to_c.x() * std::sin(s.course) + to_c.y() * std::cos(s.course);
    const double side = direction > 0 ? right + rho : right - rho;
    return std::hypot(forward, side) >= rho + c.radius;
  };
  // The orbit flown around a model: its radius with the margin, raised to the minimum turn radius.
  const auto orbit_radius = [&](const Cylinder& c) { return std::max(c.radius + margin, rho); };
  // Begins avoiding a cylinder: clockwise when it lies on the right of the path to the rejoining
  // waypoint (or on it), the way round its nearer edge, unless that orbit would enter another
  // obstacle and the other way round is clear and can be turned to.
  const auto begin = [&](const Cylinder& c) {
    status_ = AvoidanceStatus{};
    status_.avoiding = true;
    status_.episode = ++episodes_;
    clear_cycles_ = 0;
    status_.obstacle = c;
    status_.direction = lateral(c) >= 0 ? 1 : -1;
    const double r = orbit_radius(c);
    if (orbit_conflict(s, c, r, status_.direction, rejoin_goal, cylinders) &&
        !orbit_conflict(s, c, r, -status_.direction, rejoin_goal, cylinders) &&
        can_turn_away(-status_.direction, c))
      status_.direction = -status_.direction;
    status_.cannot_avoid = !can_turn_away(status_.direction, c);
    too_close_ = status_.cannot_avoid;
  };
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
      grow(*status_.obstacle, cylinders, here.z(), params_.association_distance, margin);
    }
    // Clear when neither the model nor any cylinder of the map within it (the parts it was grown
    // from, as seen now) stands in the way: the model's leaving rule alone let a part of it block
    // the route again in the same cycle, which then began a new avoidance every frame. The paper's
    // model is clear when its cylinder is.
    const Cylinder& model = *status_.obstacle;
    const bool grown = params_.model == ObstacleModel::Grown;
    const bool part_blocks =
        grown && std::any_of(cylinders.begin(), cylinders.end(), [&](const Cylinder& c) {
          return (c.centre - model.centre).norm() <= model.radius + params_.association_distance &&
                 route_blocked(c, rejoin_route_, margin).has_value();
        });
    // And clear for kResumeCycles cycles in a row: a cluster that flickers in and out of the map
    // at the obstacle's end made the vehicle resume and begin again every other frame.
    const bool clear = !part_blocks && !route_blocked(model, rejoin_route_, margin);
    clear_cycles_ = clear ? clear_cycles_ + 1 : 0;
    if (clear && clear_cycles_ >= kResumeCycles) {
      status_ = AvoidanceStatus{};
      status_.episode = episodes_;
      status_.message = "path to waypoint clear: resuming waypoint following";
      follower_.rejoin(rejoin, {s.north, s.east});
      route_ = rejoin_route_;  // the route ahead is now the rejoined one
    } else {
      // The model has grown: when its centre has moved over to the other side of the path, by
      // more than the hysteresis, the other way round is the shorter one, and it is taken if the
      // vehicle can still turn that way. The paper's model keeps the direction it began with.
      const Cylinder& c = *status_.obstacle;
      const double hysteresis = kDirectionHysteresis * c.radius;
      if (params_.model == ObstacleModel::Grown && status_.direction * lateral(c) < -hysteresis &&
          can_turn_away(-status_.direction, c)) {
        status_.direction = -status_.direction;
        ++status_.direction_changes;
      }
      // The orbit ahead against the rest of the map: when it would enter another obstacle, the
      // other way round is taken if it is clear and the vehicle can still turn that way; else that
      // obstacle is avoided instead, the way its own orbit is clear.
      const double r = orbit_radius(c);
      if (const auto other = orbit_conflict(s, c, r, status_.direction, rejoin_goal, cylinders)) {
        if (!orbit_conflict(s, c, r, -status_.direction, rejoin_goal, cylinders) &&
            can_turn_away(-status_.direction, c)) {
          status_.direction = -status_.direction;
          ++status_.direction_changes;
        } else {
          begin(cylinders[*other]);
        }
      }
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
      begin(cylinders[*nearest]);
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
    status_.radius_raised = wanted < rho;
    status_.orbit_radius = orbit_radius(c);
    const double distance = (Eigen::Vector2d(s.north, s.east) - c.centre).norm();
    if (distance < c.radius) status_.cannot_avoid = true;  // inside the obstacle
    std::ostringstream m;
    m << "avoiding the cylinder at (" << c.centre.x() << ", " << c.centre.y() << "), radius "
      << c.radius << " m, " << (status_.direction > 0 ? "clockwise" : "counter-clockwise") << " at "
      << status_.orbit_radius << " m";
    if (status_.radius_raised) m << " (raised from " << wanted << " m to the minimum turn radius)";
    nominal.course = orbit_.command(s, c.centre, status_.orbit_radius, status_.direction);
    nominal.altitude = target.altitude;
    if (status_.cannot_avoid) m << "; too close to turn away in time: the vehicle may hit it";
    if (too_close_) {
      // The escape from an obstacle found too close to turn away from: the orbit's turn at full
      // bank, and a climb toward the top plus the margin (under the ceiling) at the vehicle's full
      // rate, which an obstacle a little higher than the flight may be cleared by. (Not when the
      // vehicle is merely inside a grown model: a circle round a box holds open air.)
      const double over = std::min(-c.top + margin, params_.terrain.max_altitude);
      nominal.altitude = std::max(target.altitude, over);
      if (over > target.altitude) m << " (climbing to " << over << " m to clear its top)";
    }
    status_.message = m.str();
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
