// The sparse feature map, agglomerative clustering and bounding cylinders (reference paper, III).
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace sightline {

class Terrain;

// The mapping functions' domain: every coordinate (points, centres, radii, path ends, metres NED)
// lies within +-kMaxMapCoordinate; anything else (NaN and infinities included) is an Error naming
// the argument. Far beyond any flight, and far from where squares and circumcircles overflow.
inline constexpr double kMaxMapCoordinate = 1e9;
template <class V>
bool in_map_domain(const V& v) noexcept {
  return (v.array().abs() <= kMaxMapCoordinate).all();  // false for NaN
}

enum class Linkage {
  Single,  // the paper's: merge the two closest groups (closest members) while within the threshold
  Complete,  // farthest members
  Average,   // mean of all member pairs (UPGMA)
};
std::string_view linkage_name(Linkage linkage) noexcept;
Linkage parse_linkage(std::string_view name);  // "single", "complete", "average"

// Flat clusters of an agglomerative clustering cut at `threshold`: the same partition as
// scipy.cluster.hierarchy.fcluster(linkage(points, method), threshold, criterion="distance").
// Labels are 0, 1, ... in the order of each cluster's first point; points of clusters smaller than
// min_size get -1 (the paper's wrong correlations fall away here).
// Single linkage runs in O(n) expected time for points spread over space, duplicates and dense
// clumps included (a grid of cells whose points are all within the threshold; only two clumps
// within about twice the threshold of each other but not within it cost the product of their
// sizes); coordinates must lie within 1e15 thresholds of the origin; complete and
// average use the nearest-neighbour chain on a distance matrix: O(n^2) time and memory, at most
// 6000 points.
std::vector<int> cluster(std::span<const Eigen::Vector3d> points, double threshold,
                         Linkage linkage = Linkage::Single, int min_size = 1);

// The smallest circle enclosing points (exact up to rounding; Welzl's algorithm, randomised
// incremental form with a fixed seed, expected O(n)). One point gives radius 0.
struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0;
};
Circle minimum_enclosing_circle(std::span<const Eigen::Vector2d> points);

// A vertical cylinder around one cluster (NED: "down" grows downward). Its disc is the minimum
// enclosing circle of the points' (north, east); its top is the highest point; its floor the lowest
// ground under the disc, or none (open, extending downward without end) when no ground is known.
struct Cylinder {
  int label = 0;
  int count = 0;                                     // points in the cluster
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // north, east
  double radius = 0;
  double top = 0;               // NED down of the highest point (most negative down)
  std::optional<double> floor;  // NED down of the ground, or open
  // Whether a point at NED down `d` lies within the cylinder's height range.
  bool spans(double d) const noexcept { return d >= top && (!floor || d <= *floor); }
  // The same heights as altitudes (up positive): a 40 m wall on flat ground at 0 has top = -40,
  // top_altitude() = 40.
  double top_altitude() const noexcept { return -top; }
  std::optional<double> floor_altitude() const {
    return floor ? std::optional<double>(-*floor) : std::nullopt;
  }
  // Throws Error naming the bad field: a non-finite value, a negative radius or count.
  void validate() const;
};

// One cylinder per label >= 0, in label order. terrain may be null (open cylinders).
std::vector<Cylinder> bounding_cylinders(std::span<const Eigen::Vector3d> points,
                                         std::span<const int> labels,
                                         const Terrain* terrain = nullptr);

// Where a path segment from -> to (NED) enters a cylinder inflated by margin, counting only the
// part of the segment within the cylinder's height range. Every coordinate, the radius and the
// margin lie within kMaxMapCoordinate metres (radius and margin >= 0); anything else is an Error.
struct PathCrossing {
  double entry = 0;  // fraction of the segment, 0..1
  double exit = 0;
  double distance = 0;  // metres along the segment to the entry
};
std::optional<PathCrossing> path_crossing(const Cylinder& cylinder, const Eigen::Vector3d& from,
                                          const Eigen::Vector3d& to, double margin = 0);
// The cylinder whose crossing of the segment is nearest `from` (index into cylinders), if any
// crosses.
std::optional<std::size_t> nearest_crossing(std::span<const Cylinder> cylinders,
                                            const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                            double margin = 0);

// A sparse map of located features, keyed by track id, that forgets points not seen for a while.
struct MapPoint {
  int id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double last_seen = 0;   // seconds
  void validate() const;  // throws Error naming the non-finite field ("MapPoint: position ...")
};

class FeatureMap {
 public:
  explicit FeatureMap(double max_age = 10.0);
  // Inserts or replaces the point of track `id`. Non-finite input is an Error.
  void update(const MapPoint& point);
  bool erase(int id);
  // Drops every point last seen before now - max_age; returns how many.
  std::size_t age_out(double now);
  std::vector<MapPoint> points() const;            // by id
  std::vector<Eigen::Vector3d> positions() const;  // by id
  std::size_t size() const noexcept { return points_.size(); }
  double max_age() const noexcept { return max_age_; }

 private:
  double max_age_;
  std::unordered_map<int, MapPoint> points_;
};

}  // namespace sightline
