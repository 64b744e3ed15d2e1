// The scenario loader: YAML over the built-in scenario, --set overrides, validation with located
// errors (scenarios/README.md documents every key). The JSON form is in scenario_json.cpp.
#include "sightline/sim/scenario.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "sightline/parameters.hpp"
#include "yaml_fields.hpp"

namespace sightline::sim {
namespace {

using yaml::Bounds;
using yaml::Field;
using yaml::kNonNegative;
using yaml::kPositive;
using yaml::kUnitInterval;
using yaml::Section;

std::string error_message(const std::string& file, int line, const std::string& key,
                          const std::string& what) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!key.empty()) m += key + ": ";
  return m + what;
}

Texture read_texture(const Field& f) {
  return yaml::choice<Texture>(
      f, {{"noise", Texture::Noise}, {"facade", Texture::Facade}, {"plain", Texture::Plain}});
}

// The horizontal field of view of a pinhole camera (for a new image size without a new fov_deg).
double horizontal_fov(const Camera& c) { return 2 * std::atan(0.5 * c.width / c.fx); }

void read_terrain(const Section& s, TerrainSpec& t, const std::filesystem::path& base_dir) {
  if (auto f = s.get("kind"))
    t.kind = yaml::choice<TerrainSpec::Kind>(*f, {{"flat", TerrainSpec::Kind::Flat},
                                                  {"heightmap", TerrainSpec::Kind::Heightmap},
                                                  {"mesh", TerrainSpec::Kind::Mesh}});
  const bool flat = t.kind == TerrainSpec::Kind::Flat,
             heightmap = t.kind == TerrainSpec::Kind::Heightmap;
  if (!flat && s.has("altitude"))
    s.fail("altitude", "is only for kind flat (a heightmap uses height_offset)");
  if (flat && s.has("path")) s.fail("path", "is only for kind heightmap or mesh");
  for (std::string_view key :
       {"origin_north", "origin_east", "cell_size", "height_scale", "height_offset"})
    if (!heightmap && s.has(key)) s.fail(key, "is only for kind heightmap");
  s.read("altitude", t.altitude);
  HeightmapGeometry& g = t.heightmap;
  s.read("origin_north", g.origin_north);
  s.read("origin_east", g.origin_east);
  s.read("cell_size", g.cell_size, kPositive);
  s.read("height_scale", g.height_scale);
  s.read("height_offset", g.height_offset);
  if (auto f = s.get("path")) {
    const std::filesystem::path p = yaml::text(*f);
    t.path = (p.is_relative() && !base_dir.empty() ? base_dir / p : p).lexically_normal();
  }
  if (flat) {
    t.path.clear();
  } else {
    if (t.path.empty())
      s.fail("path",
             std::string("missing: a ") + (heightmap ? "heightmap" : "mesh") + " needs a file");
    std::string ext = t.path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const bool ext_ok = heightmap ? ext == ".png" || ext == ".tif" || ext == ".tiff"
                                  : ext == ".obj" || ext == ".ply";
    if (!ext_ok)
      s.fail("path", (heightmap ? "a heightmap must be a .png or .tif file, got "
                                : "a mesh must be an .obj or .ply file, got ") +
                         t.path.string());
    std::error_code ec;
    if (!std::filesystem::is_regular_file(t.path, ec))
      s.fail("path", "no such file: " + t.path.string());
  }
  if (auto f = s.get("texture")) t.texture = read_texture(*f);
  s.read("texture_scale", t.texture_scale, kPositive);
  s.read("albedo", t.albedo, {0, 1, true, false});
}

Obstacle read_obstacle(const Field& field) {
  const Section s(field, {"shape", "north", "east", "size_north", "size_east", "radius", "height",
                          "base", "yaw_deg", "texture", "texture_scale", "albedo"});
  Obstacle o;
  if (auto f = s.get("shape"))
    o.shape = yaml::choice<Obstacle::Shape>(
        *f, {{"box", Obstacle::Shape::Box}, {"cylinder", Obstacle::Shape::Cylinder}});
  if (o.shape == Obstacle::Shape::Box && s.has("radius"))
    s.fail("radius", "is for a cylinder; a box has size_north and size_east");
  for (std::string_view key : {"size_north", "size_east"})
    if (o.shape == Obstacle::Shape::Cylinder && s.has(key))
      s.fail(key, "is for a box; a cylinder has a radius");
  if (o.shape == Obstacle::Shape::Cylinder && !s.has("radius"))
    s.fail("radius", "missing: a cylinder needs a radius");
  if (!s.self().node.IsMap()) s.self().fail("must be a map, got " + yaml::describe(s.self().node));
  s.read("north", o.north);
  s.read("east", o.east);
  s.read("size_north", o.size_north, kPositive);
  s.read("size_east", o.size_east, kPositive);
  s.read("radius", o.radius, kPositive);
  s.read("height", o.height, kPositive);
  if (auto f = s.get("base"); f && !f->node.IsNull()) o.base = yaml::number(*f);
  s.read_degrees("yaw_deg", o.yaw);
  if (auto f = s.get("texture")) o.texture = read_texture(*f);
  s.read("texture_scale", o.texture_scale, kPositive);
  s.read("albedo", o.albedo, {0, 1, true, false});
  return o;
}

void read_camera(const Section& s, CameraSpec& spec) {
  Camera& c = spec.camera;
  const bool intrinsics = s.has("fx") || s.has("fy") || s.has("cx") || s.has("cy");
  if (intrinsics && s.has("fov_deg"))
    s.fail("fov_deg", "give either fov_deg or fx, fy, cx, cy, not both");
  int width = c.width, height = c.height;
  s.read("width", width, 1, 65535);
  s.read("height", height, 1, 65535);
  if (intrinsics) {
    for (std::string_view key : {"fx", "fy", "cx", "cy"})
      if (!s.has(key))
        s.fail(key, "missing: fx, fy, cx and cy are given together (or fov_deg instead)");
    c.width = width;
    c.height = height;
    s.read("fx", c.fx, kPositive);
    s.read("fy", c.fy, kPositive);
    s.read("cx", c.cx);
    s.read("cy", c.cy);
  } else if (s.has("fov_deg") || width != c.width || height != c.height) {
    double fov = horizontal_fov(c);
    s.read_degrees("fov_deg", fov, {0, 180, true, true});
    std::vector<double> distortion = std::move(c.distortion);
    c = Camera::from_fov(width, height, fov);
    c.distortion = std::move(distortion);
  }
  if (auto f = s.get("distortion")) {
    c.distortion = yaml::numbers(*f, 0, 8);
    const std::size_t n = c.distortion.size();
    if (n != 0 && n != 4 && n != 5 && n != 8)
      f->fail("must have 0, 4, 5 or 8 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]]), got " +
              std::to_string(n));
  }
  s.read("frame_rate", spec.frame_rate, kPositive);
  const Section g(s.field("gimbal"), {"azimuth_deg", "elevation_deg", "offset"});
  g.read_degrees("azimuth_deg", spec.gimbal.azimuth, {-360, 360});
  g.read_degrees("elevation_deg", spec.gimbal.elevation, {-90, 90});
  if (auto f = g.get("offset")) spec.gimbal.offset = yaml::vector<3>(*f);
}

void read_vehicle(const Section& s, VehicleSpec& v) {
  s.read("airspeed", v.airspeed, kPositive);
  VehicleParams& m = v.model;
  s.read("alpha_course", m.alpha_course, kPositive);
  s.read("alpha_altitude", m.alpha_altitude, kPositive);
  s.read("alpha_airspeed", m.alpha_airspeed, kPositive);
  s.read_degrees("max_bank_deg", m.limits.max_bank, {0, 90, true, true});
  s.read("max_climb_rate", m.limits.max_climb_rate, kPositive);
  s.read("min_airspeed", m.limits.min_airspeed, kPositive);
  s.read("max_airspeed", m.limits.max_airspeed, kPositive);
  if (auto f = s.get("wind")) m.wind = yaml::vector<2>(*f);
  const VehicleLimits& l = m.limits;
  if (!(l.max_airspeed >= l.min_airspeed))
    s.fail(s.has("max_airspeed") ? "max_airspeed" : "min_airspeed",
           "min_airspeed must not exceed max_airspeed");
  if (!(v.airspeed >= l.min_airspeed && v.airspeed <= l.max_airspeed))
    s.fail("airspeed", "the commanded airspeed " + yaml::format_number(v.airspeed) +
                           " must lie within [min_airspeed, max_airspeed] = [" +
                           yaml::format_number(l.min_airspeed) + ", " +
                           yaml::format_number(l.max_airspeed) + "]");
  if (!(m.wind.norm() < l.min_airspeed))
    s.fail("wind", "the wind speed must be below min_airspeed (the vehicle must make headway)");
  const Section start(s.field("start"), {"north", "east", "altitude", "course_deg", "airspeed"});
  start.read("north", v.start.north);
  start.read("east", v.start.east);
  start.read("altitude", v.start.altitude);
  start.read_degrees("course_deg", v.start.course, {-360, 360});
  start.read("airspeed", v.start.airspeed, kPositive);
}

Waypoint read_waypoint(const Field& f) {
  if (f.node.IsSequence()) {
    const Eigen::Vector3d p = yaml::vector<3>(f);
    return {p.x(), p.y(), p.z()};
  }
  if (!f.node.IsMap())
    f.fail("must be [north, east, altitude] or a map with those keys, got " +
           yaml::describe(f.node));
  const Section s(f, {"north", "east", "altitude"});
  Waypoint w;
  for (std::string_view key : {"north", "east", "altitude"})
    if (!s.has(key)) s.fail(key, "missing: a waypoint needs north, east and altitude");
  s.read("north", w.north);
  s.read("east", w.east);
  s.read("altitude", w.altitude);
  return w;
}

std::vector<Waypoint> read_waypoints(const Field& field) {
  const std::vector<Field> entries = yaml::list(field, 2, std::numeric_limits<std::size_t>::max());
  std::vector<Waypoint> out;
  for (const Field& e : entries) {
    out.push_back(read_waypoint(e));
    if (out.size() > 1) {
      const Waypoint &a = out[out.size() - 2], &b = out.back();
      if (a.north == b.north && a.east == b.east)
        e.fail("has the same north and east as the waypoint before it (a leg needs a direction)");
    }
  }
  return out;
}

void read_lighting(const Section& s, Lighting& l) {
  if (auto f = s.get("sun")) {
    Eigen::Vector3d sun = yaml::vector<3>(*f);
    const double norm = sun.norm();
    if (!(norm > 0)) f->fail("must not be the zero vector");
    // Nearly unit vectors are kept as given, so the JSON form reads back to the same bits.
    if (std::abs(norm - 1) > 1e-12) sun = sun.normalized();
    l.sun = sun;
  }
  s.read("ambient", l.ambient, kUnitInterval);
  s.read("sky", l.sky, {0, 255});
}

// Reads the keys of a parameter table (sightline/parameters.hpp) that the section holds, each
// with its declared range (an angle from "<name>_deg", in degrees).
struct ParameterReader {
  const Section& section;

  static yaml::Bounds bounds(const ParameterRange& r) {
    return {r.low, r.high, r.low_open, r.high_open};
  }
  void operator()(const Parameter& p, double& field) const {
    if (p.angle())
      section.read_degrees(p.key(), field, bounds(p.range));
    else
      section.read(p.key(), field, bounds(p.range));
  }
  void operator()(const Parameter& p, int& field) const {
    section.read(p.key(), field, static_cast<int>(p.range.low), static_cast<int>(p.range.high));
    if (p.range.odd && field % 2 == 0)
      section.fail(p.key(), "must be odd, got " + std::to_string(field));
  }
  void operator()(const Parameter& p, bool& field) const { section.read(p.key(), field); }
  template <class E>
  requires std::is_enum_v<E>
  void operator()(const Parameter& p, E& field) const {
    const auto f = section.get(p.key());
    if (!f) return;
    const std::string name = yaml::text(*f);
    for (std::size_t i = 0; i < p.choices.size(); ++i)
      if (p.choices[i] == name) {
        field = static_cast<E>(i);
        return;
      }
    std::string names;
    for (std::string_view n : p.choices) names += (names.empty() ? "" : ", ") + std::string(n);
    f->fail("must be one of " + names + "; got '" + name + "'");
  }
};

// The keys of a section: its tables' and any others (`extra`).
class SectionKeys {
 public:
  template <class Table>
  SectionKeys& table(Table&& table) {
    table([this](const Parameter& p, const auto&) { names_.push_back(p.key()); });
    return *this;
  }
  SectionKeys& key(std::string_view key) {
    names_.emplace_back(key);
    return *this;
  }
  std::vector<std::string_view> views() const { return {names_.begin(), names_.end()}; }

 private:
  std::vector<std::string> names_;
};

void read_tracking(const Field& field, TrackerOptions& t) {
  const auto table = [&t](auto&& v) { visit_tracking_parameters(t, v); };
  const Section s(field, SectionKeys().table(table).views());
  table(ParameterReader{s});
}

void read_harris(const Field& field, HarrisOptions& h) {
  const auto table = [&h](auto&& v) { visit_harris_parameters(h, v); };
  const Section s(field, SectionKeys().table(table).views());
  table(ParameterReader{s});
}

void read_features(const Field& field, FeatureOptions& o, const Camera& camera) {
  const auto table = [&o](auto&& v) { visit_feature_parameters(o, v); };
  const auto weights = [&o](auto&& v) { visit_feature_weight_parameters(o, v); };
  const Section s(field, SectionKeys().table(table).key("roi").table(weights).views());
  table(ParameterReader{s});
  weights(ParameterReader{s});
  if (auto f = s.get("roi"); f && !f->node.IsNull()) {
    const std::vector<Field> v = yaml::list(*f, 4, 4);
    const int big = std::numeric_limits<int>::max();
    o.roi = Rect{yaml::integer(v[0], 0, big), yaml::integer(v[1], 0, big),
                 yaml::integer(v[2], 1, big), yaml::integer(v[3], 1, big)};
  } else if (f) {
    o.roi.reset();
  }
  if (o.roi && (o.roi->x + static_cast<long>(o.roi->width) > camera.width ||
                o.roi->y + static_cast<long>(o.roi->height) > camera.height))
    s.fail("roi", "[x, y, width, height] must lie inside the " + std::to_string(camera.width) +
                      "x" + std::to_string(camera.height) + " image");
}

void read_localization(const Field& field, LocalizationOptions& o) {
  const auto table = [&o](auto&& v) { visit_localization_parameters(o, v); };
  const Section s(field, SectionKeys().table(table).views());
  table(ParameterReader{s});
  if (!(o.max_range > o.min_range))
    s.fail(s.has("max_range") ? "max_range" : "min_range", "min_range must be less than max_range");
}

void read_mapping(const Field& field, PipelineSpec& p) {
  const auto table = [&p](auto&& v) { visit_mapping_parameters(p, v); };
  const Section s(field, SectionKeys().table(table).views());
  table(ParameterReader{s});
}

void read_avoidance(const Field& field, AvoidanceParams& a) {
  const auto table = [&a](auto&& v) { visit_avoidance_parameters(a, v); };
  const auto orbit_table = [&a](auto&& v) { visit_orbit_parameters(a.orbit, v); };
  const auto path_table = [&a](auto&& v) { visit_path_parameters(a.path, v); };
  const Section s(field, SectionKeys().table(table).key("orbit").key("path").views());
  table(ParameterReader{s});
  const Section orbit(s.field("orbit"), SectionKeys().table(orbit_table).views());
  orbit_table(ParameterReader{orbit});
  const Section path(s.field("path"), SectionKeys().table(path_table).views());
  path_table(ParameterReader{path});
}

// A key deep in the document for a check that involves several sections: its node where present,
// else the deepest section that is, with the full path.
Field locate(const Section& top, std::string_view section, std::string_view key) {
  const Field s = top.field(section);
  const std::string path = yaml::child_path(s.path, key);
  if (s.present() && s.node.IsMap() && s.node[std::string(key)].IsDefined())
    return {s.origin, s.node[std::string(key)], path};
  return {s.origin, s.present() ? s.node : top.self().node, path};
}

std::string read_name(const Field& f) {
  const std::string name = yaml::text(f);
  if (name.empty() || name == "." || name == ".." || name.find_first_of("/\\") != std::string::npos)
    f.fail("must be a non-empty name without / or \\ (it names the output folder), got '" + name +
           "'");
  for (char c : name)
    if (static_cast<unsigned char>(c) < 0x20) f.fail("must not contain control characters");
  return name;
}

// Checks that involve several sections.
void cross_check(const Section& top, const Scenario& s) {
  const double frames = std::ceil(s.duration * s.camera.frame_rate);
  if (!(frames <= kMaxFrames)) {
    const Field at = top.field("duration_s").present() ? top.field("duration_s")
                                                       : locate(top, "camera", "frame_rate");
    at.fail(yaml::format_number(s.duration) + " s at camera.frame_rate " +
            yaml::format_number(s.camera.frame_rate) + " /s makes " + yaml::format_number(frames) +
            " frames, more than the " + yaml::format_number(kMaxFrames) + " a flight may have");
  }
  if (s.pipeline.localization.min_observations > s.pipeline.tracker.max_history) {
    const bool in_localization = top.field("localization").present();
    const Field at = in_localization ? locate(top, "localization", "min_observations")
                                     : locate(top, "tracking", "max_history");
    at.fail("localization.min_observations (" +
            std::to_string(s.pipeline.localization.min_observations) +
            ") must not exceed tracking.max_history (" +
            std::to_string(s.pipeline.tracker.max_history) +
            "): a track keeps no more positions than that");
  }
}

Scenario convert(const YAML::Node& root, const yaml::Origin& origin,
                 const std::filesystem::path& base_dir) {
  const Section top({&origin, root, ""},
                    {"name", "seed", "duration_s", "terrain", "obstacles", "camera", "vehicle",
                     "waypoints", "telemetry_noise", "image_noise", "lighting", "tracking",
                     "harris", "features", "localization", "mapping", "avoidance"});
  Scenario s = default_scenario();
  if (auto f = top.get("name")) s.name = read_name(*f);
  if (auto f = top.get("seed")) s.seed = yaml::unsigned_integer(*f);
  top.read("duration_s", s.duration, kPositive);
  read_terrain(Section(top.field("terrain"),
                       {"kind", "altitude", "path", "origin_north", "origin_east", "cell_size",
                        "height_scale", "height_offset", "texture", "texture_scale", "albedo"}),
               s.terrain, base_dir);
  if (auto f = top.get("obstacles")) {
    s.obstacles.clear();
    for (const Field& e : yaml::list(*f, 0, std::numeric_limits<std::size_t>::max()))
      s.obstacles.push_back(read_obstacle(e));
  }
  read_camera(Section(top.field("camera"), {"width", "height", "fov_deg", "fx", "fy", "cx", "cy",
                                            "distortion", "frame_rate", "gimbal"}),
              s.camera);
  read_vehicle(Section(top.field("vehicle"),
                       {"airspeed", "start", "alpha_course", "alpha_altitude", "alpha_airspeed",
                        "max_bank_deg", "max_climb_rate", "min_airspeed", "max_airspeed", "wind"}),
               s.vehicle);
  if (auto f = top.get("waypoints")) s.waypoints = read_waypoints(*f);
  const Section telemetry(top.field("telemetry_noise"), {"position_m", "attitude_deg"});
  telemetry.read("position_m", s.telemetry.position_sigma, kNonNegative);
  telemetry.read_degrees("attitude_deg", s.telemetry.attitude_sigma, kNonNegative);
  const Section image_noise(top.field("image_noise"), {"sigma"});
  image_noise.read("sigma", s.image_noise.sigma, kNonNegative);
  read_lighting(Section(top.field("lighting"), {"sun", "ambient", "sky"}), s.lighting);
  PipelineSpec& p = s.pipeline;
  read_tracking(top.field("tracking"), p.tracker);
  read_harris(top.field("harris"), p.tracker.harris);
  read_features(top.field("features"), p.tracker.features, s.camera.camera);
  read_localization(top.field("localization"), p.localization);
  read_mapping(top.field("mapping"), p);
  read_avoidance(top.field("avoidance"), p.avoidance);
  cross_check(top, s);
  return s;
}

}  // namespace

ScenarioError::ScenarioError(std::string file, int line, std::string key_path,
                             const std::string& what)
    : Error(error_message(file, line, key_path, what)),
      file_(std::move(file)),
      key_path_(std::move(key_path)),
      line_(line) {}

Scenario default_scenario() {
  Scenario s;  // the struct defaults, then the paper's experiment (section V)
  s.name = "paper";
  Obstacle building;  // an 80 m square, 60 m tall textured box at the origin
  building.size_north = building.size_east = 80;
  building.height = 60;
  building.texture = Texture::Noise;
  s.obstacles = {building};
  s.camera.camera = Camera::from_fov(640, 480, yaml::deg_to_rad(60));
  s.camera.frame_rate = 30;
  // Eastward at 40 m, 13 m/s, from 400 m west of the building's centre, straight through its west
  // face.
  s.vehicle.start.north = 0;
  s.vehicle.start.east = -400;
  s.vehicle.start.altitude = 40;
  s.vehicle.start.course = yaml::deg_to_rad(90);
  s.vehicle.start.airspeed = 13;
  s.vehicle.airspeed = 13;
  // The final waypoint lies far beyond the building, so that the path resumed from the orbit of the
  // west face's cylinder passes the building's far corner with room to spare (the camera has seen
  // only that face: the cylinder cannot know how deep the building is).
  s.waypoints = {{0, -400, 40}, {0, 600, 40}};
  // A 25 m margin (the orbit is the cylinder's radius plus it) and clusters of at least 40 points,
  // so the first corner of the face to be localised does not set the turn before the face is
  // mapped, and stray points do not (paper_short.yaml's camera, with an eighth of the features,
  // takes 12).
  s.pipeline.avoidance.safety_margin = 25;
  s.pipeline.min_cluster_size = 40;
  // Localise with 3 degrees of parallax (about 3% range error at 640 px), within 5..120 m: the
  // obstacles that matter are near, and far ground at grazing angles is where the outliers came
  // from.
  s.pipeline.localization.min_parallax = yaml::deg_to_rad(3);
  s.pipeline.localization.min_range = 5;
  s.pipeline.localization.max_range = 120;
  // Features down to 1e-4 of the frame's strongest response (OpenCV's and the library's 0.01 is
  // 1e-2): an obstacle's silhouette against the sky answers the Harris measure 10^3-10^4 times more
  // strongly than its own surface texture (fourth power of contrast), and with 0.01 the tracker
  // found almost nothing on the face it was flying into (scenarios/encounters.yaml: 11 of 20
  // flights collided).
  s.pipeline.tracker.features.min_relative_strength = 1e-4;
  s.image_noise.sigma = 1.0;
  s.duration = 120;
  s.seed = 1;
  return s;
}

Scenario parse_scenario(std::string_view text, std::string_view source,
                        std::span<const std::string> overrides,
                        const std::filesystem::path& base_dir) {
  yaml::Origin origin{std::string(source)};
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(std::string(source), e.mark.is_null() ? 0 : e.mark.line + 1, "",
                        "YAML syntax error: " + e.msg);
  }
  if (root.IsDefined() && !root.IsNull() && !root.IsMap())
    origin.fail(
        root, "",
        "a scenario is a map of keys (name, camera, vehicle, ...), got " + yaml::describe(root));
  try {
    if (!overrides.empty()) {
      const YAML::Node defaults = YAML::Load(scenario_to_json(default_scenario()));
      for (const std::string& o : overrides) yaml::apply_override(root, o, defaults, origin);
    }
    Scenario s = convert(root, origin, base_dir);
    s.source = std::string(source);
    return s;
  } catch (const YAML::Exception& e) {  // not expected: the readers check types before they convert
    throw ScenarioError(std::string(source), e.mark.is_null() ? 0 : e.mark.line + 1, "", e.msg);
  }
}

Scenario load_scenario(const std::filesystem::path& path, std::span<const std::string> overrides) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ScenarioError(path.string(), 0, "", "no such scenario file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw ScenarioError(path.string(), 0, "", "cannot read the scenario file");
  return parse_scenario(text.str(), path.string(), overrides, path.parent_path());
}

}  // namespace sightline::sim
