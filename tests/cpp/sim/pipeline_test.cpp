// FramePipeline (sightline/pipeline.hpp) on frames the simulator renders of the default scene: it
// is exactly its stages run by hand (Tracker, FeatureLocalizer, cluster, bounding_cylinders,
// AvoidanceManager), it maps the building, and a refused frame leaves it as it was.
#include "sightline/pipeline.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "sightline/sim/renderer.hpp"
#include "sightline/sim/scenario.hpp"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;

// 2.5 s of the default approach, from 120 m to 88 m before the west face, with a gentle yaw weave
// (so the rotation-homography prediction matters).
struct Sequence {
  sim::Scenario scenario = sim::default_scenario();
  Terrain terrain = sim::make_terrain(scenario);
  std::vector<cv::Mat> frames;
  std::vector<Pose> poses;
  std::vector<VehicleState> states;
  double rate = scenario.camera.frame_rate;
};

const Sequence& sequence() {
  static const Sequence seq = [] {
    Sequence s;
    const sim::Renderer renderer(s.scenario);
    for (int i = 0; i < 75; ++i) {
      const double t = i / s.rate;
      Pose pose;
      pose.position = Eigen::Vector3d(0.0, -160.0 + s.scenario.vehicle.airspeed * t,
                                      -s.scenario.vehicle.start.altitude);
      pose.yaw = kPi / 2 + 0.01 * std::sin(2 * kPi * t / 2.0);
      s.poses.push_back(pose);
      VehicleState state = s.scenario.vehicle.start;
      state.north = pose.position.x();
      state.east = pose.position.y();
      state.altitude = -pose.position.z();
      s.states.push_back(state);
      s.frames.push_back(renderer.render(pose, static_cast<std::uint64_t>(i)).image);
    }
    return s;
  }();
  return seq;
}

PipelineConfig config_of(const Sequence& s, bool guided) {
  PipelineConfig c;
  c.camera = s.scenario.camera.camera;
  c.gimbal = s.scenario.camera.gimbal;
  c.spec = s.scenario.pipeline;
  c.backend = Backend::Simd;
  if (guided) c.waypoints = s.scenario.waypoints;
  c.vehicle = s.scenario.vehicle.model;
  c.airspeed = s.scenario.vehicle.airspeed;
  return c;
}

TEST(FramePipeline, IsItsStagesRunByHand) {
  const Sequence& s = sequence();
  FramePipeline pipeline(config_of(s, true), &s.terrain);

  TrackerOptions options = s.scenario.pipeline.tracker;
  options.tracking.backend = Backend::Simd;
  Tracker tracker(options);
  FeatureLocalizer localizer(s.scenario.camera.camera, s.scenario.camera.gimbal,
                             s.scenario.pipeline.localization);
  AvoidanceManager manager(s.scenario.waypoints, VehicleModel(s.scenario.vehicle.model),
                           s.scenario.pipeline.avoidance);
  const PipelineSpec& spec = s.scenario.pipeline;

  int located = 0, started = 0;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const double time = static_cast<double>(i) / s.rate;
    const FrameResult& r = pipeline.process(s.frames[i], time, s.poses[i], s.states[i]);

    std::optional<cv::Matx33d> h;
    if (i > 0)
      h = rotation_homography(s.scenario.camera.camera, s.poses[i - 1], s.poses[i],
                              s.scenario.camera.gimbal);
    tracker.update(s.frames[i], h);
    std::vector<int> new_ids;
    for (const Track& t : tracker.tracks())
      if (t.first_frame == tracker.frame_index()) new_ids.push_back(t.id);
    localizer.update(tracker.frame_index(), time, s.poses[i], tracker.tracks());
    tracker.drop(localizer.rejected());
    const std::vector<Eigen::Vector3d> positions = localizer.map().positions();
    const std::vector<int> labels =
        cluster(positions, spec.cluster_threshold, spec.linkage, spec.min_cluster_size);
    const std::vector<Cylinder> cylinders = bounding_cylinders(positions, labels, &s.terrain);
    const VehicleCommand command =
        manager.update(s.states[i], cylinders, s.scenario.vehicle.airspeed);

    ASSERT_EQ(r.frame, static_cast<int>(i));
    ASSERT_EQ(r.tracks.size(), tracker.tracks().size()) << "frame " << i;
    for (std::size_t k = 0; k < r.tracks.size(); ++k) {
      ASSERT_EQ(r.tracks[k].id, tracker.tracks()[k].id);
      ASSERT_EQ(r.tracks[k].position(), tracker.tracks()[k].position())
          << "track " << r.tracks[k].id << ", frame " << i;
    }
    ASSERT_EQ(r.started.size(), new_ids.size()) << "frame " << i;
    for (std::size_t k = 0; k < new_ids.size(); ++k) ASSERT_EQ(r.started[k].id, new_ids[k]);
    ASSERT_EQ(r.map.located.size(), localizer.located().size()) << "frame " << i;
    for (std::size_t k = 0; k < r.map.located.size(); ++k)
      ASSERT_EQ(r.map.located[k].point, localizer.located()[k].point);
    ASSERT_EQ(std::vector<int>(r.map.rejected.begin(), r.map.rejected.end()), localizer.rejected());
    ASSERT_EQ(std::vector<int>(r.map.labels.begin(), r.map.labels.end()), labels);
    ASSERT_EQ(r.map.cylinders.size(), cylinders.size());
    for (std::size_t k = 0; k < cylinders.size(); ++k) {
      ASSERT_EQ(r.map.cylinders[k].centre, cylinders[k].centre);
      ASSERT_EQ(r.map.cylinders[k].radius, cylinders[k].radius);
      ASSERT_EQ(r.map.cylinders[k].floor, cylinders[k].floor);
    }
    ASSERT_TRUE(r.command.has_value());
    ASSERT_EQ(r.command->course, command.course) << "frame " << i;
    ASSERT_NE(r.avoidance, nullptr);
    ASSERT_EQ(r.avoidance->avoiding, manager.status().avoiding);
    located += static_cast<int>(r.map.located.size());
    started += static_cast<int>(r.started.size());
  }
  // Real work was compared: the building was mapped into at least one cylinder.
  EXPECT_GT(located, 200);
  EXPECT_GT(started, 150);
  EXPECT_GE(pipeline.last().map.cylinders.size(), 1u);
}

TEST(FramePipeline, MapsWithoutWaypointsAndSaysItHasNoManager) {
  const Sequence& s = sequence();
  PipelineConfig config = config_of(s, false);
  config.backend = Backend::Auto;
  FramePipeline pipeline(config, &s.terrain);
  EXPECT_NE(pipeline.backend(), Backend::Auto)
      << "the backend is resolved when the pipeline is made";
  EXPECT_FALSE(pipeline.guided());
  EXPECT_THROW((void)pipeline.manager(), Error);
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const FrameResult& r =
        pipeline.process(s.frames[i], static_cast<double>(i) / s.rate, s.poses[i]);
    EXPECT_FALSE(r.command.has_value());
    EXPECT_EQ(r.avoidance, nullptr);
  }
  EXPECT_GE(pipeline.last().map.cylinders.size(), 1u);
}

TEST(FramePipeline, ARefusedFrameLeavesItAsItWas) {
  const Sequence& s = sequence();
  FramePipeline pipeline(config_of(s, true), &s.terrain);
  for (int i = 0; i < 10; ++i) pipeline.process(s.frames[i], i / s.rate, s.poses[i], s.states[i]);
  const int tracks = static_cast<int>(pipeline.tracker().tracks().size());
  ASSERT_GT(tracks, 0);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  Pose bad_pose = s.poses[10];
  bad_pose.roll = nan;
  VehicleState bad_state = s.states[10];
  bad_state.course = std::numeric_limits<double>::infinity();
  const auto refused = [&](const cv::Mat& frame, double time, const Pose& pose,
                           const VehicleState& state, const char* what) {
    try {
      pipeline.process(frame, time, pose, state);
      ADD_FAILURE() << what << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("FramePipeline"), std::string::npos) << e.what();
    }
    EXPECT_EQ(pipeline.tracker().frame_index(), 9) << what;
    EXPECT_EQ(static_cast<int>(pipeline.tracker().tracks().size()), tracks) << what;
  };
  refused(s.frames[10](cv::Rect(0, 0, 320, 240)).clone(), 10 / s.rate, s.poses[10], s.states[10],
          "a frame not the camera's size");
  refused(s.frames[10], 10 / s.rate, bad_pose, s.states[10], "a NaN pose");
  refused(s.frames[10], nan, s.poses[10], s.states[10], "a NaN time");
  refused(s.frames[10], 8 / s.rate, s.poses[10], s.states[10], "a time before the last frame's");
  refused(s.frames[10], 10 / s.rate, s.poses[10], bad_state, "an infinite course");

  // The next good frame goes on as if nothing had been refused.
  FramePipeline reference(config_of(s, true), &s.terrain);
  for (int i = 0; i <= 10; ++i) reference.process(s.frames[i], i / s.rate, s.poses[i], s.states[i]);
  const FrameResult& r = pipeline.process(s.frames[10], 10 / s.rate, s.poses[10], s.states[10]);
  ASSERT_EQ(r.tracks.size(), reference.last().tracks.size());
  for (std::size_t k = 0; k < r.tracks.size(); ++k)
    EXPECT_EQ(r.tracks[k].position(), reference.last().tracks[k].position());
}

}  // namespace
}  // namespace sightline
