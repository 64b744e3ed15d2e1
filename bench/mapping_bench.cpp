// Geometry and mapping: clustering, terrain ray casts, triangulation. Each checks its output once.
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "sightline/backend.hpp"
#include "sightline/geometry.hpp"
#include "sightline/mapping.hpp"
#include "sightline/terrain.hpp"

namespace {

using namespace sightline;

// Obstacle-like blobs: a tenth of the points are centres spread over a kilometre, the rest lie
// within a few metres of one.
std::vector<Eigen::Vector3d> blob_points(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> where(-500, 500);
  std::normal_distribution<double> near(0, 4);
  std::vector<Eigen::Vector3d> p;
  p.reserve(n);
  for (int i = 0; i < n; ++i) {
    if (i % 10 == 0)
      p.emplace_back(where(rng), where(rng), where(rng) / 10);
    else
      p.push_back(p[i - i % 10] + Eigen::Vector3d(near(rng), near(rng), near(rng)));
  }
  return p;
}

void BM_cluster(benchmark::State& state, Linkage linkage) {
  const auto points = blob_points(static_cast<int>(state.range(0)));
  const auto labels = cluster(points, 5.0, linkage);
  if (*std::max_element(labels.begin(), labels.end()) < 1) state.SkipWithError("no clusters found");
  for (auto _ : state) benchmark::DoNotOptimize(cluster(points, 5.0, linkage));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK_CAPTURE(BM_cluster, single, Linkage::Single)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_cluster, average, Linkage::Average)
    ->Arg(1000)
    ->Arg(5000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_cluster, complete, Linkage::Complete)
    ->Arg(1000)
    ->Arg(5000)
    ->Unit(benchmark::kMillisecond);

// Rays from a camera 120 m up, looking down and ahead over a 512 x 512 rolling heightmap (520k
// triangles).
const Terrain& rolling_terrain() {
  static const Terrain terrain = [] {
    cv::Mat h(512, 512, CV_32FC1);
    for (int r = 0; r < h.rows; ++r)
      for (int c = 0; c < h.cols; ++c)
        h.at<float>(r, c) = static_cast<float>(20 * std::sin(r * 0.03) * std::cos(c * 0.02));
    HeightmapGeometry g;
    g.origin_north = 1024;
    g.origin_east = -1024;
    g.cell_size = 4;
    return Terrain::from_heightmap(h, g);
  }();
  return terrain;
}

void BM_terrain_raycast(benchmark::State& state) {
  set_num_threads(static_cast<int>(state.range(0)));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Ray> rays(65536);
  for (Ray& r : rays)
    r = {Eigen::Vector3d(0, 0, -120),
         Eigen::Vector3d(1, 0.6 * u(rng), 0.15 + 0.3 * (u(rng) + 1)).normalized()};
  const auto t = rolling_terrain().raycast(rays);
  if (std::count_if(t.begin(), t.end(), [](double d) { return std::isfinite(d); }) < 60000)
    state.SkipWithError("rays missed the terrain");
  for (auto _ : state) benchmark::DoNotOptimize(rolling_terrain().raycast(rays));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(rays.size()));
  set_num_threads(0);
}
BENCHMARK(BM_terrain_raycast)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_triangulate(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  const Camera cam = Camera::from_fov(640, 480, 1.0);
  const Eigen::Vector3d target(150, 20, -30);
  std::vector<Ray> rays;
  for (int f = 0; f < frames; ++f) {
    Pose p;
    p.position = Eigen::Vector3d(f * 3.0, 0, -40);
    rays.push_back(pixel_to_ray(cam, p, Gimbal{}, *project(cam, p, Gimbal{}, target)));
  }
  if ((triangulate(rays, 1e-3).point - target).norm() > 1e-6)
    state.SkipWithError("triangulation is wrong");
  for (auto _ : state) benchmark::DoNotOptimize(triangulate(rays, 1e-3));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_triangulate)->Arg(2)->Arg(10)->Arg(30)->ArgName("rays");

void BM_intersect_two_rays(benchmark::State& state) {
  const Ray a{{0, 0, -40}, Eigen::Vector3d(150, 20, 10).normalized()},
      b{{10, 0, -40}, Eigen::Vector3d(140, 20, 10).normalized()};
  for (auto _ : state) benchmark::DoNotOptimize(closest_points(a, b));
}
BENCHMARK(BM_intersect_two_rays);

}  // namespace

BENCHMARK_MAIN();
