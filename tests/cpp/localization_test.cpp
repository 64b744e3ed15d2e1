// FeatureLocalizer: tracks with their poses -> rays -> epipolar check -> parallax-gated
// triangulation -> the map, on synthetic flights where the truth is known exactly.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "sightline/localization.hpp"

namespace sightline {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// A camera flying east at 40 m altitude, 0.5 m a frame, looking ahead, with a gentle weave in yaw.
struct Flight {
  Camera camera = Camera::from_fov(640, 480, 60 * kDeg);
  Gimbal gimbal;
  Pose pose(int frame) const {
    Pose p;
    p.position = {2.0 * std::sin(frame * 0.05), -200 + 0.5 * frame, -40};
    p.yaw = 90 * kDeg + 2 * kDeg * std::sin(frame * 0.1);
    p.roll = 3 * kDeg * std::cos(frame * 0.07);
    return p;
  }
  // The track of a static point seen in frames [first, last].
  Track track(int id, const Eigen::Vector3d& point, int first, int last) const {
    Track t;
    t.id = id;
    t.first_frame = first;
    for (int f = first; f <= last; ++f) {
      const auto pixel = project(camera, pose(f), gimbal, point);
      EXPECT_TRUE(pixel.has_value());
      t.history.push_back(*pixel);
    }
    return t;
  }
};

TEST(FeatureLocalizer, LocatesStaticPointsOnceTheyHaveParallax) {
  const Flight flight;
  LocalizationOptions options;
  options.min_parallax = 2 * kDeg;
  FeatureLocalizer localizer(flight.camera, flight.gimbal, options);
  const std::vector<Eigen::Vector3d> points = {{-30, -40, -20}, {15, -40, -35}, {0, -40, -5}};
  int first_located = -1;
  for (int frame = 0; frame < 100; ++frame) {
    std::vector<Track> tracks;
    for (int i = 0; i < 3; ++i) tracks.push_back(flight.track(i, points[i], 0, frame));
    const auto& located = localizer.update(frame, frame / 30.0, flight.pose(frame), tracks);
    if (!located.empty() && first_located < 0) first_located = frame;
    for (const LocatedFeature& f : located) {
      EXPECT_LT((f.point - points[f.id]).norm(), 1e-6) << "track " << f.id << " frame " << frame;
      EXPECT_NEAR(f.range, (points[f.id] - flight.pose(frame).position).norm(), 1e-6);
      EXPECT_EQ(f.track_length, frame + 1);
      EXPECT_LE(f.observations, options.max_rays);
    }
  }
  // 2 degrees of parallax at about 150 m needs metres of baseline: not in the first frames.
  EXPECT_GT(first_located, 10);
  EXPECT_EQ(localizer.map().size(), 3u);
  EXPECT_EQ(localizer.totals().epipolar_rejected, 0);
}

TEST(FeatureLocalizer, TwoRayModeIsThePapersMidpoint) {
  const Flight flight;
  LocalizationOptions options;
  options.two_ray = true;
  options.min_parallax = 1 * kDeg;
  FeatureLocalizer localizer(flight.camera, flight.gimbal, options);
  const Eigen::Vector3d point(25, -60, -30);
  for (int frame = 0; frame < 60; ++frame) {
    const std::vector<Track> tracks = {flight.track(7, point, 0, frame)};
    for (const LocatedFeature& f :
         localizer.update(frame, frame / 30.0, flight.pose(frame), tracks)) {
      EXPECT_EQ(f.observations, 2);
      EXPECT_LT((f.point - point).norm(), 1e-6);
    }
  }
  EXPECT_EQ(localizer.map().size(), 1u);
}

TEST(FeatureLocalizer, EpipolarCheckRejectsACorrelationThatSlid) {
  const Flight flight;
  FeatureLocalizer localizer(flight.camera, flight.gimbal);
  const Eigen::Vector3d point(0, -60, -30);
  int rejected_at = -1;
  for (int frame = 0; frame < 30; ++frame) {
    std::vector<Track> tracks = {flight.track(1, point, 0, frame)};
    // From frame 20 the match slides 4 pixels up, off the epipolar plane (the motion is along the
    // optical axis, so the epipolar lines are radial from the image centre; this point lies right
    // of the centre at the horizon, so vertical is across them).
    if (frame >= 20) tracks[0].history.back().y -= 4;
    localizer.update(frame, frame / 30.0, flight.pose(frame), tracks);
    if (!localizer.rejected().empty()) {
      rejected_at = frame;
      break;
    }
  }
  EXPECT_EQ(rejected_at, 20);
  EXPECT_EQ(localizer.counts().epipolar_rejected, 1);
}

TEST(FeatureLocalizer, KeepsPosesForTheOldestTrackOnly) {
  const Flight flight;
  FeatureLocalizer localizer(flight.camera, flight.gimbal);
  for (int frame = 0; frame < 20; ++frame) {
    const std::vector<Track> tracks = {
        flight.track(1, {0, -60, -30}, std::max(0, frame - 5), frame)};
    localizer.update(frame, frame / 30.0, flight.pose(frame), tracks);
  }
  EXPECT_NO_THROW(localizer.pose(14));
  EXPECT_THROW(localizer.pose(13), Error);
  EXPECT_THROW(localizer.pose(20), Error);
}

TEST(FeatureLocalizer, RejectsBadInputWithAMessage) {
  const Flight flight;
  FeatureLocalizer localizer(flight.camera, flight.gimbal);
  Pose bad = flight.pose(0);
  bad.yaw = std::nan("");
  EXPECT_THROW(localizer.update(0, 0, bad, {}), Error);
  localizer.update(0, 0, flight.pose(0), {});
  try {
    localizer.update(2, 0.1, flight.pose(2), {});
    FAIL() << "a skipped frame must be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("consecutive"), std::string::npos) << e.what();
  }
  const std::vector<Track> stale = {flight.track(3, {0, -60, -30}, 0, 0)};
  EXPECT_THROW(localizer.update(1, 0.03, flight.pose(1), stale), Error);
  LocalizationOptions options;
  options.min_observations = 1;
  EXPECT_THROW(FeatureLocalizer(flight.camera, flight.gimbal, options), Error);
}

}  // namespace
}  // namespace sightline
