// The scenario loader: the built-in default, scenarios/*.yaml, every kind of bad input (each error
// names the file, the line and the key path), --set overrides and the JSON round trip.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sightline/sim/scenario.hpp"

namespace sightline::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::filesystem::path kScenarios = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "scenarios";

Scenario parse(const std::string& yaml, std::vector<std::string> overrides = {},
               const std::filesystem::path& base_dir = {}) {
  return parse_scenario(yaml, "test.yaml", overrides, base_dir);
}

// Parses and expects a ScenarioError from `file` at `line` (0: none) for `key_path`, whose message
// contains `what`.
void expect_error(const std::string& yaml, const std::string& file, int line,
                  const std::string& key_path, const std::string& what,
                  std::vector<std::string> overrides = {},
                  const std::filesystem::path& base_dir = {}) {
  SCOPED_TRACE(yaml);
  try {
    parse(yaml, overrides, base_dir);
    ADD_FAILURE() << "no error for " << key_path;
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.file(), file) << message;
    EXPECT_EQ(e.line(), line) << message;
    EXPECT_EQ(e.key_path(), key_path) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
    const std::string prefix = line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
    if (!key_path.empty()) {
      EXPECT_NE(message.find(": " + key_path + ": "), std::string::npos) << message;
    }
  }
}

void expect_override_error(const std::string& override_text, const std::string& key_path,
                           const std::string& what) {
  expect_error("", "--set", 0, key_path, what, {override_text});
}

TEST(Scenario, DefaultIsThePapersExperiment) {
  const Scenario s = default_scenario();
  EXPECT_EQ(s.name, "paper");
  ASSERT_EQ(s.obstacles.size(), 1u);
  const Obstacle& b = s.obstacles[0];
  EXPECT_EQ(b.shape, Obstacle::Shape::Box);
  EXPECT_EQ(b.north, 0);
  EXPECT_EQ(b.east, 0);
  EXPECT_EQ(b.size_north, 80);
  EXPECT_EQ(b.size_east, 80);
  EXPECT_EQ(b.height, 60);
  EXPECT_FALSE(b.base);
  EXPECT_EQ(b.texture, Texture::Noise);
  EXPECT_EQ(s.terrain.kind, TerrainSpec::Kind::Flat);
  EXPECT_EQ(s.terrain.altitude, 0);
  EXPECT_EQ(s.terrain.texture, Texture::Plain);
  const Camera& c = s.camera.camera;
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_NEAR(2 * std::atan(0.5 * c.width / c.fx) * 180 / kPi, 60, 1e-12);
  EXPECT_EQ(c.fx, c.fy);
  EXPECT_TRUE(c.distortion.empty());
  EXPECT_EQ(s.camera.frame_rate, 30);
  EXPECT_EQ(s.camera.gimbal.azimuth, 0);
  EXPECT_EQ(s.camera.gimbal.elevation, 0);
  EXPECT_EQ(s.vehicle.start.north, 0);
  EXPECT_EQ(s.vehicle.start.east, -400);
  EXPECT_EQ(s.vehicle.start.altitude, 40);
  EXPECT_NEAR(s.vehicle.start.course, kPi / 2, 1e-15);
  EXPECT_EQ(s.vehicle.airspeed, 13);
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_EQ(s.waypoints[0].east, -400);
  EXPECT_EQ(s.waypoints[1].east, 600);
  EXPECT_EQ(s.waypoints[1].altitude, 40);
  EXPECT_EQ(s.telemetry.position_sigma, 0);
  EXPECT_EQ(s.telemetry.attitude_sigma, 0);
  EXPECT_EQ(s.image_noise.sigma, 1);
  EXPECT_EQ(s.duration, 120);
  EXPECT_EQ(s.seed, 1u);
  // The pipeline: the library's defaults.
  EXPECT_EQ(s.pipeline.tracker.tracking.template_size, TrackOptions{}.template_size);
  EXPECT_EQ(s.pipeline.tracker.target_count, TrackerOptions{}.target_count);
  EXPECT_EQ(s.pipeline.localization.pixel_sigma, LocalizationOptions{}.pixel_sigma);
  // ... except where the flight was tuned (scenarios/README.md says why).
  EXPECT_NEAR(s.pipeline.localization.min_parallax, 3 * kPi / 180, 1e-15);
  EXPECT_EQ(s.pipeline.localization.max_range, 120);
  EXPECT_EQ(s.pipeline.avoidance.safety_margin, 25);
  EXPECT_EQ(s.pipeline.min_cluster_size, 40);
  EXPECT_EQ(s.pipeline.avoidance.path.chi_inf, PathParams{}.chi_inf);
  EXPECT_EQ(s.vehicle.model.limits.max_bank, VehicleLimits{}.max_bank);
}

TEST(Scenario, PaperYamlIsTheDefault) {
  const Scenario file = load_scenario(kScenarios / "paper.yaml");
  const Scenario builtin = default_scenario();
  EXPECT_EQ(scenario_to_json(file), scenario_to_json(builtin));
  // Bit for bit where a conversion is involved (degrees, fov, the sun's normalisation).
  EXPECT_EQ(file.camera.camera.fx, builtin.camera.camera.fx);
  EXPECT_EQ(file.camera.camera.cx, builtin.camera.camera.cx);
  EXPECT_EQ(file.vehicle.start.course, builtin.vehicle.start.course);
  EXPECT_EQ(file.vehicle.model.limits.max_bank, builtin.vehicle.model.limits.max_bank);
  EXPECT_EQ(file.pipeline.localization.min_parallax, builtin.pipeline.localization.min_parallax);
  EXPECT_EQ(file.pipeline.localization.max_epipolar_error,
            builtin.pipeline.localization.max_epipolar_error);
  EXPECT_EQ(file.pipeline.avoidance.path.chi_inf, builtin.pipeline.avoidance.path.chi_inf);
  EXPECT_EQ(file.lighting.sun, builtin.lighting.sun);
  EXPECT_NE(file.source.find("paper.yaml"), std::string::npos);
}

TEST(Scenario, PaperShortYaml) {
  const Scenario s = load_scenario(kScenarios / "paper_short.yaml");
  EXPECT_EQ(s.name, "paper_short");
  EXPECT_EQ(s.camera.camera.width, 320);
  EXPECT_EQ(s.camera.camera.height, 240);
  EXPECT_EQ(s.camera.frame_rate, 15);
  EXPECT_EQ(s.camera.camera.fx, Camera::from_fov(320, 240, 60 * kPi / 180).fx);
  EXPECT_EQ(s.vehicle.start.east, -200);
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_EQ(s.waypoints[0].east, -200);
  EXPECT_EQ(s.waypoints[1].east, 500);
  EXPECT_EQ(s.duration, 75);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].height, 60);
}

TEST(Scenario, EmptyFileIsTheDefault) {
  EXPECT_EQ(scenario_to_json(parse("")), scenario_to_json(default_scenario()));
  EXPECT_EQ(scenario_to_json(parse("# nothing but a comment\n")),
            scenario_to_json(default_scenario()));
}

TEST(Scenario, FileValuesOverTheDefault) {
  const Scenario s = parse(
      "name: mine\nseed: 18446744073709551615\ncamera:\n  width: 320\n  height: 240\n"
      "waypoints:\n  - {north: 0, east: -100, altitude: 50}\n  - [10, 100, 60]\n"
      "obstacles:\n  - {shape: cylinder, north: 5, east: 6, radius: 20, height: 30, base: 2}\n"
      "vehicle:\n  max_bank_deg: 30\n  start: {course_deg: 45}\n");
  EXPECT_EQ(s.name, "mine");
  EXPECT_EQ(s.seed, 18446744073709551615ull);
  EXPECT_EQ(s.camera.camera.fx, Camera::from_fov(320, 240, 60 * kPi / 180).fx) << "the fov is kept";
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_EQ(s.waypoints[0].altitude, 50);
  EXPECT_EQ(s.waypoints[1].north, 10);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].shape, Obstacle::Shape::Cylinder);
  EXPECT_EQ(s.obstacles[0].radius, 20);
  EXPECT_EQ(s.obstacles[0].base, 2.0);
  EXPECT_EQ(s.vehicle.model.limits.max_bank, VehicleLimits{}.max_bank);
  EXPECT_EQ(s.vehicle.start.course, 45 * kPi / 180);
  EXPECT_EQ(s.vehicle.start.east, -400) << "the rest of start keeps its default";
  EXPECT_EQ(parse("obstacles: []\n").obstacles.size(), 0u);
}

TEST(Scenario, SunIsNormalised) {
  const Scenario s = parse("lighting:\n  sun: [0, 0, -2]\n");
  EXPECT_EQ(s.lighting.sun, Eigen::Vector3d(0, 0, -1));
  expect_error("lighting:\n  sun: [0, 0, 0]\n", "test.yaml", 2, "lighting.sun", "zero vector");
}

TEST(ScenarioErrors, SyntaxError) {
  expect_error("name: x\ncamera:\n  width: [1, 2\n  height: 3\n", "test.yaml", 4, "",
               "YAML syntax error");
  expect_error("name: x\n  bad indent: 1\n", "test.yaml", 2, "", "YAML syntax error");
}

TEST(ScenarioErrors, UnknownKey) {
  expect_error("name: x\nbogus: 1\n", "test.yaml", 2, "bogus", "unknown key");
  expect_error("camera:\n  width: 320\n  widht: 3\n", "test.yaml", 3, "camera.widht",
               "valid here: width, height");
  expect_error("avoidance:\n  orbit:\n    k: 1\n    alpha: 2\n", "test.yaml", 4,
               "avoidance.orbit.alpha", "unknown key");
  expect_error("tracking:\n  backend: simd\n", "test.yaml", 2, "tracking.backend", "unknown key");
  expect_error("obstacles:\n  - shape: box\n  - shape: box\n    colour: red\n", "test.yaml", 4,
               "obstacles[1].colour", "unknown key");
  expect_error("seed: 1\nseed: 2\n", "test.yaml", 2, "seed", "appears twice");
}

TEST(ScenarioErrors, WrongType) {
  expect_error("camera:\n  width: abc\n", "test.yaml", 2, "camera.width",
               "must be an integer, got 'abc'");
  expect_error("camera:\n  width: 320.5\n", "test.yaml", 2, "camera.width", "must be an integer");
  expect_error("duration_s: fast\n", "test.yaml", 1, "duration_s", "must be a number, got 'fast'");
  expect_error("tracking:\n  min_score: \"0.7\"\n", "test.yaml", 2, "tracking.min_score",
               "the string \"0.7\"");
  expect_error("obstacles:\n  north: 3\n", "test.yaml", 2, "obstacles",
               "must be a list, got a map");
  expect_error("camera: 5\n", "test.yaml", 1, "camera", "must be a map");
  expect_error("camera:\n  gimbal:\n    offset: [1, 2]\n", "test.yaml", 3, "camera.gimbal.offset",
               "exactly 3");
  expect_error("mapping:\n  terrain_floors: yes please\n", "test.yaml", 2, "mapping.terrain_floors",
               "true or false");
  expect_error("mapping:\n  linkage: ward\n", "test.yaml", 2, "mapping.linkage",
               "single, complete, average");
  expect_error("obstacles:\n  - texture: brick\n", "test.yaml", 2, "obstacles[0].texture",
               "noise, facade, plain");
  expect_error("waypoints:\n  - [0, 0, 40]\n  - hello\n", "test.yaml", 3, "waypoints[1]",
               "[north, east, altitude]");
  expect_error("seed: -1\n", "test.yaml", 1, "seed", "integer in [0, 2^64)");
  expect_error("[1, 2]\n", "test.yaml", 1, "", "a scenario is a map");
}

TEST(ScenarioErrors, AFlightOfMoreFramesThanItMayHave) {
  // 1e9 s at 30 frames/s overflowed the frame count's int and flew one frame, exit 0.
  expect_error("duration_s: 1e9\n", "test.yaml", 1, "duration_s",
               "makes 30000000000 frames, more than the 100000000 a flight may have");
  expect_error("camera:\n  frame_rate: 1e7\n", "test.yaml", 2, "camera.frame_rate",
               "more than the 100000000 a flight may have");
  EXPECT_NO_THROW(parse("duration_s: 3e6\ncamera:\n  frame_rate: 30\n"));  // 9e7 frames
}

TEST(ScenarioErrors, NonFinite) {
  expect_error("duration_s: .nan\n", "test.yaml", 1, "duration_s", "finite");
  expect_error("vehicle:\n  start:\n    north: -.inf\n", "test.yaml", 3, "vehicle.start.north",
               "finite");
  expect_error("image_noise:\n  sigma: 1e999\n", "test.yaml", 2, "image_noise.sigma",
               "out of the range");
}

TEST(ScenarioErrors, OutOfRange) {
  // The example of scenario.hpp: the second obstacle's size on line 12.
  const std::string two_obstacles =
      "name: two\n"           // 1
      "obstacles:\n"          // 2
      "  - shape: box\n"      // 3
      "    north: 0\n"        // 4
      "    east: 0\n"         // 5
      "    size_north: 80\n"  // 6
      "    size_east: 80\n"   // 7
      "    height: 60\n"      // 8
      "  - shape: box\n"      // 9
      "    north: 200\n"      // 10
      "    east: 0\n"         // 11
      "    size_north: -3\n"  // 12
      "    size_east: 10\n";  // 13
  expect_error(two_obstacles, "test.yaml", 12, "obstacles[1].size_north",
               "must be positive, got -3");
  expect_error("camera:\n  width: 0\n", "test.yaml", 2, "camera.width",
               "must be in [1, 65535], got 0");
  expect_error("camera:\n  fov_deg: 180\n", "test.yaml", 2, "camera.fov_deg", "in (0, 180)");
  expect_error("camera:\n  frame_rate: 0\n", "test.yaml", 2, "camera.frame_rate", "positive");
  expect_error("camera:\n  distortion: [0.1, 0.2, 0.3]\n", "test.yaml", 2, "camera.distortion",
               "0, 4, 5 or 8");
  expect_error("tracking:\n  template_size: 10\n", "test.yaml", 2, "tracking.template_size",
               "must be odd");
  expect_error("tracking:\n  min_score: 1.5\n", "test.yaml", 2, "tracking.min_score", "in [0, 1]");
  expect_error("harris:\n  block_size: 17\n", "test.yaml", 2, "harris.block_size", "[3, 15]");
  expect_error("lighting:\n  ambient: -0.1\n", "test.yaml", 2, "lighting.ambient", "in [0, 1]");
  expect_error("vehicle:\n  max_bank_deg: 90\n", "test.yaml", 2, "vehicle.max_bank_deg",
               "in (0, 90)");
  expect_error("vehicle:\n  airspeed: 30\n", "test.yaml", 2, "vehicle.airspeed",
               "[min_airspeed, max_airspeed]");
  expect_error("vehicle:\n  wind: [10, 0]\n", "test.yaml", 2, "vehicle.wind", "below min_airspeed");
  expect_error("localization:\n  min_range: 5\n  max_range: 2\n", "test.yaml", 3,
               "localization.max_range", "less than max_range");
  expect_error("localization:\n  min_observations: 10\ntracking:\n  max_history: 5\n", "test.yaml",
               2, "localization.min_observations", "must not exceed tracking.max_history");
  expect_error("features:\n  roi: [600, 0, 100, 100]\n", "test.yaml", 2, "features.roi",
               "inside the 640x480 image");
  expect_error("avoidance:\n  path:\n    chi_inf_deg: 0\n", "test.yaml", 3,
               "avoidance.path.chi_inf_deg", "in (0, 90]");
  expect_error("name: a/b\n", "test.yaml", 1, "name", "without /");
}

TEST(ScenarioErrors, ShapeAndCameraConflicts) {
  expect_error("obstacles:\n  - shape: box\n    radius: 3\n", "test.yaml", 3, "obstacles[0].radius",
               "is for a cylinder");
  expect_error("obstacles:\n  - shape: cylinder\n    radius: 3\n    size_east: 4\n", "test.yaml", 4,
               "obstacles[0].size_east", "is for a box");
  expect_error("obstacles:\n  - shape: cylinder\n    height: 3\n", "test.yaml", 2,
               "obstacles[0].radius", "a cylinder needs a radius");
  expect_error("camera:\n  fov_deg: 50\n  fx: 500\n  fy: 500\n  cx: 320\n  cy: 240\n", "test.yaml",
               2, "camera.fov_deg", "not both");
  expect_error("camera:\n  fx: 500\n", "test.yaml", 2, "camera.fy", "given together");
  expect_error("terrain:\n  altitude: 3\n  cell_size: 2\n", "test.yaml", 3, "terrain.cell_size",
               "only for kind heightmap");
}

TEST(ScenarioErrors, Waypoints) {
  expect_error("waypoints: []\n", "test.yaml", 1, "waypoints", "at least 2, got 0 entries");
  expect_error("waypoints:\n  - [0, 0, 40]\n", "test.yaml", 2, "waypoints",
               "at least 2, got 1 entry");
  expect_error("waypoints:\n  - [0, 0, 40]\n  - [0, 0, 60]\n", "test.yaml", 3, "waypoints[1]",
               "same north and east");
  expect_error("waypoints:\n  - [0, 0, 40]\n  - {north: 1, east: 2}\n", "test.yaml", 3,
               "waypoints[1].altitude", "missing");
}

TEST(ScenarioErrors, MissingTerrainFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "sightline_scenario_test";
  std::filesystem::create_directories(dir);
  const std::string yaml = "name: hills\nterrain:\n  kind: heightmap\n  path: missing.png\n";
  expect_error(yaml, "test.yaml", 4, "terrain.path", (dir / "missing.png").string(), {}, dir);
  expect_error("terrain:\n  kind: mesh\n", "test.yaml", 2, "terrain.path", "a mesh needs a file");
  expect_error("terrain:\n  kind: mesh\n  path: ground.stl\n", "test.yaml", 3, "terrain.path",
               ".obj or .ply");
  // Present, it is resolved against the scenario's folder.
  std::ofstream(dir / "hills.png") << "not really a PNG";
  const Scenario s =
      parse("terrain:\n  kind: heightmap\n  path: hills.png\n  cell_size: 5\n", {}, dir);
  EXPECT_EQ(s.terrain.path, dir / "hills.png");
  EXPECT_EQ(s.terrain.heightmap.cell_size, 5);
}

TEST(ScenarioErrors, LoadMissingFile) {
  try {
    load_scenario("/nonexistent/nowhere.yaml");
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/nowhere.yaml"), std::string::npos)
        << e.what();
  }
}

TEST(ScenarioOverrides, SetValues) {
  const std::vector<std::string> set = {
      "camera.width=320",       "camera.height=240",
      "obstacles[0].height=55", "waypoints=[[0,-300,40],[0,300,40]]",
      "tracking.min_score=0.7", "tracking.min_score=0.75",
      "vehicle.start.east=-300"};
  const Scenario s = parse("", set);
  EXPECT_EQ(s.camera.camera.width, 320);
  EXPECT_EQ(s.camera.camera.fx, Camera::from_fov(320, 240, 60 * kPi / 180).fx);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].height, 55);
  EXPECT_EQ(s.obstacles[0].size_north, 80) << "the rest of the built-in obstacle stays";
  EXPECT_EQ(s.waypoints[0].east, -300);
  EXPECT_EQ(s.pipeline.tracker.tracking.min_score, 0.75) << "the last override wins";
  EXPECT_EQ(s.vehicle.start.east, -300);
  EXPECT_EQ(s.vehicle.start.altitude, 40);
}

TEST(ScenarioOverrides, OverFileValuesAndAppend) {
  const std::string yaml =
      "camera:\n  width: 800\n  height: 600\nobstacles:\n  - {north: 10, height: 20}\n";
  const Scenario s =
      parse(yaml, {"camera.width=400", "obstacles[1].shape=cylinder", "obstacles[1].radius=7"});
  EXPECT_EQ(s.camera.camera.width, 400);
  EXPECT_EQ(s.camera.camera.height, 600);
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.obstacles[0].north, 10);
  EXPECT_EQ(s.obstacles[1].shape, Obstacle::Shape::Cylinder);
  EXPECT_EQ(s.obstacles[1].radius, 7);
}

TEST(ScenarioOverrides, BadOverrides) {
  expect_override_error("camera.width", "camera.width", "expected key.path=value");
  expect_override_error("camera.width=-5", "camera.width", "must be in [1, 65535], got -5");
  expect_override_error("camera.widht=5", "camera.widht", "unknown key");
  expect_override_error("obstacles[x].height=5", "obstacles[x].height", "bad key path");
  expect_override_error("obstacles[].height=5", "obstacles[].height", "bad key path");
  expect_override_error("obstacles[3].height=5", "obstacles[3]", "out of range");
  expect_override_error("camera..width=5", "camera..width", "bad key path");
  expect_override_error("camera.width.x=5", "camera.width", "must be an integer, got a map");
  expect_error("camera:\n  width: 3\n", "--set", 0, "camera.width.x", "camera.width is not a map",
               {"camera.width.x=5"});
  expect_override_error("camera[0]=5", "camera[0]", "camera is not a list");
  expect_override_error("waypoints=[[0,0,40]]", "waypoints", "at least 2");
  expect_override_error("tracking.min_score=[0.7", "tracking.min_score", "not valid YAML");
  // The built-in list an index addressed came from --set too.
  expect_override_error("obstacles[0].shape=cylinder", "obstacles[0].size_north", "is for a box");
  // Errors in the file stay the file's.
  expect_error("camera:\n  height: -1\n", "test.yaml", 2, "camera.height", "got -1",
               {"camera.width=320"});
}

TEST(ScenarioJson, RoundTripOfTheDefault) {
  const Scenario s = default_scenario();
  const std::string json = scenario_to_json(s);
  const Scenario back = parse_scenario(json, "summary.json");
  EXPECT_EQ(scenario_to_json(back), json);
  EXPECT_EQ(back.camera.camera.fx, s.camera.camera.fx);
  EXPECT_EQ(back.lighting.sun, s.lighting.sun);
  EXPECT_NE(json.find("\"max_bank_deg\": 30,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"course_deg\": 90,"), std::string::npos) << json;
}

TEST(ScenarioJson, RoundTripOfEverythingChanged) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "sightline_scenario_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ground.obj") << "v 0 0 0\n";
  const std::string yaml = R"(name: "all \"quoted\" things"
seed: 42
duration_s: 33.3
terrain: {kind: mesh, path: ground.obj, texture: facade, texture_scale: 3, albedo: 0.5}
obstacles:
  - {shape: cylinder, north: 1.25, east: -7, radius: 12.5, height: 33, base: -2, yaw_deg: 17, texture: plain,
     texture_scale: 2, albedo: 1}
  - {shape: box, north: 100, east: 0.1, size_north: 10, size_east: 20, height: 5, yaw_deg: -33.3}
camera: {width: 1024, height: 768, fx: 700.5, fy: 701.25, cx: 511.5, cy: 383.5,
         distortion: [-0.1, 0.01, 0.001, -0.002, 0.0003], frame_rate: 24,
         gimbal: {azimuth_deg: -10, elevation_deg: -20, offset: [0.1, 0, -0.05]}}
vehicle: {airspeed: 15, start: {north: 5, east: -500, altitude: 70, course_deg: 80, airspeed: 14},
          alpha_course: 2, alpha_altitude: 0.5, alpha_airspeed: 0.7, max_bank_deg: 35, max_climb_rate: 4,
          min_airspeed: 9, max_airspeed: 22, wind: [3, -2]}
waypoints: [[5, -500, 70], [0, 0, 60], [100, 400, 60]]
telemetry_noise: {position_m: 0.5, attitude_deg: 0.3}
image_noise: {sigma: 2.5}
lighting: {sun: [1, 2, -3], ambient: 0.2, sky: 180}
tracking: {template_size: 13, search_radius: 10, min_score: 0.7, max_residual: 0.002, subpixel: biquadratic,
           max_ambiguity: 0.6, max_forward_backward: 1.5, target_count: 120, max_history: 40}
harris: {block_size: 5, k: 0.05, border: replicate}
features: {min_distance: 6, min_strength: 1e-6, min_relative_strength: 0.02, margin: 16, roi: [10, 20, 800, 600],
           epipole_weight: 0.3}
localization: {min_parallax_deg: 2, min_observations: 4, max_rays: 10, two_ray: true, pixel_sigma: 0.7,
               max_epipolar_error_deg: 0.3, min_baseline: 1, min_range: 2, max_range: 800, map_max_age: 8}
mapping: {cluster_threshold: 10, linkage: average, min_cluster_size: 5, terrain_floors: false}
avoidance: {safety_margin: 20, association_distance: 25, orbit: {k: 0.04, kappa: 0.5, epsilon: 0.2},
            path: {chi_inf_deg: 45, k_path: 0.03}}
)";
  const Scenario s = parse(yaml, {}, dir);
  EXPECT_EQ(s.name, "all \"quoted\" things");
  EXPECT_EQ(s.terrain.kind, TerrainSpec::Kind::Mesh);
  EXPECT_EQ(s.camera.camera.distortion.size(), 5u);
  ASSERT_TRUE(s.pipeline.tracker.features.roi);
  EXPECT_EQ(s.pipeline.tracker.features.roi->width, 800);
  EXPECT_EQ(s.pipeline.linkage, Linkage::Average);
  EXPECT_TRUE(s.pipeline.localization.two_ray);
  const std::string json = scenario_to_json(s);
  const Scenario back = parse_scenario(json, "summary.json");
  EXPECT_EQ(scenario_to_json(back), json) << json;
  EXPECT_EQ(back.obstacles[1].yaw, s.obstacles[1].yaw);
  EXPECT_EQ(back.camera.gimbal.elevation, s.camera.gimbal.elevation);
  EXPECT_EQ(back.telemetry.attitude_sigma, s.telemetry.attitude_sigma);
  EXPECT_EQ(back.lighting.sun, s.lighting.sun);
  EXPECT_EQ(back.terrain.path, s.terrain.path);
  EXPECT_EQ(back.pipeline.localization.max_epipolar_error,
            s.pipeline.localization.max_epipolar_error);
}

}  // namespace
}  // namespace sightline::sim
