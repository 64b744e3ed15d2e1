// The vehicle model, waypoint following, the sliding-mode orbit law and avoidance, in closed loop.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "guidance_test_support.hpp"

#include "sightline/guidance.hpp"
#include "sightline/types.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Angles, WrapIntoMinusPiToPi) {
  EXPECT_DOUBLE_EQ(wrap_angle(3 * kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.1 - 4 * kPi), -0.1, 1e-12);
}

TEST(VehicleModel, TurnsNoTighterThanItsBankLimitAndBanksIntoTheTurn) {
  const VehicleModel model;
  VehicleState s;
  s.airspeed = 13;
  VehicleCommand c{kPi / 2 * 0.999, 0, 13};
  double max_roll = 0;
  for (int i = 0; i < 400; ++i) {
    c.course = wrap_angle(s.course + 1.0);  // always ask for a hard right turn
    s = model.step(s, c, 0.05);
    max_roll = std::max(max_roll, s.roll);
  }
  // Steady turn: radius V^2 / (g tan 30 deg) = 29.8 m at 13 m/s; roll at the limit.
  const double expected = model.min_turn_radius(13);
  EXPECT_NEAR(expected, 29.8, 0.1);
  EXPECT_NEAR(s.ground_speed / s.course_rate, expected, 0.5);
  EXPECT_NEAR(max_roll, model.params().limits.max_bank, 1e-6);
}

TEST(VehicleModel, WindTriangleCrabsIntoACrosswind) {
  VehicleParams p;
  p.wind = Eigen::Vector2d(0, 4);  // from the west, blowing east
  const VehicleModel model(p);
  VehicleState s;
  s.course = 0;  // flying north over the ground
  for (int i = 0; i < 100; ++i) s = model.step(s, {0, 0, 13}, 0.1);
  EXPECT_NEAR(s.east, 0, 1e-6);                        // the ground track stays on the course
  EXPECT_NEAR(s.heading, -std::asin(4.0 / 13), 1e-6);  // nose into the wind
  EXPECT_NEAR(s.ground_speed, std::sqrt(13.0 * 13 - 16), 1e-6);
  EXPECT_NEAR(s.north, 10 * s.ground_speed, 1e-3);
}

TEST(VehicleModel, BadInputIsAClearError) {
  const VehicleModel model;
  VehicleState s;
  EXPECT_THROW(model.step(s, {0, 0, 13}, 0), Error);
  s.airspeed = 0;
  EXPECT_THROW(model.step(s, {0, 0, 13}, 0.1), Error);
  s.airspeed = 13;
  s.north = NAN;
  EXPECT_THROW(model.step(s, {0, 0, 13}, 0.1), Error);
  EXPECT_THROW(model.step(VehicleState{}, {NAN, 0, 13}, 0.1), Error);
  VehicleParams p;
  p.limits.max_bank = 0;
  EXPECT_THROW(VehicleModel{p}, Error);
  EXPECT_THROW(WaypointFollower({Waypoint{0, 0, 50}}), Error);
  EXPECT_THROW(OrbitController(OrbitParams{0.05, -1, 0.1, 1.5}), Error);
  OrbitController orbit;
  EXPECT_THROW(orbit.command(VehicleState{}, {100, 0}, 0, 1), Error);
  EXPECT_THROW(orbit.command(VehicleState{}, {100, 0}, 50, 2), Error);
}

TEST(WaypointFollowing, ConvergesOntoEachLegAndReachesTheLastWaypoint) {
  const VehicleModel model;
  WaypointFollower f({{0, 0, 50}, {400, 0, 50}, {400, 400, 60}, {0, 400, 60}});
  VehicleState s;
  s.east = -60;  // 60 m off the first leg
  s.course = 1.0;
  s.altitude = 40;
  double worst_late_offset = 0;
  for (int i = 0; i < 3000 && !f.finished(); ++i) {
    const VehicleCommand c = f.command(s, 13);
    ASSERT_TRUE(std::isfinite(c.course));
    s = model.step(s, c, 0.1);
    if (f.target_index() == 1 && s.north > 320 && s.north < 390)
      worst_late_offset = std::max(worst_late_offset, std::abs(s.east));
  }
  EXPECT_TRUE(f.finished());
  EXPECT_LT(worst_late_offset, 1.0);
  EXPECT_NEAR(s.altitude, 60, 1.0);
}

// Flies the orbit law from a state for `seconds`; returns the worst |delta - r| over the last third
// and the time the course error first entered the sliding band.
struct OrbitRun {
  double band_time = -1, late_error = 0, max_command_step = 0;
  bool clockwise = true;
};

OrbitRun fly_orbit(VehicleState s, const VehicleModel& model, const Eigen::Vector2d& centre,
                   double r, int c, double seconds) {
  OrbitParams p;
  p.alpha = model.params().alpha_course;
  const OrbitController orbit(p);
  OrbitRun run;
  const double dt = 0.05;
  const int steps = static_cast<int>(seconds / dt);
  double swept = 0, last_gamma = std::atan2(s.east - centre.y(), s.north - centre.x());
  for (int i = 0; i < steps; ++i) {
    const double chi_c = orbit.command(s, centre, r, c);
    EXPECT_TRUE(std::isfinite(chi_c));
    const double error =
        std::abs(wrap_angle(orbit.desired_course({s.north, s.east}, centre, r, c) - s.course));
    if (run.band_time < 0 && error <= p.epsilon) run.band_time = i * dt;
    s = model.step(s, {chi_c, s.altitude, s.airspeed}, dt);
    const double gamma = std::atan2(s.east - centre.y(), s.north - centre.x());
    swept += wrap_angle(gamma - last_gamma);
    last_gamma = gamma;
    if (i > 2 * steps / 3)
      run.late_error = std::max(run.late_error,
                                std::abs((Eigen::Vector2d(s.north, s.east) - centre).norm() - r));
  }
  run.clockwise = swept > 0;  // gamma increasing: clockwise seen from above (north up, east right)
  return run;
}

TEST(OrbitLaw, FromAnyStartReachesTheBandAndSettlesOnTheOrbit) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-kPi, kPi), unit(0, 1);
  const VehicleModel model;
  const Eigen::Vector2d centre(200, -100);
  for (int trial = 0; trial < 40; ++trial) {
    const double r = 40 + 60 * unit(rng);
    VehicleState s;
    const double start =
        trial % 4 == 0 ? 0.2 * r * unit(rng) : r * (0.5 + 4 * unit(rng));  // inside and outside
    const double bearing = angle(rng);
    s.north = centre.x() + start * std::cos(bearing);
    s.east = centre.y() + start * std::sin(bearing);
    s.course = angle(rng);
    const int c = trial % 2 ? 1 : -1;
    const OrbitRun run = fly_orbit(s, model, centre, r, c, 240);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " trial " << trial << " r " << r
                                      << " start " << start << " c " << c);
    EXPECT_GE(run.band_time, 0) << "the course error reached the sliding band";
    EXPECT_LT(run.late_error, 1.0) << "settled on the orbit";
    EXPECT_EQ(run.clockwise, c == 1);
  }
}

TEST(OrbitLaw, StaysCloseToTheOrbitInWind) {
  VehicleParams p;
  p.wind = Eigen::Vector2d(3, -2);  // 3.6 m/s
  const VehicleModel model(p);
  VehicleState s;
  s.north = -150;
  const OrbitRun run = fly_orbit(s, model, {0, 0}, 80, 1, 300);
  std::cout << "orbit error in a 3.6 m/s wind: " << run.late_error << " m\n";
  EXPECT_GE(run.band_time, 0);
  EXPECT_LT(run.late_error, 5.0);
}

// Closed loop: model + avoidance manager + known cylinders, from the first waypoint to the last.
struct Flight {
  bool reached = false;
  double min_clearance = 1e9;  // distance to the nearest cylinder's surface
  int direction_switches = 0;
  bool reported_unavoidable = false;
  std::vector<int> directions;
};

Flight fly(const std::vector<Cylinder>& obstacles, std::vector<Waypoint> waypoints,
           AvoidanceParams params = {}, VehicleState s = {}) {
  const VehicleModel model;
  AvoidanceManager manager(std::move(waypoints), model, params);
  Flight f;
  s.altitude = 50;
  int last_direction = 0;
  const Cylinder* last_obstacle = nullptr;
  for (int i = 0; i < 6000 && !manager.finished(); ++i) {
    const VehicleCommand c = manager.update(s, obstacles, 13);
    EXPECT_TRUE(std::isfinite(c.course) && std::isfinite(c.altitude));
    s = model.step(s, c, 0.1);
    const AvoidanceStatus& st = manager.status();
    if (st.cannot_avoid) f.reported_unavoidable = true;
    if (st.avoiding) {
      const Cylinder* now = nullptr;
      for (const Cylinder& o : obstacles)
        if ((o.centre - st.obstacle->centre).norm() < 1e-9) now = &o;
      if (now == last_obstacle && last_direction != 0 && st.direction != last_direction)
        ++f.direction_switches;
      if (now != last_obstacle) f.directions.push_back(st.direction);
      last_obstacle = now;
      last_direction = st.direction;
    }
    for (const Cylinder& o : obstacles)
      f.min_clearance = std::min(f.min_clearance,
                                 (Eigen::Vector2d(s.north, s.east) - o.centre).norm() - o.radius);
  }
  f.reached = manager.finished();
  return f;
}

using test::tower;

TEST(Avoidance, KnownObstaclesOnLeftAndRightOfThePath) {
  const std::vector<Waypoint> path = {{0, 0, 50}, {1000, 0, 50}};
  AvoidanceParams params;
  params.safety_margin = 15;
  for (double offset :
       {0.0, -12.0, 12.0}) {  // on, left of (west), right of (east) the northbound path
    const Flight f = fly({tower(500, offset, 25)}, path, params);
    SCOPED_TRACE(::testing::Message() << "obstacle offset " << offset);
    EXPECT_TRUE(f.reached);
    EXPECT_GE(f.min_clearance, params.safety_margin - 3.0);
    EXPECT_EQ(f.direction_switches, 0);
    ASSERT_EQ(f.directions.size(), 1u);
    EXPECT_EQ(f.directions[0], offset >= 0 ? 1 : -1);  // right or on the path: clockwise
    EXPECT_FALSE(f.reported_unavoidable);
  }
}

TEST(Avoidance, TwoObstaclesInARow) {
  const Flight f = fly({tower(400, 5, 20), tower(800, -8, 30)}, {{0, 0, 50}, {1300, 0, 50}});
  EXPECT_TRUE(f.reached);
  EXPECT_GE(f.min_clearance, 12.0);
  EXPECT_EQ(f.directions.size(), 2u);
  EXPECT_EQ(f.direction_switches, 0);
}

TEST(Avoidance, AnObstacleTooCloseToTurnAwayFromIsReported) {
  // 20 m ahead of the vehicle, 30 m wide: no turn of radius 30 m clears it.
  const Flight f = fly({tower(60, 0, 30)}, {{0, 0, 50}, {500, 0, 50}}, AvoidanceParams{}, [] {
    VehicleState s;
    s.north = 10;
    return s;
  }());
  EXPECT_TRUE(f.reported_unavoidable);
}

TEST(Avoidance, AnObstacleTooCloseToTurnAwayFromIsEscapedByClimbingTowardItsTop) {
  AvoidanceParams params;
  params.safety_margin = 15;
  const VehicleModel model;
  VehicleState s;
  s.north = 10;
  s.altitude = 50;
  Cylinder low = tower(60, 0, 30);
  low.top = -58;  // 8 m above the flight
  {
    AvoidanceManager manager({{0, 0, 50}, {500, 0, 50}}, model, params);
    const VehicleCommand c = manager.update(s, std::vector<Cylinder>{low}, 13);
    ASSERT_TRUE(manager.status().cannot_avoid);
    EXPECT_DOUBLE_EQ(c.altitude, 58 + params.safety_margin);
    EXPECT_NE(manager.status().message.find("climbing to 73 m"), std::string::npos);
  }
  // Under the ceiling.
  params.terrain.max_altitude = 60;
  AvoidanceManager capped({{0, 0, 50}, {500, 0, 50}}, model, params);
  EXPECT_DOUBLE_EQ(capped.update(s, std::vector<Cylinder>{low}, 13).altitude, 60);
  // With room to turn away, the altitude stays the waypoint's.
  s.north = -300;
  AvoidanceManager far({{-300, 0, 50}, {500, 0, 50}}, model, params);
  const VehicleCommand c = far.update(s, std::vector<Cylinder>{low}, 13);
  ASSERT_TRUE(far.status().avoiding);
  EXPECT_FALSE(far.status().cannot_avoid);
  EXPECT_DOUBLE_EQ(c.altitude, 50);
}

TEST(Avoidance, TightOrbitsAreRaisedToTheMinimumTurnRadius) {
  const VehicleModel model;
  AvoidanceParams params;
  params.safety_margin = 2;
  AvoidanceManager manager({{0, 0, 50}, {500, 0, 50}}, model, params);
  VehicleState s;
  s.altitude = 50;
  const std::vector<Cylinder> small = {tower(200, 0, 5)};
  manager.update(s, small, 13);
  ASSERT_TRUE(manager.status().avoiding);
  EXPECT_TRUE(manager.status().radius_raised);
  EXPECT_NEAR(manager.status().orbit_radius, model.min_turn_radius(13), 1e-9);
  EXPECT_NE(manager.status().message.find("minimum turn radius"), std::string::npos);
}

// The obstacle as the map sees it while the vehicle flies north from the origin: only `first` until
// the vehicle passes `north`, then `then` as well.
struct Seen {
  Cylinder first, then;
  double north = 0;
  std::vector<Cylinder> at(const VehicleState& s) const {
    return s.north < north ? std::vector<Cylinder>{first} : std::vector<Cylinder>{first, then};
  }
};

// Flies the seen obstacle from the origin to 1000 m north, recording the model and the direction.
struct GrownFlight {
  bool reached = false;
  double min_clearance = 1e9;  // to the surface of either part
  std::vector<double> radii;   // the model's radius, every cycle it is avoided
  std::vector<int> directions;
  int direction_changes = 0;
  bool held_everything = true;  // the model enclosed every part seen so far, every cycle
};

GrownFlight fly_seen(const Seen& seen, AvoidanceParams params) {
  const VehicleModel model;
  AvoidanceManager manager({{0, 0, 50}, {1000, 0, 50}}, model, params);
  VehicleState s;
  s.altitude = 50;
  GrownFlight f;
  for (int i = 0; i < 6000 && !manager.finished(); ++i) {
    const std::vector<Cylinder> map = seen.at(s);
    s = model.step(s, manager.update(s, map, 13), 0.1);
    const AvoidanceStatus& st = manager.status();
    if (st.avoiding) {
      f.radii.push_back(st.obstacle->radius);
      f.directions.push_back(st.direction);
      f.direction_changes = std::max(f.direction_changes, st.direction_changes);
      for (const Cylinder& part : map)
        if ((part.centre - st.obstacle->centre).norm() + part.radius > st.obstacle->radius + 1e-6)
          f.held_everything = false;
    }
    for (const Cylinder& part : {seen.first, seen.then})
      f.min_clearance = std::min(
          f.min_clearance, (Eigen::Vector2d(s.north, s.east) - part.centre).norm() - part.radius);
  }
  f.reached = manager.finished();
  return f;
}

TEST(Avoidance, TheGrownModelHoldsAllThatIsSeenOfTheObstacleAndNeverShrinks) {
  // A wall's near end is seen first, right of the path; from 60 m north the map holds the rest of
  // it too, reaching 70 m to the left.
  const Seen wall{tower(300, 8, 10), tower(300, -30, 40), 60};
  AvoidanceParams params;
  params.safety_margin = 15;
  const GrownFlight f = fly_seen(wall, params);
  EXPECT_TRUE(f.reached);
  EXPECT_TRUE(f.held_everything);
  ASSERT_FALSE(f.radii.empty());
  EXPECT_NEAR(f.radii.front(), 10, 1e-9);
  EXPECT_GT(f.radii.back(), 40);  // grown to the whole wall
  EXPECT_TRUE(std::is_sorted(f.radii.begin(), f.radii.end()));
  EXPECT_GE(f.min_clearance, params.safety_margin - 3.0);
}

TEST(Avoidance, TheGrownModelTakesNothingBelowTheFlight) {
  // The clutter a map holds on the ground (a cluster 3 m high) beside the avoided tower is not in
  // the way at 50 m: the model stays the tower's. (Taken in, a chain of it grew a wall's model by
  // 400 m and the vehicle orbited it until the run's time ran out.)
  Cylinder clutter = tower(300, -30, 40);
  clutter.top = -3;
  AvoidanceParams params;
  params.safety_margin = 15;
  const GrownFlight f = fly_seen({tower(300, 8, 10), clutter, 60}, params);
  ASSERT_FALSE(f.radii.empty());
  EXPECT_NEAR(*std::max_element(f.radii.begin(), f.radii.end()), 10, 1e-9);
  EXPECT_TRUE(f.reached);
}

TEST(Avoidance, TheDirectionTurnsOnceToTheShorterWayAsTheModelGrowsAcrossThePath) {
  // First seen right of the path, the wall turns out to lie mostly left of it: clockwise (round
  // its left end) at first, then counter-clockwise round the right end, the shorter way, once.
  const Seen wall{tower(300, 8, 10), tower(300, -30, 40), 60};
  AvoidanceParams params;
  params.safety_margin = 15;
  const GrownFlight f = fly_seen(wall, params);
  ASSERT_FALSE(f.directions.empty());
  EXPECT_EQ(f.directions.front(), 1);
  EXPECT_EQ(f.directions.back(), -1);
  EXPECT_EQ(f.direction_changes, 1);
  EXPECT_TRUE(f.reached);
  EXPECT_GE(f.min_clearance, params.safety_margin - 3.0);

  // The paper's model keeps the direction it began with (it avoids the near end, then the rest as
  // another obstacle).
  params.model = ObstacleModel::Cylinder;
  const GrownFlight paper = fly_seen(wall, params);
  ASSERT_FALSE(paper.directions.empty());
  EXPECT_EQ(paper.direction_changes, 0);
}

TEST(Avoidance, AnOrbitThatWouldEnterAnotherObstacleGoesTheOtherWay) {
  // A tower just right of the path is flown round clockwise, by its left; but a second one stands
  // ahead on the left, in the way of that detour and too far from the first to be the same
  // obstacle. The right is clear: the vehicle goes that way, and clears both.
  const std::vector<Cylinder> towers = {tower(400, 3, 20), tower(330, -45, 12)};
  AvoidanceParams params;
  params.safety_margin = 15;
  const VehicleModel model;
  AvoidanceManager manager({{0, 0, 50}, {1000, 0, 50}}, model, params);
  VehicleState s;
  s.altitude = 50;
  double clearance = 1e9;
  std::vector<int> directions;
  for (int i = 0; i < 6000 && !manager.finished(); ++i) {
    s = model.step(s, manager.update(s, towers, 13), 0.1);
    if (manager.status().avoiding) directions.push_back(manager.status().direction);
    for (const Cylinder& t : towers)
      clearance =
          std::min(clearance, (Eigen::Vector2d(s.north, s.east) - t.centre).norm() - t.radius);
  }
  EXPECT_TRUE(manager.finished());
  ASSERT_FALSE(directions.empty());
  EXPECT_EQ(directions.front(), -1);
  EXPECT_GE(clearance, params.safety_margin - 3.0);
}

}  // namespace
}  // namespace sightline
