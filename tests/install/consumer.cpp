// Uses the installed headers and libraries as a downstream project would: the Harris response of a
// corner is positive at the corner, and the per-frame pipeline (sightline/pipeline.hpp) maps the
// building of the built-in scenario from frames the installed simulator renders.
#include <cstdio>

#include <sightline/backend.hpp>
#include <sightline/harris.hpp>
#include <sightline/pipeline.hpp>
#include <sightline/sim/renderer.hpp>
#include <sightline/sim/scenario.hpp>

int main() {
  cv::Mat img(32, 32, CV_8UC1, cv::Scalar(0));
  img(cv::Rect(16, 16, 16, 16)).setTo(255);
  const cv::Mat r = sightline::harris(img);
  const float corner = r.at<float>(16, 16), flat = r.at<float>(4, 4);
  std::printf("backends:");
  for (auto b : sightline::available_backends())
    std::printf(" %s", sightline::backend_name(b).data());
  std::printf("\ncorner %g, flat %g\n", corner, flat);
  if (!(corner > 0 && flat == 0)) return 1;

  // 3 s of the default approach, 130 m to 90 m before the building's face, mapping only.
  const sightline::sim::Scenario scenario = sightline::sim::default_scenario();
  const sightline::Terrain terrain = sightline::sim::make_terrain(scenario);
  const sightline::sim::Renderer renderer(scenario);
  sightline::PipelineConfig config;
  config.camera = scenario.camera.camera;
  config.gimbal = scenario.camera.gimbal;
  config.spec = scenario.pipeline;
  sightline::FramePipeline pipeline(config, &terrain);
  int located = 0;
  for (int i = 0; i < 90; ++i) {
    const double t = i / scenario.camera.frame_rate;
    sightline::Pose pose;
    pose.position =
        Eigen::Vector3d(0, -170 + scenario.vehicle.airspeed * t, -scenario.vehicle.start.altitude);
    pose.yaw = scenario.vehicle.start.course;
    const sightline::FrameResult& frame = pipeline.process(renderer.render(pose, i).image, t, pose);
    located += static_cast<int>(frame.map.located.size());
  }
  const sightline::FrameResult& last = pipeline.last();
  std::printf("pipeline: %d localisations, %zu map points, %zu cylinders\n", located,
              last.map.points.size(), last.map.cylinders.size());
  return located > 100 && !last.map.cylinders.empty() ? 0 : 1;
}
