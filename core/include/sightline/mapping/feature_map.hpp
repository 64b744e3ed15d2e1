// The sparse map of located features.
#pragma once

#include <cstddef>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace sightline {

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
