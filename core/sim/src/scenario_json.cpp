// The scenario as JSON, key for key as in a scenario file (degrees where a key says so): JSON is
// YAML, so parse_scenario reads it back to the same scenario. Numbers are the shortest text that
// parses back to the same double; angles the shortest degrees that convert back to the same
// radians.
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "json_text.hpp"
#include "sightline/parameters.hpp"
#include "sightline/sim/scenario.hpp"
#include "yaml_fields.hpp"

namespace sightline::sim {
namespace {

// A small pretty-printing JSON writer: objects one key a line, lists of numbers on one line.
// Strings are escaped as the run files' are (json_text.hpp); numbers are the scenario file's
// shortest forms, so the JSON reads back as the same scenario.
class JsonWriter {
 public:
  JsonWriter& key(std::string_view k) {
    begin_value();
    string_literal(k);
    out_ += ": ";
    after_key_ = true;
    return *this;
  }
  JsonWriter& open(char bracket, bool one_line = false) {
    begin_value();
    out_ += bracket;
    const bool parent_inline = !stack_.empty() && stack_.back().one_line;
    stack_.push_back({bracket == '{' ? '}' : ']', one_line || parent_inline, true});
    return *this;
  }
  JsonWriter& close() {
    const Level level = stack_.back();
    stack_.pop_back();
    if (!level.empty && !level.one_line) newline();
    out_ += level.close;
    return *this;
  }
  JsonWriter& raw(const std::string& text) {
    begin_value();
    out_ += text;
    return *this;
  }
  JsonWriter& number(double v) { return raw(yaml::format_number(v)); }
  JsonWriter& degrees(double radians) { return raw(yaml::format_degrees(radians)); }
  JsonWriter& integer(long long v) { return raw(std::to_string(v)); }
  JsonWriter& boolean(bool b) { return raw(b ? "true" : "false"); }
  JsonWriter& null() { return raw("null"); }
  JsonWriter& string(std::string_view s) {
    begin_value();
    string_literal(s);
    return *this;
  }
  JsonWriter& numbers(std::span<const double> values) {
    open('[', true);
    for (double v : values) number(v);
    return close();
  }
  std::string str() const { return out_ + "\n"; }

 private:
  struct Level {
    char close;
    bool one_line, empty;
  };
  void newline() {
    out_ += '\n';
    out_.append(2 * stack_.size(), ' ');
  }
  void begin_value() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (stack_.empty()) return;
    Level& top = stack_.back();
    if (!top.empty) out_ += top.one_line ? ", " : ",";
    if (!top.one_line) newline();
    top.empty = false;
  }
  void string_literal(std::string_view s) { out_ += detail::json_string(s); }
  std::vector<Level> stack_;
  std::string out_;
  bool after_key_ = false;
};

void write_terrain(JsonWriter& w, const TerrainSpec& t) {
  w.key("terrain").open('{');
  switch (t.kind) {
    case TerrainSpec::Kind::Flat:
      w.key("kind").string("flat").key("altitude").number(t.altitude);
      break;
    case TerrainSpec::Kind::Heightmap: {
      const HeightmapGeometry& g = t.heightmap;
      w.key("kind").string("heightmap").key("path").string(t.path.string());
      w.key("origin_north").number(g.origin_north).key("origin_east").number(g.origin_east);
      w.key("cell_size").number(g.cell_size).key("height_scale").number(g.height_scale);
      w.key("height_offset").number(g.height_offset);
      break;
    }
    case TerrainSpec::Kind::Mesh:
      w.key("kind").string("mesh").key("path").string(t.path.string());
      break;
  }
  w.key("texture").string(texture_name(t.texture)).key("texture_scale").number(t.texture_scale);
  w.key("albedo").number(t.albedo).close();
}

void write_obstacles(JsonWriter& w, const std::vector<Obstacle>& obstacles) {
  w.key("obstacles").open('[');
  for (const Obstacle& o : obstacles) {
    w.open('{');
    const bool box = o.shape == Obstacle::Shape::Box;
    w.key("shape")
        .string(box ? "box" : "cylinder")
        .key("north")
        .number(o.north)
        .key("east")
        .number(o.east);
    if (box)
      w.key("size_north").number(o.size_north).key("size_east").number(o.size_east);
    else
      w.key("radius").number(o.radius);
    w.key("height").number(o.height).key("base");
    if (o.base)
      w.number(*o.base);
    else
      w.null();
    w.key("yaw_deg").degrees(o.yaw).key("texture").string(texture_name(o.texture));
    w.key("texture_scale").number(o.texture_scale).key("albedo").number(o.albedo).close();
  }
  w.close();
}

void write_camera(JsonWriter& w, const CameraSpec& spec) {
  const Camera& c = spec.camera;
  // The intrinsics, not fov_deg: they read back to the same bits.
  w.key("camera").open('{').key("width").integer(c.width).key("height").integer(c.height);
  w.key("fx").number(c.fx).key("fy").number(c.fy).key("cx").number(c.cx).key("cy").number(c.cy);
  w.key("distortion").numbers(c.distortion).key("frame_rate").number(spec.frame_rate);
  const Gimbal& g = spec.gimbal;
  w.key("gimbal")
      .open('{')
      .key("azimuth_deg")
      .degrees(g.azimuth)
      .key("elevation_deg")
      .degrees(g.elevation);
  w.key("offset")
      .numbers(std::vector<double>(g.offset.data(), g.offset.data() + 3))
      .close()
      .close();
}

void write_vehicle(JsonWriter& w, const VehicleSpec& v) {
  const VehicleParams& m = v.model;
  w.key("vehicle").open('{').key("airspeed").number(v.airspeed);
  w.key("start").open('{').key("north").number(v.start.north).key("east").number(v.start.east);
  w.key("altitude").number(v.start.altitude).key("course_deg").degrees(v.start.course);
  w.key("airspeed").number(v.start.airspeed).close();
  w.key("alpha_course").number(m.alpha_course).key("alpha_altitude").number(m.alpha_altitude);
  w.key("alpha_airspeed").number(m.alpha_airspeed).key("max_bank_deg").degrees(m.limits.max_bank);
  w.key("max_climb_rate")
      .number(m.limits.max_climb_rate)
      .key("min_airspeed")
      .number(m.limits.min_airspeed);
  w.key("max_airspeed").number(m.limits.max_airspeed);
  w.key("wind").numbers(std::vector<double>{m.wind.x(), m.wind.y()}).close();
}

void write_world(JsonWriter& w, const Scenario& s) {
  w.key("name")
      .string(s.name)
      .key("seed")
      .raw(std::to_string(s.seed))
      .key("duration_s")
      .number(s.duration);
  write_terrain(w, s.terrain);
  write_obstacles(w, s.obstacles);
  write_camera(w, s.camera);
  write_vehicle(w, s.vehicle);
  w.key("waypoints").open('[');
  for (const Waypoint& p : s.waypoints) w.numbers(std::vector<double>{p.north, p.east, p.altitude});
  w.close();
  w.key("telemetry_noise").open('{').key("position_m").number(s.telemetry.position_sigma);
  w.key("attitude_deg").degrees(s.telemetry.attitude_sigma).close();
  w.key("image_noise").open('{').key("sigma").number(s.image_noise.sigma).close();
  const Lighting& l = s.lighting;
  w.key("lighting")
      .open('{')
      .key("sun")
      .numbers(std::vector<double>(l.sun.data(), l.sun.data() + 3));
  w.key("ambient").number(l.ambient).key("sky").number(l.sky).close();
}

// Writes the fields of a parameter table (sightline/parameters.hpp) in its order, under their file
// keys and units (degrees for an angle).
struct ParameterWriter {
  JsonWriter& w;
  void operator()(const Parameter& p, double v) const {
    if (p.angle())
      w.key(p.key()).degrees(v);
    else
      w.key(p.key()).number(v);
  }
  void operator()(const Parameter& p, int v) const { w.key(p.key()).integer(v); }
  void operator()(const Parameter& p, bool v) const { w.key(p.key()).boolean(v); }
  template <class E>
  requires std::is_enum_v<E>
  void operator()(const Parameter& p, E v) const {
    w.key(p.key()).string(p.choices[static_cast<std::size_t>(v)]);
  }
};

void write_tracker(JsonWriter& w, const TrackerOptions& t) {
  const ParameterWriter write{w};
  w.key("tracking").open('{');
  visit_tracking_parameters(t, write);
  w.close();
  w.key("harris").open('{');
  visit_harris_parameters(t.harris, write);
  w.close();
  const FeatureOptions& f = t.features;
  w.key("features").open('{');
  visit_feature_parameters(f, write);
  w.key("roi");
  if (f.roi) {
    w.open('[', true)
        .integer(f.roi->x)
        .integer(f.roi->y)
        .integer(f.roi->width)
        .integer(f.roi->height)
        .close();
  } else {
    w.null();
  }
  visit_feature_weight_parameters(f, write);
  w.close();
}

void write_pipeline(JsonWriter& w, const PipelineSpec& p) {
  const ParameterWriter write{w};
  write_tracker(w, p.tracker);
  w.key("localization").open('{');
  visit_localization_parameters(p.localization, write);
  w.close();
  w.key("mapping").open('{');
  visit_mapping_parameters(p, write);
  w.close();
  w.key("avoidance").open('{');
  visit_avoidance_parameters(p.avoidance, write);
  w.key("orbit").open('{');
  visit_orbit_parameters(p.avoidance.orbit, write);
  w.close();
  w.key("path").open('{');
  visit_path_parameters(p.avoidance.path, write);
  w.close();
  w.close();
}

}  // namespace

std::string scenario_to_json(const Scenario& scenario) {
  JsonWriter w;
  w.open('{');
  write_world(w, scenario);
  write_pipeline(w, scenario.pipeline);
  w.close();
  return w.str();
}

}  // namespace sightline::sim
