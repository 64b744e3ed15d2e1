// Bounding cylinders of clusters over the known terrain (reference paper, III), and where a path
// crosses them.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "sightline/mapping/clustering.hpp"

namespace sightline {

class Terrain;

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

}  // namespace sightline
