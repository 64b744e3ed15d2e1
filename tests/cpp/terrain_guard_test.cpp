// The known terrain in the planner (TerrainGuard, through the AvoidanceManager) and routes of any
// waypoint density: closed loops of the vehicle model over heightmap terrain built here.
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "guidance_test_support.hpp"

#include "sightline/guidance.hpp"
#include "sightline/mapping/terrain.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

// A heightmap 10 m a cell over north -600..2000, east -1300..1300 (row 0 the northern edge).
Terrain heightmap(const std::function<double(double north, double east)>& altitude) {
  constexpr double kCell = 10, kNorth = 2000, kWest = -1300;
  cv::Mat values(261, 261, CV_64FC1);
  for (int r = 0; r < values.rows; ++r)
    for (int c = 0; c < values.cols; ++c)
      values.at<double>(r, c) = altitude(kNorth - r * kCell, kWest + c * kCell);
  HeightmapGeometry g;
  g.origin_north = kNorth;
  g.origin_east = kWest;
  g.cell_size = kCell;
  return Terrain::from_heightmap(values, g);
}

// A ridge across the northbound path: a Gaussian of sigma 30 m, crest at `north`, `height` high.
Terrain ridge(double north, double height) {
  return heightmap([=](double n, double) {
    return height * std::exp(-(n - north) * (n - north) / (2 * 30.0 * 30.0));
  });
}

struct TerrainFlight {
  bool reached = false;
  double min_height = 1e9;  // the least altitude above the terrain straight below
  double max_altitude = -1e9, final_altitude = 0;
  bool turned = false, climbed = false, cannot_avoid = false;
  std::string last_reason, turn_reason;  // the guard's last account, and its last of a turn
  int target_passed = 0;                 // the highest target index seen
};

TerrainFlight fly_over(const Terrain& terrain, std::vector<Waypoint> path,
                       std::vector<Cylinder> cylinders = {}, AvoidanceParams params = {},
                       int steps = 4000) {
  const VehicleModel model;
  AvoidanceManager manager(std::move(path), model, params, &terrain);
  VehicleState s;
  s.altitude = 40;
  TerrainFlight f;
  for (int i = 0; i < steps && !manager.finished(); ++i) {
    const VehicleCommand c = manager.update(s, cylinders, 13);
    const AvoidanceStatus& st = manager.status();
    f.turned |= st.terrain_escape;
    f.climbed |= st.climbing;
    f.cannot_avoid |= st.cannot_avoid;
    if (!st.terrain.empty()) f.last_reason = st.terrain;
    if (st.terrain_escape) f.turn_reason = st.terrain;
    f.target_passed =
        std::max(f.target_passed, static_cast<int>(manager.follower().target_index()));
    s = model.step(s, c, 0.1);
    if (const auto g = terrain.height_at(s.north, s.east))
      f.min_height = std::min(f.min_height, s.altitude - *g);
    f.max_altitude = std::max(f.max_altitude, s.altitude);
  }
  f.reached = manager.finished();
  f.final_altitude = s.altitude;
  return f;
}

const std::vector<Waypoint> kNorthbound = {{0, 0, 40}, {1200, 0, 40}};

using test::tower;

TEST(TerrainGuard, ClimbsOverARidgeItCanOutClimbAndComesBackDown) {
  // 60 m high, 600 m ahead: 46 s away at 13 m/s, where a climb at 80% of 3 m/s makes 110 m.
  const Terrain terrain = ridge(600, 60);
  const TerrainFlight f = fly_over(terrain, kNorthbound);
  EXPECT_TRUE(f.reached);
  EXPECT_TRUE(f.climbed);
  EXPECT_FALSE(f.turned) << f.last_reason;
  EXPECT_FALSE(f.cannot_avoid);
  EXPECT_GE(f.max_altitude, 60 + 15 - 1.0);  // the crest and the clearance
  EXPECT_GE(f.min_height, AvoidanceParams{}.terrain.clearance / 2);
  EXPECT_NEAR(f.final_altitude, 40, 1.0);  // back to the path's altitude beyond it
}

TEST(TerrainGuard, TurnsAwayFromARidgeTooCloseToOutClimbThenCrossesIt) {
  // 70 m high, 160 m ahead: the climb (45 m at 2.4 m/s: 19 s, 240 m) does not make it in time.
  const Terrain terrain = ridge(160, 70);
  const TerrainFlight f = fly_over(terrain, kNorthbound);
  EXPECT_TRUE(f.turned);
  EXPECT_NE(f.turn_reason.find("turning"), std::string::npos) << f.turn_reason;
  EXPECT_FALSE(f.cannot_avoid) << f.turn_reason;
  EXPECT_TRUE(f.reached);
  EXPECT_GE(f.min_height, 5.0);
}

TEST(TerrainGuard, WhenNothingClearsItEscapesAndSaysSo) {
  // A bowl: the ground rises 3 m per metre from 60 m out, all round, under a 100 m ceiling.
  const Terrain terrain =
      heightmap([](double n, double e) { return std::max(0.0, 3 * (std::hypot(n, e) - 60)); });
  AvoidanceParams params;
  params.terrain.max_altitude = 100;
  const TerrainFlight f = fly_over(terrain, kNorthbound, {}, params, 60);
  EXPECT_TRUE(f.turned);
  EXPECT_TRUE(f.cannot_avoid);
  EXPECT_NE(f.turn_reason.find("no turn or climb clears it"), std::string::npos) << f.turn_reason;
  EXPECT_LE(f.max_altitude, 100 + 1e-9);  // never above the ceiling
}

TEST(TerrainGuard, GroundWellBelowChangesNoCommand) {
  // Flat ground 20 m below the path: the commands are bit for bit those without terrain, over a
  // whole flight around a tower.
  const Terrain terrain = Terrain::flat(20);
  const std::vector<Cylinder> towers = {tower(400, 5, 25)};
  const VehicleModel model;
  AvoidanceManager with(kNorthbound, model, {}, &terrain), without(kNorthbound, model, {});
  VehicleState s;
  s.altitude = 40;
  int compared = 0;
  for (int i = 0; i < 3000 && !without.finished(); ++i, ++compared) {
    const VehicleCommand a = with.update(s, towers, 13), b = without.update(s, towers, 13);
    ASSERT_EQ(a.course, b.course) << "step " << i;
    ASSERT_EQ(a.altitude, b.altitude) << "step " << i;
    s = model.step(s, b, 0.1);
  }
  EXPECT_GT(compared, 500);
  EXPECT_TRUE(without.finished());
}

TEST(TerrainGuard, ChecksAPredictedTrackAgainstTheTerrain) {
  const Terrain plane = Terrain::flat(10);
  const VehicleModel model;
  TerrainGuard guard(&plane, model, {});
  VehicleState s;
  s.altitude = 40;
  s = model.derive(s, {0, 40, 13});
  const TerrainCheck c = guard.check(s, [](const VehicleState&) { return VehicleCommand{}; });
  // Level northbound: the least margin is at the first sample, 0.5 s ahead.
  const double rate = 0.8 * model.params().limits.max_climb_rate;
  EXPECT_NEAR(c.margin, 40 + rate * 0.5 - 10 - 7.5, 1e-6);
  EXPECT_NEAR(c.required_altitude, 25, 1e-6);
  EXPECT_EQ(c.violation_time, -1);
  const double full_turn = 2 * std::numbers::pi * model.min_turn_radius(13) / 13 + 5;
  EXPECT_NEAR(guard.lookahead(s), full_turn, 1e-9);
  ASSERT_EQ(c.track.size(), static_cast<std::size_t>(std::ceil(full_turn / 0.5)));
  EXPECT_NEAR(c.track.back().x(), 13 * 0.5 * c.track.size(), 1e-6);  // 13 m/s north
  // Without terrain, nothing to clear.
  const TerrainGuard blind(nullptr, model, {});
  EXPECT_TRUE(
      std::isinf(blind.check(s, [](const VehicleState&) { return VehicleCommand{}; }).margin));
}

TEST(TerrainGuard, BadParametersAreClearErrors) {
  const Terrain plane = Terrain::flat(0);
  const auto message = [&](TerrainGuardParams p) {
    try {
      TerrainGuard(&plane, VehicleModel{}, p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({-1, 500, 0}).find("clearance"), std::string::npos);
  EXPECT_NE(message({15, std::nan(""), 0}).find("max_altitude"), std::string::npos);
  EXPECT_NE(message({15, 500, 700}).find("lookahead"), std::string::npos);
  EXPECT_EQ(message({15, 500, 0}), "");
}

// Routes of any density: the same northbound line as 1, 12 or 1200 legs, a tower on it.
std::vector<Waypoint> legs(int count) {
  std::vector<Waypoint> w;
  for (int i = 0; i <= count; ++i) w.push_back({1200.0 * i / count, 0, 40});
  return w;
}

TEST(Route, ManyShortLegsAvoidAsTheSingleLegDoes) {
  const Terrain ground = Terrain::flat(0);
  const Cylinder obstacle = tower(500, 4, 30);
  AvoidanceParams params;
  params.safety_margin = 20;
  std::vector<double> clearances;
  for (const int count : {1, 12, 1200}) {
    SCOPED_TRACE(::testing::Message() << count << " legs");
    const VehicleModel model;
    AvoidanceManager manager(legs(count), model, params, &ground);
    VehicleState s;
    s.altitude = 40;
    double clearance = 1e9;
    int avoidances = 0;
    bool was = false;
    for (int i = 0; i < 4000 && !manager.finished(); ++i) {
      const std::vector<Cylinder> seen = {obstacle};
      s = model.step(s, manager.update(s, seen, 13), 0.1);
      clearance = std::min(
          clearance, (Eigen::Vector2d(s.north, s.east) - obstacle.centre).norm() - obstacle.radius);
      avoidances += manager.status().avoiding && !was;
      was = manager.status().avoiding;
    }
    EXPECT_TRUE(manager.finished());
    EXPECT_EQ(avoidances, 1);
    EXPECT_GE(clearance, params.safety_margin - 3);
    clearances.push_back(clearance);
  }
  EXPECT_NEAR(clearances[1], clearances[0], 3.0);
  EXPECT_NEAR(clearances[2], clearances[0], 3.0);
}

TEST(Route, AWaypointOvertakenDuringADetourIsSkipped) {
  // The second waypoint lies inside the tower's inflated circle: flying round, the vehicle passes
  // its half plane, and following resumes toward the waypoint after it.
  const Cylinder obstacle = tower(500, 0, 30);
  const std::vector<Waypoint> path = {{0, 0, 40}, {505, 10, 40}, {1200, 0, 40}};
  const VehicleModel model;
  AvoidanceManager manager(path, model, {});
  VehicleState s;
  s.altitude = 40;
  double clearance = 1e9;
  for (int i = 0; i < 4000 && !manager.finished(); ++i) {
    const std::vector<Cylinder> seen = {obstacle};
    s = model.step(s, manager.update(s, seen, 13), 0.1);
    clearance = std::min(
        clearance, (Eigen::Vector2d(s.north, s.east) - obstacle.centre).norm() - obstacle.radius);
  }
  EXPECT_TRUE(manager.finished());
  EXPECT_GE(clearance, AvoidanceParams{}.safety_margin - 3);
}

TEST(Route, RejoiningAWaypointBehindTheTargetIsAnError) {
  WaypointFollower f(legs(4));
  f.advance({700, 0});  // past waypoints 1 and 2: target 3
  EXPECT_EQ(f.target_index(), 3u);
  EXPECT_THROW(f.rejoin(2, {700, 0}), Error);
  EXPECT_THROW(f.rejoin(5, {700, 0}), Error);
  f.rejoin(4, {700, 0});
  EXPECT_EQ(f.target_index(), 4u);
}

}  // namespace
}  // namespace sightline
