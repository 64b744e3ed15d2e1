// Agglomerative clustering cut at a distance threshold, as scipy's fcluster(linkage(...), t,
// "distance").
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

// Euclidean distance in scipy's order of operations (pdist "euclidean": sqrt of the summed
// squares).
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

// Single linkage cut at t = the connected components of the graph of pairs at most t apart.
// Points go into cubic cells of side t / sqrt(3) (shrunk by a part in 1e9, so rounding cannot
// stretch them): any two points of one cell are within t, so each cell is one component from the
// start, and a point's partners lie at most two cells away along each axis. A pair of cells already
// in one component is skipped whole, and one whose bounding boxes are more than t apart is never
// searched, so duplicates and dense cells cost linear time.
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
  using Key = std::array<std::int64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& c) const noexcept {
      return static_cast<std::size_t>(c[0] * 73856093 ^ c[1] * 19349663 ^ c[2] * 83492791);
    }
  };
  struct Cell {
    std::vector<int> members;
    Eigen::Vector3d low, high;  // the members' bounding box
  };
  const double side = t / std::sqrt(3.0) * (1 - 1e-9);
  constexpr double kMaxCell = 1e15;  // cell indices (and their +-2 neighbours) stay exact in int64
  std::unordered_map<Key, int, KeyHash> index;
  index.reserve(n);
  std::vector<Cell> cells;
  std::vector<Key> keys;
  for (std::size_t i = 0; i < n; ++i) {
    Key k;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor(points[i][a] / side);
      if (!(std::abs(c) <= kMaxCell))
        throw Error("cluster: threshold " + std::to_string(t) + " is too small for point " +
                    std::to_string(i) +
                    ": its coordinates are more than 1e15 thresholds from the origin");
      k[a] = static_cast<std::int64_t>(c);
    }
    const auto [it, fresh] = index.try_emplace(k, static_cast<int>(cells.size()));
    if (fresh) {
      cells.push_back({{}, points[i], points[i]});
      keys.push_back(k);
    }
    Cell& cell = cells[static_cast<std::size_t>(it->second)];
    if (!cell.members.empty()) sets.unite(cell.members.front(), static_cast<int>(i));
    cell.members.push_back(static_cast<int>(i));
    cell.low = cell.low.cwiseMin(points[i]);
    cell.high = cell.high.cwiseMax(points[i]);
  }
  const auto box_gap = [](const Cell& a, const Cell& b) {
    const Eigen::Vector3d gap = (a.low - b.high).cwiseMax(b.low - a.high).cwiseMax(0.0);
    return gap.norm();
  };
  for (std::size_t ci = 0; ci < cells.size(); ++ci) {
    const Cell& a = cells[ci];
    for (std::int64_t dx = -2; dx <= 2; ++dx)
      for (std::int64_t dy = -2; dy <= 2; ++dy)
        for (std::int64_t dz = -2; dz <= 2; ++dz) {
          if (std::array{dx, dy, dz} <= std::array<std::int64_t, 3>{0, 0, 0})
            continue;  // each pair once
          const auto it = index.find({keys[ci][0] + dx, keys[ci][1] + dy, keys[ci][2] + dz});
          if (it == index.end()) continue;
          const Cell& b = cells[static_cast<std::size_t>(it->second)];
          if (sets.find(a.members.front()) == sets.find(b.members.front()) || box_gap(a, b) > t)
            continue;
          for (int i : a.members) {
            bool joined = false;
            for (int j : b.members)
              if (distance(points[i], points[j]) <= t) {
                sets.unite(i, j);
                joined = true;
                break;
              }
            if (joined) break;
          }
        }
  }
}

// Complete or average linkage by the nearest-neighbour chain (the algorithm scipy uses for them),
// with Lance-Williams updates; every merge of height <= t is applied to the sets.
void chain_linkage(std::span<const Eigen::Vector3d> points, double t, Linkage linkage,
                   DisjointSets& sets) {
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
        if (v < best || y < 0) {  // y < 0: every distance may be +inf; any active cluster will do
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
          const double merged =
              linkage == Linkage::Complete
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
    case Linkage::Single:
      return "single";
    case Linkage::Complete:
      return "complete";
    case Linkage::Average:
      return "average";
  }
  return "unknown";
}

Linkage parse_linkage(std::string_view name) {
  for (Linkage l : {Linkage::Single, Linkage::Complete, Linkage::Average})
    if (name == linkage_name(l)) return l;
  throw Error("linkage '" + std::string(name) + "' is not one of: single, complete, average");
}

std::vector<int> cluster(std::span<const Eigen::Vector3d> points, double threshold, Linkage linkage,
                         int min_size) {
  if (!(threshold >= 0) || !std::isfinite(threshold))
    throw Error("cluster: threshold must be finite and >= 0, got " + std::to_string(threshold));
  if (min_size < 1) throw Error("cluster: min_size must be >= 1, got " + std::to_string(min_size));
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!in_map_domain(points[i]))
      throw Error("cluster: point " + std::to_string(i) + " is not finite or lies beyond +-1e9 m");
  if (linkage != Linkage::Single && points.size() > kMaxChainPoints) {
    throw Error("cluster: " + std::string(linkage_name(linkage)) +
                " linkage needs O(n^2) memory and takes at most " +
                std::to_string(kMaxChainPoints) + " points, got " + std::to_string(points.size()) +
                " (single linkage has no such limit)");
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
