#include "scoring.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "json_text.hpp"
#include "run_files.hpp"
#include "sightline/guidance/vehicle_model.hpp"

namespace sightline::sim::detail {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// The paper's outlier rule, made relative: farther than max(5 m, 10% of the true range).
bool is_outlier(double error, double range) { return error > std::max(5.0, 0.1 * range); }

constexpr double kRangeBins[] = {0, 25, 50, 100, 200, 400, 1e9};

}  // namespace

Scorer::Scorer(const Scenario& scenario, const Terrain& terrain)
    : scenario_(scenario), terrain_(terrain) {
  for (const Obstacle& o : scenario.obstacles) {
    bases_.push_back(obstacle_base(o, terrain));
    tops_.push_back(bases_.back() + o.height);
  }
}

void Scorer::add_truth(int id, const Hit& hit) { truth_[id] = hit; }

void Scorer::count_lost(std::span<const LostTrack> lost) {
  for (const LostTrack& l : lost) {
    switch (l.status) {
      case TrackStatus::Ambiguous:
        ++rejections_.ambiguous;
        break;
      case TrackStatus::Inconsistent:
        ++rejections_.forward_backward;
        break;
      case TrackStatus::LowScore:
        ++rejections_.low_score;
        break;
      default:
        ++rejections_.other;
        break;
    }
  }
}

void Scorer::located(const LocatedFeature& f, int frame, const Eigen::Vector3d& camera) {
  const auto t = truth_.find(f.id);
  const double range =
      t != truth_.end() && t->second.object != kSky ? (t->second.point - camera).norm() : f.range;
  latest_[f.id] = {f, frame, range};
}

void Scorer::avoidance_began(double time, const AvoidanceStatus& s) {
  // A new avoidance while one is open hands over from it (to another obstacle in its way).
  if (!avoidances_.empty() && avoidances_.back().resumed < 0 && avoidances_.back().handed_over < 0)
    avoidances_.back().handed_over = time;
  FlightSummary::Avoidance a;
  a.began = time;
  a.direction = s.direction;
  a.orbit_radius = s.orbit_radius;
  a.cannot_avoid = s.cannot_avoid;
  avoidances_.push_back(a);
  avoided_.emplace_back();
}

void Scorer::avoidance_ended(double time) {
  if (!avoidances_.empty()) avoidances_.back().resumed = time;
}

void Scorer::avoided_cylinder(const Cylinder& c, std::span<const MapPoint> points,
                              std::span<const int> labels, double orbit_radius,
                              int direction_changes) {
  if (!avoidances_.empty()) {
    avoidances_.back().orbit_radius = orbit_radius;
    avoidances_.back().direction_changes = direction_changes;
  }
  // The features of this frame's cylinder with the same label, and their true points.
  std::vector<Eigen::Vector2d> truth_ne;
  double truth_top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (labels[i] != c.label) continue;
    const auto t = truth_.find(points[i].id);
    // Only the features whose truth is an obstacle's surface: one whose truth is the far ground (a
    // wrong correlation) is what a perfect estimate would not have put in this cluster.
    if (t == truth_.end() || t->second.object < 1) continue;
    truth_ne.emplace_back(t->second.point.x(), t->second.point.y());
    truth_top = std::max(truth_top, -t->second.point.z());
  }
  if (avoided_.empty()) return;
  auto& [estimate, truth_circle] = avoided_.back();
  const double bottom = c.floor ? -*c.floor : std::numeric_limits<double>::quiet_NaN();
  estimate.n += c.centre.x();
  estimate.e += c.centre.y();
  estimate.radius += c.radius;
  estimate.top += -c.top;
  estimate.bottom += bottom;
  ++estimate.frames;
  if (truth_ne.empty()) return;
  const Circle circle = minimum_enclosing_circle(truth_ne);
  truth_circle.n += circle.centre.x();
  truth_circle.e += circle.centre.y();
  truth_circle.radius += circle.radius;
  truth_circle.top += truth_top;
  truth_circle.bottom += bottom;
  ++truth_circle.frames;
}

void Scorer::view(const VehicleState& s, double dt) {
  const Camera& c = scenario_.camera.camera;
  const double half_fov = std::atan(0.5 * c.width / c.fx);
  const double looking = s.heading + scenario_.camera.gimbal.azimuth;
  if (std::abs(wrap_angle(s.course - looking)) > half_fov) outside_view_s_ += dt;
}

void Scorer::terrain_guard(const AvoidanceStatus& s, double dt) {
  if (s.terrain_escape)
    turn_s_ += dt;
  else if (s.climbing)
    climb_s_ += dt;
  const bool escaping = s.terrain_escape && s.cannot_avoid;
  if (escaping && !escaping_) ++escapes_;
  escaping_ = escaping;
}

Scorer::Clearance Scorer::clearance(const VehicleState& s, double time) {
  Clearance out;
  out.obstacle = std::numeric_limits<double>::infinity();
  int nearest = -1;
  for (std::size_t i = 0; i < scenario_.obstacles.size(); ++i) {
    if (s.altitude > tops_[i] || s.altitude < bases_[i]) continue;
    const double d = footprint_distance(scenario_.obstacles[i], {s.north, s.east});
    if (d < out.obstacle) out.obstacle = d, nearest = static_cast<int>(i);
  }
  out.ground = terrain_.height_at(s.north, s.east);
  // The slant distance: the nearest hit of rays straight down and at 0, 30 and 60 degrees below
  // the horizon on 12 azimuths (a sampled bound on the true nearest distance; exact over flat
  // ground, where the nearest point is straight below).
  std::vector<Ray> rays = {{s.position(), Eigen::Vector3d(0, 0, 1)}};
  for (int a = 0; a < 12; ++a)
    for (const double e_deg : {0.0, 30.0, 60.0}) {
      const double az = a * std::numbers::pi / 6, el = e_deg * std::numbers::pi / 180;
      rays.push_back({s.position(), Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                    std::cos(el) * std::sin(az), std::sin(el))});
    }
  out.slant = std::numeric_limits<double>::infinity();
  for (const double t : terrain_.raycast(rays)) out.slant = std::min(out.slant, t);
  if (out.ground) out.slant = std::min(out.slant, std::max(0.0, s.altitude - *out.ground));
  const bool hit_ground = out.ground && s.altitude <= *out.ground;
  if (!collision_ && (out.obstacle <= 0 || hit_ground)) {
    FlightSummary::Collision c;
    c.time = time;
    c.terrain = !(out.obstacle <= 0);
    c.obstacle = c.terrain ? -1 : nearest;
    c.north = s.north;
    c.east = s.east;
    c.altitude = s.altitude;
    collision_ = c;
  }
  min_clearance_ = std::min(min_clearance_, out.obstacle);
  if (out.ground) min_ground_ = std::min(min_ground_, s.altitude - *out.ground);
  min_slant_ = std::min(min_slant_, out.slant);
  return out;
}

FlightSummary Scorer::summary(int frames, double duration, bool reached) const {
  FlightSummary out;
  out.collided = collision_.has_value();
  out.collision = collision_;
  out.reached_final_waypoint = reached;
  out.min_clearance = min_clearance_;
  out.min_terrain_clearance = min_ground_;
  out.min_terrain_slant = min_slant_;
  out.terrain_climb_s = climb_s_;
  out.terrain_turn_s = turn_s_;
  out.terrain_escapes = escapes_;
  out.track_outside_view_s = outside_view_s_;
  out.frames = frames;
  out.duration = duration;
  out.rejections = rejections_;
  out.avoidances = avoidances_;
  std::vector<double> errors;
  std::vector<std::vector<double>> binned(std::size(kRangeBins) - 1);
  int outliers = 0;
  for (const auto& [id, l] : latest_) {
    const auto t = truth_.find(id);
    if (t == truth_.end() || t->second.object == kSky) continue;
    const double error = (l.feature.point - t->second.point).norm();
    errors.push_back(error);
    outliers += is_outlier(error, l.true_range);
    for (std::size_t b = 0; b + 1 < std::size(kRangeBins); ++b)
      if (l.true_range >= kRangeBins[b] && l.true_range < kRangeBins[b + 1])
        binned[b].push_back(error);
  }
  out.localized = static_cast<int>(errors.size());
  out.outlier_fraction = errors.empty() ? 0 : static_cast<double>(outliers) / errors.size();
  out.median_error = median(errors);
  for (std::size_t b = 0; b < binned.size(); ++b)
    if (!binned[b].empty())
      out.error_by_range.push_back({kRangeBins[b], kRangeBins[b + 1],
                                    static_cast<int>(binned[b].size()), median(binned[b])});
  const auto mean = [](const CylinderSums& s) {
    FlightSummary::CylinderEstimate c;
    c.center_n = s.n / s.frames;
    c.center_e = s.e / s.frames;
    c.radius = s.radius / s.frames;
    c.top = s.top / s.frames;
    c.bottom = s.bottom / s.frames;
    c.frames = s.frames;
    return c;
  };
  for (std::size_t i = 0; i < avoided_.size(); ++i) {
    const auto& [estimate, truth_circle] = avoided_[i];
    if (estimate.frames > 0) out.avoidances[i].cylinder = mean(estimate);
    if (truth_circle.frames > 0) out.avoidances[i].cylinder_truth = mean(truth_circle);
  }
  if (!out.avoidances.empty()) {
    out.cylinder = out.avoidances.front().cylinder;
    out.cylinder_truth = out.avoidances.front().cylinder_truth;
  }
  return out;
}

std::string Scorer::features_csv() const {
  CsvTable table({"id", "north", "east", "down", "true_north", "true_east", "true_down",
                  "true_object", "error", "range", "track_length", "observations", "frame"});
  for (const auto& [id, l] : latest_) {
    const auto t = truth_.find(id);
    const bool known = t != truth_.end() && t->second.object != kSky;
    const Eigen::Vector3d p = l.feature.point;
    const Eigen::Vector3d q =
        known ? t->second.point
              : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    const auto cell = [](double v) { return std::isfinite(v) ? number(v) : std::string(); };
    table.row({std::to_string(id), number(p.x()), number(p.y()), number(p.z()), cell(q.x()),
               cell(q.y()), cell(q.z()), std::to_string(known ? t->second.object : kSky),
               known ? number((p - q).norm()) : "", number(l.true_range),
               std::to_string(l.feature.track_length), std::to_string(l.feature.observations),
               std::to_string(l.frame)});
  }
  return table.text();
}

std::string Scorer::obstacles_csv() const {
  CsvTable table({"index", "shape", "north", "east", "size_north", "size_east", "radius", "yaw_deg",
                  "base", "top"});
  for (std::size_t i = 0; i < scenario_.obstacles.size(); ++i) {
    const Obstacle& o = scenario_.obstacles[i];
    const bool box = o.shape == Obstacle::Shape::Box;
    table.row({std::to_string(i), box ? "box" : "cylinder", number(o.north), number(o.east),
               box ? number(o.size_north) : "", box ? number(o.size_east) : "",
               box ? "" : number(o.radius), number(o.yaw * 180 / 3.14159265358979323846),
               number(bases_[i]), number(tops_[i])});
  }
  return table.text();
}

namespace {

std::string cylinder_json(const std::optional<FlightSummary::CylinderEstimate>& c, int indent = 2) {
  if (!c) return "null";
  JsonObject o;
  o.add("center_n", c->center_n)
      .add("center_e", c->center_e)
      .add("radius", c->radius)
      .add("top", c->top);
  o.add("bottom", c->bottom).add("frames", c->frames);
  return o.str(indent);
}

}  // namespace

std::string summary_json(const FlightSummary& s, const Scenario& scenario, const JsonObject& run,
                         const std::string& version) {
  JsonObject root;
  root.add("collided", s.collided).add("reached_final_waypoint", s.reached_final_waypoint);
  if (s.collision) {
    JsonObject c;
    c.add("time_s", s.collision->time)
        .add_string("with", s.collision->terrain ? "terrain" : "obstacle");
    if (!s.collision->terrain) c.add("obstacle", s.collision->obstacle);
    c.add("north", s.collision->north)
        .add("east", s.collision->east)
        .add("altitude", s.collision->altitude);
    root.add("collision", c.str(2));
  } else {
    root.add("collision", std::string_view("null"));
  }
  JsonObject terrain;
  terrain.add("vertical", s.min_terrain_clearance).add("slant", s.min_terrain_slant);
  JsonObject guard;
  guard.add("climbing_s", s.terrain_climb_s)
      .add("turning_s", s.terrain_turn_s)
      .add("escapes", s.terrain_escapes);
  root.add("min_clearance_m", s.min_clearance)
      .add("min_terrain_clearance_m", terrain.str(2))
      .add("terrain_guard", guard.str(2))
      .add("track_outside_view_s", s.track_outside_view_s)
      .add("frames", s.frames)
      .add("duration_s", s.duration);
  root.add("fps", s.fps);
  JsonObject stages;
  for (const auto& [name, ms] : s.stages_ms) stages.add(name, ms);
  root.add("stages_ms", stages.str(2));
  JsonObject features;
  features.add("localized", s.localized)
      .add("outlier_fraction", s.outlier_fraction)
      .add("median_error_m", s.median_error);
  std::vector<std::string> bins;
  for (const RangeBin& b : s.error_by_range) {
    JsonObject bin;
    bin.add("from_m", b.from)
        .add("to_m", b.to)
        .add("count", b.count)
        .add("median_error_m", b.median_error);
    bins.push_back(bin.str(6));
  }
  features.add("error_by_range", array(bins, true, 4));
  root.add("features", features.str(2));
  root.add("cylinder", cylinder_json(s.cylinder));
  root.add("cylinder_truth", cylinder_json(s.cylinder_truth));
  std::vector<std::string> avoidances;
  for (const auto& a : s.avoidances) {
    JsonObject o;
    o.add("began_s", a.began)
        .add("resumed_s", a.resumed >= 0 ? number(a.resumed) : std::string("null"));
    o.add("handed_over_s", a.handed_over >= 0 ? number(a.handed_over) : std::string("null"));
    o.add_string("direction", a.direction > 0 ? "clockwise" : "counter-clockwise")
        .add("direction_changes", a.direction_changes)
        .add("orbit_radius_m", a.orbit_radius)
        .add("cannot_avoid", a.cannot_avoid);
    o.add("cylinder", cylinder_json(a.cylinder, 6))
        .add("cylinder_truth", cylinder_json(a.cylinder_truth, 6));
    avoidances.push_back(o.str(4));
  }
  root.add("avoidance", array(avoidances, true, 2));
  JsonObject rejected;
  rejected.add("ambiguous", s.rejections.ambiguous)
      .add("forward_backward", s.rejections.forward_backward);
  rejected.add("epipolar", s.rejections.epipolar)
      .add("reprojection", s.rejections.reprojection)
      .add("low_score", s.rejections.low_score)
      .add("other_lost", s.rejections.other);
  root.add("rejections", rejected.str(2));
  root.add("run", run.str(2));
  root.add("seed", static_cast<double>(scenario.seed));
  root.add_string("version", version);
  root.add("scenario", scenario_to_json(scenario));
  return root.str() + "\n";
}

}  // namespace sightline::sim::detail
