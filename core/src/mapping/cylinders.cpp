// Minimum enclosing circles, bounding cylinders, cylinder-path crossings and the feature map.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "sightline/mapping.hpp"
#include "sightline/terrain.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

constexpr double kSlack = 1e-12;  // relative: points on the circle up to rounding count as inside

bool inside(const Circle& c, const Eigen::Vector2d& p) {
  return (p - c.centre).norm() <= c.radius * (1 + kSlack) + kSlack;
}

Circle from_two(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return {0.5 * (a + b), 0.5 * (a - b).norm()};
}

Circle from_three(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-300) {  // collinear: the circle on the farthest pair
    Circle best = from_two(a, b);
    for (const Circle& k : {from_two(a, c), from_two(b, c)})
      if (k.radius > best.radius) best = k;
    return best;
  }
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Eigen::Vector2d offset((ac.y() * ab2 - ab.y() * ac2) / d,
                               (ab.x() * ac2 - ac.x() * ab2) / d);
  return {a + offset, offset.norm()};
}

}  // namespace

Circle minimum_enclosing_circle(std::span<const Eigen::Vector2d> input) {
  if (input.empty()) throw Error("minimum_enclosing_circle: no points");
  for (const auto& p : input)
    if (!in_map_domain(p))
      throw Error("minimum_enclosing_circle: a point is not finite or lies beyond +-1e9 m");
  std::vector<Eigen::Vector2d> p(input.begin(), input.end());
  std::shuffle(p.begin(), p.end(),
               std::mt19937(12345));  // expected O(n); fixed seed: deterministic
  Circle c{p[0], 0};
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (inside(c, p[i])) continue;
    c = {p[i], 0};
    for (std::size_t j = 0; j < i; ++j) {
      if (inside(c, p[j])) continue;
      c = from_two(p[i], p[j]);
      for (std::size_t k = 0; k < j; ++k)
        if (!inside(c, p[k])) c = from_three(p[i], p[j], p[k]);
    }
  }
  return c;
}

void Cylinder::validate() const {
  if (!centre.allFinite())
    throw Error("Cylinder: centre must be finite, got (" + std::to_string(centre.x()) + ", " +
                std::to_string(centre.y()) + ")");
  if (!(radius >= 0) || !std::isfinite(radius))
    throw Error("Cylinder: radius must be finite and >= 0, got " + std::to_string(radius));
  if (!std::isfinite(top)) throw Error("Cylinder: top must be finite, got " + std::to_string(top));
  if (floor && !std::isfinite(*floor))
    throw Error("Cylinder: floor must be finite or None, got " + std::to_string(*floor));
  if (count < 0) throw Error("Cylinder: count must be >= 0, got " + std::to_string(count));
}

void MapPoint::validate() const {
  if (!position.allFinite())
    throw Error("MapPoint: position must be finite, got (" + std::to_string(position.x()) + ", " +
                std::to_string(position.y()) + ", " + std::to_string(position.z()) + ")");
  if (!covariance.allFinite()) throw Error("MapPoint: covariance must be finite");
  if (!std::isfinite(last_seen))
    throw Error("MapPoint: last_seen must be finite, got " + std::to_string(last_seen));
}

std::vector<Cylinder> bounding_cylinders(std::span<const Eigen::Vector3d> points,
                                         std::span<const int> labels, const Terrain* terrain) {
  if (points.size() != labels.size()) {
    throw Error("bounding_cylinders: points and labels differ in length (" +
                std::to_string(points.size()) + " and " + std::to_string(labels.size()) + ")");
  }
  std::map<int, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!in_map_domain(points[i]))
      throw Error("bounding_cylinders: point " + std::to_string(i) +
                  " is not finite or lies beyond +-1e9 m");
    if (labels[i] >= 0) members[labels[i]].push_back(i);
  }
  std::vector<Cylinder> out;
  for (const auto& [label, idx] : members) {
    std::vector<Eigen::Vector2d> horizontal;
    Cylinder c;
    c.label = label;
    c.count = static_cast<int>(idx.size());
    c.top = std::numeric_limits<double>::infinity();
    for (std::size_t i : idx) {
      horizontal.emplace_back(points[i].x(), points[i].y());
      c.top = std::min(c.top, points[i].z());
    }
    const Circle circle = minimum_enclosing_circle(horizontal);
    c.centre = circle.centre;
    c.radius = circle.radius;
    if (terrain) c.floor = terrain->lowest_ground(c.centre, c.radius);
    out.push_back(c);
  }
  return out;
}

std::optional<PathCrossing> path_crossing(const Cylinder& c, const Eigen::Vector3d& from,
                                          const Eigen::Vector3d& to, double margin) {
  // Squares of coordinates within 1e9 m stay far from overflow (a cylinder 1e160 m away once
  // overflowed to NaN and was reported crossed).
  const auto in_domain = [](double v) { return std::abs(v) <= kMaxMapCoordinate; };
  const auto point_in_domain = [&](const Eigen::Vector3d& p) {
    return in_domain(p.x()) && in_domain(p.y()) && in_domain(p.z());
  };
  if (!point_in_domain(from) || !point_in_domain(to))
    throw Error("path_crossing: from and to must be finite and within +-1e9 m");
  if (!(margin >= 0) || !in_domain(margin))
    throw Error("path_crossing: margin must be in [0, 1e9] m, got " + std::to_string(margin));
  if (!in_domain(c.centre.x()) || !in_domain(c.centre.y()) || !(c.radius >= 0) ||
      !in_domain(c.radius) || !in_domain(c.top) || (c.floor && !in_domain(*c.floor)))
    throw Error("path_crossing: cylinder " + std::to_string(c.label) +
                " must have a finite centre, radius >= 0, top and floor, all within 1e9 m");
  const double r = c.radius + margin;
  const Eigen::Vector2d p(from.x() - c.centre.x(), from.y() - c.centre.y());
  const Eigen::Vector2d d(to.x() - from.x(), to.y() - from.y());
  // The part of the segment inside the disc: |p + s d| <= r for s in [0, 1].
  double s0 = 0, s1 = 1;
  const double a = d.squaredNorm(), b = p.dot(d), cc = p.squaredNorm() - r * r;
  if (a == 0) {
    if (cc > 0) return std::nullopt;
  } else {
    const double disc = b * b - a * cc;
    if (disc < 0) return std::nullopt;
    const double root = std::sqrt(disc);
    s0 = std::max(0.0, (-b - root) / a);
    s1 = std::min(1.0, (-b + root) / a);
    if (s0 > s1) return std::nullopt;
  }
  // Within that, the part within the height range: down(s) = from.z + s (to.z - from.z).
  const double dz = to.z() - from.z();
  const auto clip = [&](double bound, bool below_allowed) {
    // keep s where down(s) >= bound (below_allowed == false: down(s) <= bound)
    const double z0 = from.z();
    if (dz == 0) {
      if (below_allowed ? z0 < bound : z0 > bound) s1 = -1;
      return;
    }
    const double s = (bound - z0) / dz;
    if ((dz > 0) == below_allowed)
      s0 = std::max(s0, s);
    else
      s1 = std::min(s1, s);
  };
  clip(c.top, true);
  if (c.floor) clip(*c.floor, false);
  if (s0 > s1) return std::nullopt;
  const double length = (to - from).norm();
  return PathCrossing{s0, s1, s0 * length};
}

std::optional<std::size_t> nearest_crossing(std::span<const Cylinder> cylinders,
                                            const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                            double margin) {
  std::optional<std::size_t> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cylinders.size(); ++i) {
    const auto x = path_crossing(cylinders[i], from, to, margin);
    if (x && x->distance < best_distance) {
      best_distance = x->distance;
      best = i;
    }
  }
  return best;
}

FeatureMap::FeatureMap(double max_age) : max_age_(max_age) {
  if (!(max_age > 0))
    throw Error("FeatureMap: max_age must be positive, got " + std::to_string(max_age));
}

void FeatureMap::update(const MapPoint& p) {
  if (!p.position.allFinite() || !p.covariance.allFinite() || !std::isfinite(p.last_seen))
    throw Error("FeatureMap.update: point " + std::to_string(p.id) +
                " has a non-finite position, covariance or time");
  points_[p.id] = p;
}

bool FeatureMap::erase(int id) { return points_.erase(id) > 0; }

std::size_t FeatureMap::age_out(double now) {
  if (!std::isfinite(now)) throw Error("FeatureMap.age_out: now must be finite");
  return std::erase_if(points_,
                       [&](const auto& kv) { return kv.second.last_seen < now - max_age_; });
}

std::vector<MapPoint> FeatureMap::points() const {
  std::vector<MapPoint> out;
  out.reserve(points_.size());
  for (const auto& kv : points_) out.push_back(kv.second);
  std::sort(out.begin(), out.end(),
            [](const MapPoint& a, const MapPoint& b) { return a.id < b.id; });
  return out;
}

std::vector<Eigen::Vector3d> FeatureMap::positions() const {
  std::vector<Eigen::Vector3d> out;
  for (const MapPoint& p : points()) out.push_back(p.position);
  return out;
}

}  // namespace sightline
