// A simulated flight's scenario: the world (terrain, obstacles, light), the camera, the vehicle,
// its waypoints, the noise of its sensors, and every parameter of the pipeline. Loaded from YAML
// (scenarios/README.md documents each key); the defaults reproduce the reference paper's experiment
// (section V): an 80 m square textured building at the origin, approached head on from the west.
//
// Units inside are the library's (metres, radians, seconds); files use degrees where a key says so
// (`fov_deg`, `yaw_deg`, ...).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "sightline/geometry.hpp"
#include "sightline/guidance.hpp"
#include "sightline/localization.hpp"
#include "sightline/mapping.hpp"
#include "sightline/pipeline.hpp"
#include "sightline/terrain.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"

namespace sightline::sim {

// A bad scenario: the message reads "<file>:<line>: <key.path>: <what>", e.g.
// "paper.yaml:12: obstacles[1].size: must be positive, got -3". The CLI exits 2 on it.
class ScenarioError : public Error {
 public:
  ScenarioError(std::string file, int line, std::string key_path, const std::string& what);
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }  // 1-based; 0 when unknown
  const std::string& key_path() const noexcept { return key_path_; }

 private:
  std::string file_, key_path_;
  int line_;
};

// Surface textures, all solid (evaluated at the 3D hit point) and band-limited to the pixel
// footprint.
enum class Texture {
  Noise,   // multi-octave gradient noise: rich, non-repetitive detail at every range (the default)
  Facade,  // a regular grid of windows: repetitive, the paper's source of wrong correlations
  Plain,   // weak low-frequency mottling (ground)
};
std::string_view texture_name(Texture texture) noexcept;  // "noise", "facade", "plain"
std::optional<Texture> parse_texture(std::string_view name) noexcept;

struct Obstacle {
  enum class Shape { Box, Cylinder };
  Shape shape = Shape::Box;
  double north = 0, east = 0;              // centre of the footprint, metres
  double size_north = 80, size_east = 80;  // box footprint (before yaw); a cylinder uses radius
  double radius = 0;                       // cylinder
  double height = 40;                      // metres above its base
  std::optional<double>
      base;        // altitude of the bottom (up positive); none: the ground at the centre
  double yaw = 0;  // radians, rotation of a box about the vertical, clockwise from north
  Texture texture = Texture::Noise;
  double texture_scale = 4.0;  // metres: wavelength of the texture's coarsest octave / window pitch
  double albedo = 0.6;         // mean reflectance in (0, 1]
};

struct TerrainSpec {
  enum class Kind { Flat, Heightmap, Mesh };
  Kind kind = Kind::Flat;
  double altitude = 0;          // flat: up positive
  std::filesystem::path path;   // heightmap or mesh file, resolved against the scenario's folder
  HeightmapGeometry heightmap;  // where a heightmap lies
  Texture texture = Texture::Plain;
  double texture_scale = 8.0;
  double albedo = 0.35;
};

struct CameraSpec {
  Camera camera;           // intrinsics (from fov_deg or fx/fy/cx/cy) and distortion
  Gimbal gimbal;           // mounting on the body
  double frame_rate = 30;  // frames per second; the loop runs at this rate
};

struct VehicleSpec {
  VehicleParams model;   // bandwidths, limits, wind
  VehicleState start;    // position, course, airspeed (derived fields are recomputed)
  double airspeed = 13;  // commanded airspeed, m/s
};

struct TelemetryNoise {       // white Gaussian noise on what the pipeline is told (0: off)
  double position_sigma = 0;  // metres, each axis
  double attitude_sigma = 0;  // radians, each of yaw, pitch, roll
};

struct ImageNoise {
  double sigma = 1.0;  // grey levels, white Gaussian, before rounding to 8 bits
};

struct Lighting {
  Eigen::Vector3d sun =
      Eigen::Vector3d(-0.5, 0.3, -0.8).normalized();  // NED, unit, towards the sun
  double ambient = 0.35;  // fraction of light that reaches shaded faces, [0, 1]
  double sky = 200;       // grey level of the sky
};

// The pipeline's parameters are sightline::PipelineSpec (sightline/pipeline.hpp): the scenario's
// `pipeline:` section, the same for a simulated and a replayed flight.
using sightline::PipelineSpec;

struct Scenario {
  std::string name = "paper";         // used for the default output folder
  std::string source = "<built-in>";  // the file it came from
  TerrainSpec terrain;
  std::vector<Obstacle> obstacles;
  CameraSpec camera;
  VehicleSpec vehicle;
  std::vector<Waypoint> waypoints;
  TelemetryNoise telemetry;
  ImageNoise image_noise;
  Lighting lighting;
  PipelineSpec pipeline;
  double duration = 60;  // seconds of flight at most
  std::uint64_t seed = 1;
};

// The most frames a flight may have (duration x frame rate): 38 days at 30 frames/s. More was
// flown as one frame (the count overflowed an int); now it is an error naming duration_s.
inline constexpr double kMaxFrames = 1e8;

// The built-in scenario: the reference paper's experiment (scenarios/paper.yaml spells it out).
Scenario default_scenario();

// Reads a scenario file (YAML) over the defaults, then applies overrides "key.path=value" (the
// value is YAML: `camera.width=320`, `waypoints=[[0,-300,60],[0,300,60]]`,
// `obstacles[0].height=55`). Every problem is a ScenarioError naming the file, line and key path.
Scenario load_scenario(const std::filesystem::path& path,
                       std::span<const std::string> overrides = {});
// The same from YAML text; `source` names it in errors; relative paths resolve against base_dir.
Scenario parse_scenario(std::string_view yaml, std::string_view source,
                        std::span<const std::string> overrides = {},
                        const std::filesystem::path& base_dir = {});

// The scenario as JSON (every key, in the file's units), for summary.json: parse_scenario of it
// gives the same scenario back.
std::string scenario_to_json(const Scenario& scenario);

// The known ground the scenario's terrain describes (a flat plane, heightmap or mesh).
Terrain make_terrain(const Scenario& scenario);

// Horizontal distance (metres) from a point to an obstacle's footprint (0 inside it), and whether
// the point is within the obstacle's height range (between base and top).
double footprint_distance(const Obstacle& obstacle, const Eigen::Vector2d& north_east);
// The altitude of the obstacle's base and top (the base from the terrain when none is given).
double obstacle_base(const Obstacle& obstacle, const Terrain& terrain);

}  // namespace sightline::sim
