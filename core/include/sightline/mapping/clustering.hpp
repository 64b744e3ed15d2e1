// Agglomerative clustering of the map's points (reference paper, III), and the mapping functions'
// coordinate domain.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace sightline {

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

}  // namespace sightline
