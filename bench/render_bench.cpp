// The simulator's synthetic camera: one 640x480 frame of the default scene (flat ground, the 80 m
// box of height 60 m) from 300 m and from 60 m before its west face, on 1 and 2 threads. Each case
// checks once that the frame shows the building before it times.
#include <cmath>
#include <numbers>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "sightline/backend.hpp"
#include "sightline/sim/renderer.hpp"

namespace {

using namespace sightline;

const sim::Renderer& default_renderer() {
  static const sim::Renderer renderer = [] {
    sim::Scenario s;
    sim::Obstacle box;
    box.height = 60;
    s.obstacles = {box};
    s.camera.camera = Camera::from_fov(640, 480, 60 * std::numbers::pi / 180);
    return sim::Renderer(s);
  }();
  return renderer;
}

// range: metres between the camera and the west face (east = -40), altitude 40 m, flying east.
void BM_render(benchmark::State& state) {
  set_num_threads(static_cast<int>(state.range(1)));
  Pose pose;
  pose.position = Eigen::Vector3d(0, -40.0 - static_cast<double>(state.range(0)), -40);
  pose.yaw = std::numbers::pi / 2;
  const sim::Renderer& renderer = default_renderer();
  sim::RenderedFrame frame;
  renderer.render(pose, 0, frame);
  if (frame.object.at<int>(240, 320) != 1)
    state.SkipWithError("the centre pixel does not show the building");
  std::uint64_t index = 0;
  for (auto _ : state) {
    renderer.render(pose, ++index, frame);
    benchmark::DoNotOptimize(frame.image.data);
  }
  state.SetItemsProcessed(state.iterations() * frame.image.total());
  set_num_threads(0);
}
BENCHMARK(BM_render)
    ->ArgNames({"range_m", "threads"})
    ->Args({300, 1})
    ->Args({300, 2})
    ->Args({60, 1})
    ->Args({60, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
