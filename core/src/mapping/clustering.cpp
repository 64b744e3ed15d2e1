// Agglomerative clustering cut at a distance threshold, as scipy's fcluster(linkage(...), t, "distance").
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>
#include <vector>

#include "sightline/mapping.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

// Complete and average linkage keep n (n - 1) / 2 distances: 6000 points take 144 MB.
constexpr std::size_t kMaxChainPoints = 6000;

// Euclidean distance in scipy's order of operations (pdist "euclidean": sqrt of the summed squares).
double distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Single linkage cut at t = the connected components of the graph of pairs at most t apart. A grid of
// t-sized cells means a point's partners lie in the 27 cells around its own.
void single_linkage(std::span<const Eigen::Vector3d> points, double t, DisjointSets& sets) {
  const std::size_t n = points.size();
  if (t == 0 || !std::isfinite(1.0 / t)) {
    // Cells of size 0: only coincident points merge. Sort and compare neighbours.
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    const auto key = [&](int i) { return std::array{points[i].x(), points[i].y(), points[i].z()}; };
    std::sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
    for (std::size_t k = 1; k < n; ++k)
      if (distance(points[order[k]], points[order[k - 1]]) <= t) sets.unite(order[k], order[k - 1]);
    return;
  }
  struct CellHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& c) const noexcept {
      return static_cast<std::size_t>(c[0] * 73856093 ^ c[1] * 19349663 ^ c[2] * 83492791);
    }
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<int>, CellHash> grid;
  grid.reserve(n);
  std::vector<std::array<std::int64_t, 3>> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) cell_of[i][a] = static_cast<std::int64_t>(std::floor(points[i][a] / t));
    grid[cell_of[i]].push_back(static_cast<int>(i));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = cell_of[i];
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (j > static_cast<int>(i) && sets.find(j) != sets.find(static_cast<int>(i)) &&
                distance(points[i], points[j]) <= t)
              sets.unite(static_cast<int>(i), j);
        }
  }
}

// Complete or average linkage by the nearest-neighbour chain (the algorithm scipy uses for them),
// with Lance-Williams updates; every merge of height <= t is applied to the sets.
void chain_linkage(std::span<const Eigen::Vector3d> points, double t, Linkage linkage, DisjointSets& sets) {
  const std::size_t n = points.size();
  if (n < 2) return;
  // The condensed (strictly lower-triangular) distance matrix: n (n - 1) / 2 doubles.
  std::vector<double> d(n * (n - 1) / 2);
  const auto at = [&](std::size_t i, std::size_t j) -> double& {
    if (i < j) std::swap(i, j);
    return d[i * (i - 1) / 2 + j];
  };
  for (std::size_t i = 1; i < n; ++i)
    for (std::size_t j = 0; j < i; ++j) at(i, j) = distance(points[i], points[j]);
  std::vector<int> size(n, 1);
  std::vector<bool> active(n, true);
  std::vector<int> member(n);  // a representative point of each active cluster, for the sets
  std::iota(member.begin(), member.end(), 0);
  std::vector<int> chain;
  std::size_t remaining = n;
  while (remaining > 1) {
    if (chain.empty()) {
      for (std::size_t i = 0; i < n; ++i)
        if (active[i]) {
          chain.push_back(static_cast<int>(i));
          break;
        }
    }
    while (true) {
      const int x = chain.back();
      const int prev = chain.size() >= 2 ? chain[chain.size() - 2] : -1;
      int y = -1;
      double best = std::numeric_limits<double>::infinity();
      if (prev >= 0) {  // prefer the previous element on ties, so the chain terminates
        y = prev;
        best = at(x, prev);
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (!active[i] || static_cast<int>(i) == x) continue;
        const double v = at(x, i);
        if (v < best) {
          best = v;
          y = static_cast<int>(i);
        }
      }
      if (y == prev) {
        chain.pop_back();
        chain.pop_back();
        // Merge x and y into y.
        if (best <= t) sets.unite(member[x], member[y]);
        for (std::size_t k = 0; k < n; ++k) {
          if (!active[k] || static_cast<int>(k) == x || static_cast<int>(k) == y) continue;
          const double dx = at(x, k), dy = at(y, k);
          const double merged = linkage == Linkage::Complete
                                    ? std::max(dx, dy)
                                    : (size[x] * dx + size[y] * dy) / static_cast<double>(size[x] + size[y]);
          at(y, k) = merged;
        }
        size[y] += size[x];
        active[x] = false;
        --remaining;
        break;
      }
      chain.push_back(y);
    }
  }
}

}  // namespace

std::string_view linkage_name(Linkage linkage) noexcept {
  switch (linkage) {
    case Linkage::Single: return "single";
    case Linkage::Complete: return "complete";
    case Linkage::Average: return "average";
  }
  return "unknown";
}

Linkage parse_linkage(std::string_view name) {
  for (Linkage l : {Linkage::Single, Linkage::Complete, Linkage::Average})
    if (name == linkage_name(l)) return l;
  throw Error("linkage '" + std::string(name) + "' is not one of: single, complete, average");
}

std::vector<int> cluster(std::span<const Eigen::Vector3d> points, double threshold, Linkage linkage, int min_size) {
  if (!(threshold >= 0) || !std::isfinite(threshold))
    throw Error("cluster: threshold must be finite and >= 0, got " + std::to_string(threshold));
  if (min_size < 1) throw Error("cluster: min_size must be >= 1, got " + std::to_string(min_size));
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw Error("cluster: point " + std::to_string(i) + " is not finite");
  if (linkage != Linkage::Single && points.size() > kMaxChainPoints) {
    throw Error("cluster: " + std::string(linkage_name(linkage)) + " linkage needs O(n^2) memory and takes at most " +
                std::to_string(kMaxChainPoints) + " points, got " + std::to_string(points.size()) + " (single linkage has no such limit)");
  }
  const std::size_t n = points.size();
  DisjointSets sets(n);
  if (linkage == Linkage::Single) {
    single_linkage(points, threshold, sets);
  } else {
    chain_linkage(points, threshold, linkage, sets);
  }
  std::vector<int> root_label(n, -1), count(n, 0), labels(n);
  for (std::size_t i = 0; i < n; ++i) ++count[sets.find(static_cast<int>(i))];
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int root = sets.find(static_cast<int>(i));
    if (count[root] < min_size) {
      labels[i] = -1;
      continue;
    }
    if (root_label[root] < 0) root_label[root] = next++;
    labels[i] = root_label[root];
  }
  return labels;
}

}  // namespace sightline
