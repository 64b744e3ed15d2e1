// The terrain guard (see terrain_guard.hpp): predicted tracks against the known terrain.
#include "sightline/guidance/terrain_guard.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "guidance/guidance_common.hpp"
#include "sightline/mapping/terrain.hpp"

namespace sightline {

using guidance_detail::finite_state;
using guidance_detail::kPi;
using guidance_detail::require;

namespace {

constexpr double kStep = 0.5;  // seconds between predicted samples
// A kinematic model climbs at its full rate at once; a real aircraft needs a moment to pitch up
// and loses airspeed doing it, so the guard counts on this share of the rate.
constexpr double kClimbShare = 0.8;
// The course changes tried in turn when the nominal track does not clear, smallest first; the
// last pair is a reversal either way (175 degrees, so the wrapped command turns the side meant).
constexpr std::array<double, 6> kTurnsDeg = {30, 60, 90, 120, 150, 175};

}  // namespace

TerrainGuard::TerrainGuard(const Terrain* terrain, VehicleModel model, TerrainGuardParams params)
    : terrain_(terrain), model_(std::move(model)), params_(params) {
  require(params.clearance >= 0 && std::isfinite(params.clearance),
          "TerrainGuard: clearance must be >= 0 metres, got " + std::to_string(params.clearance));
  require(std::isfinite(params.max_altitude),
          "TerrainGuard: max_altitude must be finite, got " + std::to_string(params.max_altitude));
  require(params.lookahead >= 0 && params.lookahead <= 600,
          "TerrainGuard: lookahead must be in [0, 600] seconds, got " +
              std::to_string(params.lookahead));
}

double TerrainGuard::lookahead(const VehicleState& s) const {
  if (params_.lookahead > 0) return params_.lookahead;
  // A full circle at full bank (two half turns: the time a reversal and its way back take), at the
  // fastest ground speed the wind allows, and 5 s to react.
  const double speed = s.airspeed + model_.params().wind.norm();
  const double radius = model_.min_turn_radius(speed);
  return 2 * kPi * radius / std::max(s.airspeed - model_.params().wind.norm(), 1.0) + 5.0;
}

TerrainCheck TerrainGuard::check(const VehicleState& state, const Law& law) const {
  require(finite_state(state), "TerrainGuard.check: the state has a NaN or infinite value");
  TerrainCheck out;
  out.margin = std::numeric_limits<double>::infinity();
  out.required_altitude = -std::numeric_limits<double>::infinity();
  if (!terrain_) return out;
  const double horizon = lookahead(state);
  const int samples = std::max(1, static_cast<int>(std::ceil(horizon / kStep)));
  // The track beside the predicted one counts too: the slant distance to a slope is what hits.
  const double side = std::max(params_.clearance, 5.0);
  std::vector<Eigen::Vector2d> probes;
  probes.reserve(3 * static_cast<std::size_t>(samples));
  out.track.reserve(static_cast<std::size_t>(samples));
  Law predict = law;  // a law may keep state (the follower's leg): each check starts afresh
  VehicleState x = state;
  for (int k = 0; k < samples; ++k) {
    VehicleCommand c = predict(x);
    c.altitude = x.altitude;  // horizontal prediction; the climb is accounted for below
    x = model_.step(x, c, kStep);
    out.track.push_back(x.position());
    const Eigen::Vector2d p(x.north, x.east), across(-std::sin(x.course), std::cos(x.course));
    for (const double offset : {0.0, side, -side}) {
      const Eigen::Vector2d q = p + offset * across;
      probes.emplace_back(std::clamp(q.x(), -kMaxTerrainCoordinate, kMaxTerrainCoordinate),
                          std::clamp(q.y(), -kMaxTerrainCoordinate, kMaxTerrainCoordinate));
    }
  }
  const std::vector<std::optional<double>> ground = terrain_->heights_at(probes);
  const double rate = kClimbShare * model_.params().limits.max_climb_rate;
  const double ceiling = std::max(state.altitude, params_.max_altitude);
  for (int k = 0; k < samples; ++k) {
    double highest = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < 3; ++j)
      if (const auto& g = ground[static_cast<std::size_t>(3 * k + j)])
        highest = std::max(highest, *g);
    if (!std::isfinite(highest)) continue;  // no known ground here
    const double t = (k + 1) * kStep;
    const double reach = std::min(ceiling, state.altitude + rate * t);
    const double margin = reach - highest - params_.clearance / 2;
    if (margin < 0 && out.violation_time < 0) out.violation_time = t;
    out.margin = std::min(out.margin, margin);
    out.required_altitude = std::max(out.required_altitude, highest + params_.clearance);
  }
  return out;
}

TerrainDecision TerrainGuard::guard(const VehicleState& s, const VehicleCommand& nominal,
                                    const Law& law) {
  TerrainDecision d;
  d.command = nominal;
  if (!terrain_) {
    d.margin = std::numeric_limits<double>::infinity();
    return d;
  }
  // Climb to the terrain ahead (never above the ceiling), whichever course is flown.
  const auto climb_over = [&](const TerrainCheck& c, VehicleCommand& command) {
    if (c.required_altitude > command.altitude) {
      command.altitude = std::min(c.required_altitude, std::max(params_.max_altitude, s.altitude));
      return command.altitude > nominal.altitude;
    }
    return false;
  };
  // Terrain wholly below both the vehicle and its command by the clearance cannot be reached
  // within the look ahead (the prediction is level): nothing to check.
  const double above =
      std::min(s.altitude, nominal.altitude) - params_.clearance - terrain_->highest_altitude();
  if (above >= 0 && !escape_course_) {
    d.margin = above + params_.clearance / 2;
    return d;
  }
  const TerrainCheck planned = check(s, law);
  // The nominal track is taken back once it clears with a quarter of the clearance to spare, so an
  // escape does not flicker on and off at the margin.
  const double release = escape_course_ ? params_.clearance / 4 : 0.0;
  if (planned.margin >= release) {
    escape_course_.reset();
    d.climbing = climb_over(planned, d.command);
    d.margin = planned.margin;
    if (d.climbing) {
      std::ostringstream m;
      m << "climbing to " << d.command.altitude << " m over the known terrain ahead";
      d.reason = m.str();
    }
    return d;
  }

  // The nominal track does not clear: a held escape if it still clears, else the smallest turn
  // whose track clears, else the one that stays highest.
  const auto fly_course = [](double course) {
    return [course](const VehicleState&) {
      VehicleCommand c;
      c.course = course;
      return c;
    };
  };
  struct Candidate {
    double course = 0, turn = 0;
    TerrainCheck check;
  };
  std::optional<Candidate> best;
  if (escape_course_) {
    Candidate held{*escape_course_, wrap_angle(*escape_course_ - s.course),
                   check(s, fly_course(*escape_course_))};
    if (held.check.margin >= 0) best = std::move(held);
  }
  if (!best) {
    for (const double deg : kTurnsDeg) {
      std::optional<Candidate> pair_best;
      for (const double sign : {1.0, -1.0}) {
        const double turn = sign * deg * kPi / 180;
        Candidate c{wrap_angle(s.course + turn), turn, check(s, fly_course(s.course + turn))};
        if (!pair_best || c.check.margin > pair_best->check.margin) pair_best = std::move(c);
      }
      if (!best || pair_best->check.margin > best->check.margin) best = std::move(pair_best);
      if (best->check.margin >= 0) break;  // the smallest turn that clears
    }
  }
  escape_course_ = best->course;
  d.turning = true;
  d.clears = best->check.margin >= 0;
  d.margin = best->check.margin;
  d.turn = best->turn;
  d.command.course = best->course;
  // Climb meanwhile to what the nominal track needs, so the way back over the terrain opens.
  TerrainCheck needed = best->check;
  needed.required_altitude = std::max(needed.required_altitude, planned.required_altitude);
  d.climbing = climb_over(needed, d.command);
  std::ostringstream m;
  m << "the known terrain ahead rises above what a climb reaches in time (in "
    << planned.violation_time << " s): ";
  if (d.clears)
    m << "turning " << std::abs(best->turn) * 180 / kPi << " deg "
      << (best->turn > 0 ? "right" : "left") << " to clear it";
  else
    m << "no turn or climb clears it; escaping " << (best->turn > 0 ? "right" : "left") << " by "
      << std::abs(best->turn) * 180 / kPi << " deg with " << -best->check.margin
      << " m too little clearance";
  d.reason = m.str();
  return d;
}

}  // namespace sightline
