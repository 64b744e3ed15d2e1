// Frames, rays, projection and localisation (eqs. 7-12 and N-ray triangulation).
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "sightline/geometry.hpp"
#include "sightline/types.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

Camera test_camera(std::vector<double> distortion = {}) {
  Camera c = Camera::from_fov(640, 480, 60.0 * CV_PI / 180.0);
  c.fy *= 1.01;
  c.cx += 3.5;
  c.cy -= 2.0;
  c.distortion = std::move(distortion);
  return c;
}

TEST(Frames, TheOpticalAxisFollowsYawPitchAndGimbal) {
  const Camera cam = test_camera();
  const cv::Point2d centre(cam.cx, cam.cy);
  Pose level;
  Gimbal forward;
  EXPECT_TRUE(pixel_to_ray(cam, level, forward, centre)
                  .direction.isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  // Right in the image is east, down in the image is down, when flying north level.
  const Eigen::Vector3d right =
      pixel_to_ray(cam, level, forward, centre + cv::Point2d(100, 0)).direction;
  const Eigen::Vector3d below =
      pixel_to_ray(cam, level, forward, centre + cv::Point2d(0, 100)).direction;
  EXPECT_GT(right.y(), 0);
  EXPECT_GT(below.z(), 0);
  Pose east;
  east.yaw = CV_PI / 2;
  EXPECT_TRUE(
      pixel_to_ray(cam, east, forward, centre).direction.isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  Gimbal up;
  up.elevation = 0.3;  // positive elevation looks up: negative down component
  EXPECT_NEAR(pixel_to_ray(cam, level, up, centre).direction.z(), -std::sin(0.3), 1e-12);
  Pose nose_up;
  nose_up.pitch = 0.2;
  EXPECT_NEAR(pixel_to_ray(cam, nose_up, forward, centre).direction.z(), -std::sin(0.2), 1e-12);
  // Rolling right turns the image's "down" towards the west... the camera's right towards down.
  Pose rolled;
  rolled.roll = 0.4;
  EXPECT_GT(pixel_to_ray(cam, rolled, forward, centre + cv::Point2d(100, 0)).direction.z(), 0);
  // The mounting offset moves the ray's origin, rotated with the body.
  Gimbal offset;
  offset.offset = Eigen::Vector3d(0.5, 0, 0);
  EXPECT_TRUE(
      pixel_to_ray(cam, east, offset, centre).origin.isApprox(Eigen::Vector3d(0, 0.5, 0), 1e-12));
}

TEST(Frames, PixelToRayAndProjectAreInversesOverRandomPosesAndDistortions) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-CV_PI, CV_PI), tilt(-0.6, 0.6), unit(-1, 1);
  const std::vector<std::vector<double>> distortions = {
      {},
      {-0.28, 0.07, 0.001, -0.0005},
      {-0.3, 0.1, 0.0005, 0.0002, -0.02},
      {0.1, -0.05, 0.0, 0.0, 0.01, 0.02, -0.01, 0.005}};
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Camera cam = test_camera(distortions[trial % distortions.size()]);
    Pose pose;
    pose.position =
        Eigen::Vector3d(100 * unit(rng), 100 * unit(rng), -50 - 50 * std::abs(unit(rng)));
    pose.yaw = angle(rng);
    pose.pitch = tilt(rng);
    pose.roll = tilt(rng);
    Gimbal g;
    g.azimuth = tilt(rng);
    g.elevation = tilt(rng);
    g.offset = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 0.3;
    // Pixels away from the extreme corners, where strong barrel distortion folds over.
    const cv::Point2d pixel(40 + 560 * (0.5 + 0.5 * unit(rng)), 30 + 420 * (0.5 + 0.5 * unit(rng)));
    const Ray ray = pixel_to_ray(cam, pose, g, pixel);
    EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-12);
    const double range = 5 + 500 * (0.5 + 0.5 * unit(rng));
    const auto back = project(cam, pose, g, ray.origin + range * ray.direction);
    ASSERT_TRUE(back.has_value());
    worst = std::max(worst, cv::norm(*back - pixel));
    EXPECT_FALSE(project(cam, pose, g, ray.origin - range * ray.direction).has_value())
        << "behind the camera";
  }
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  EXPECT_LT(worst, 1e-6);
}

// Without distortion pixel_to_ray skips cv::undistortPoints and computes what it computes: the rays
// are the ones through OpenCV's undistorted points to the bit, for cameras with no coefficients or
// only zeros (4, 5 or 8 of them, what a Camera takes), pixels anywhere up to +-1e9 px; with
// distortion they still come from OpenCV.
TEST(Frames, RaysEqualTheOnesThroughOpenCVsUndistortedPointsToTheBit) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1), angle(-CV_PI, CV_PI);
  const std::vector<std::vector<double>> distortions = {{},
                                                        std::vector<double>(4, 0.0),
                                                        std::vector<double>(5, 0.0),
                                                        std::vector<double>(8, 0.0),
                                                        {-0.28, 0.07, 0.001, -0.0005}};
  for (int trial = 0; trial < 70; ++trial) {
    Camera cam = test_camera(distortions[trial % distortions.size()]);
    cam.fx = 50 + 3000 * (0.5 + 0.5 * unit(rng));
    cam.fy = cam.fx * (1 + 0.1 * unit(rng));
    cam.cx = 320 + 300 * unit(rng);
    cam.cy = 240 + 200 * unit(rng);
    Pose pose;
    pose.position = Eigen::Vector3d(100 * unit(rng), 100 * unit(rng), -50);
    pose.yaw = angle(rng);
    pose.pitch = 0.5 * unit(rng);
    pose.roll = 0.5 * unit(rng);
    Gimbal g;
    g.azimuth = 0.3 * unit(rng);
    g.offset = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    std::vector<cv::Point2d> pixels;
    const bool distorted = !distortions[trial % distortions.size()].empty() &&
                           distortions[trial % distortions.size()][0] != 0;
    for (int i = 0; i < 300; ++i) {
      const double scale = distorted ? 300 : (i % 10 == 0 ? 1e9 : i % 3 == 0 ? 1e4 : 700);
      pixels.emplace_back(320 + scale * unit(rng), 240 + scale * unit(rng));
    }
    std::vector<cv::Point2d> normalised;
    cv::undistortPoints(
        pixels, normalised, cam.matrix(),
        cam.distortion.empty() ? cv::Mat() : cv::Mat(cam.distortion, true).reshape(1, 1),
        cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
    const std::vector<Ray> rays = pixels_to_rays(cam, pose, g, pixels);
    const Eigen::Matrix3d r = camera_to_ned(pose, g);
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const Eigen::Vector3d expected =
          (r * Eigen::Vector3d(normalised[i].x, normalised[i].y, 1.0)).stableNormalized();
      SCOPED_TRACE(::testing::Message()
                   << "seed " << seed << " trial " << trial << " pixel (" << pixels[i].x << ", "
                   << pixels[i].y << ") distortion coefficients " << cam.distortion.size());
      for (int k = 0; k < 3; ++k) ASSERT_EQ(rays[i].direction[k], expected[k]);
      ASSERT_EQ(rays[i].origin, camera_centre(pose, g));
      const Ray one = pixel_to_ray(cam, pose, g, pixels[i]);
      ASSERT_EQ(one.direction, rays[i].direction);
    }
  }
}

TEST(Frames, RotationHomographyPredictsDistantPointsUnderRotation) {
  const Camera cam = test_camera();
  Pose a, b;
  a.yaw = 0.1;
  b.yaw = 0.16;
  b.roll = 0.25;
  b.pitch = -0.05;
  b.position = Eigen::Vector3d(3, 1, 0);  // translation is negligible at 1e7 m
  const cv::Matx33d h = rotation_homography(cam, a, b, Gimbal{});
  for (cv::Point2d p : {cv::Point2d(100, 100), cv::Point2d(320, 240), cv::Point2d(500, 400)}) {
    const Ray r = pixel_to_ray(cam, a, Gimbal{}, p);
    const auto q = project(cam, b, Gimbal{}, r.origin + 1e7 * r.direction);
    ASSERT_TRUE(q.has_value());
    const cv::Vec3d m = h * cv::Vec3d(p.x, p.y, 1);
    EXPECT_NEAR(m[0] / m[2], q->x, 1e-3);
    EXPECT_NEAR(m[1] / m[2], q->y, 1e-3);
  }
}

TEST(RayIntersection, ClosestPointsOfSkewAndCrossingRays) {
  const Eigen::Vector3d target(50, 10, -20);
  const Eigen::Vector3d p1(0, 0, -30), p2(5, 0, -30);
  const auto r = intersect_rays(p1, target - p1, p2, target - p2);
  EXPECT_TRUE(r.point.isApprox(target, 1e-12));
  EXPECT_NEAR(r.gap, 0, 1e-9);
  // Skew: x axis and a line parallel to y at height 2: closest points (3,0,0) and (3,0,2).
  const auto s = intersect_rays({-1, 0, 0}, {1, 0, 0}, {3, -4, 2}, {0, 1, 0});
  EXPECT_TRUE(s.point.isApprox(Eigen::Vector3d(3, 0, 1), 1e-12));
  EXPECT_NEAR(s.gap, 2, 1e-12);
  EXPECT_NEAR(s.k1, 4, 1e-12);
  EXPECT_NEAR(s.k2, 4, 1e-12);
}

TEST(RayIntersection, UnlocalisableFeaturesAreRejectedWithAReason) {
  EXPECT_THROW(intersect_rays({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}), Error);     // parallel
  EXPECT_THROW(intersect_rays({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1e-7, 0}), Error);  // nearly
  EXPECT_THROW(intersect_rays({0, 0, 0}, {1, 0, 0}, {5, 5, 0}, {0, 1, 0}), Error);  // behind ray 2
  EXPECT_THROW(intersect_rays({0, 0, 0}, {NAN, 0, 0}, {0, 1, 0}, {1, 0, 0}), Error);
  EXPECT_THROW(intersect_rays({0, 0, 0}, {0, 0, 0}, {0, 1, 0}, {1, 0, 0}), Error);
  EXPECT_EQ(closest_points({{0, 0, 0}, {1, 0, 0}}, {{0, 1, 0}, {1, 0, 0}}).status,
            RayStatus::Parallel);
  EXPECT_EQ(closest_points({{0, 0, 0}, {-1, 0.1, 0}}, {{0, 2, 0}, {-1, -0.1, 0}}).status,
            RayStatus::Ok);
  EXPECT_EQ(closest_points({{0, 0, 0}, {1, 0, 0}}, {{5, 5, 0}, {0, 1, 0}}).status,
            RayStatus::BehindCamera);
}

// Error of the 2-ray and N-ray estimates of a point at `range` seen along a baseline, with pixel
// noise.
struct LocalisationError {
  double two_ray, n_ray, predicted;  // RMS metres; predicted from the N-ray covariance
};

LocalisationError localisation_error(double range, double baseline, int frames, std::mt19937& rng) {
  const Camera cam = Camera::from_fov(640, 480, 60.0 * CV_PI / 180.0);
  std::normal_distribution<double> noise(0, 0.5);  // pixels
  const double sigma_angle = 0.5 / cam.fx;
  const Eigen::Vector3d target(range, 15, -10);
  double se2 = 0, sen = 0, spred = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    std::vector<Ray> rays;
    for (int f = 0; f < frames; ++f) {
      Pose pose;
      pose.position = Eigen::Vector3d(-baseline + baseline * f / (frames - 1.0), 0, -10);
      auto px = project(cam, pose, Gimbal{}, target);
      const cv::Point2d noisy = *px + cv::Point2d(noise(rng), noise(rng));
      rays.push_back(pixel_to_ray(cam, pose, Gimbal{}, noisy));
    }
    const auto two = closest_points(rays.front(), rays.back());
    const auto all = triangulate(rays, sigma_angle);
    se2 += (two.point - target).squaredNorm();
    sen += (all.point - target).squaredNorm();
    spred += all.covariance.trace();
  }
  return {std::sqrt(se2 / trials), std::sqrt(sen / trials), std::sqrt(spred / trials)};
}

TEST(Triangulation, ErrorFallsWithBaselineAndRangeAndManyRaysBeatTwo) {
  std::mt19937 rng(test::test_seed());
  // Half a pixel of noise, a 60 degree 640-pixel camera, ten frames along the baseline.
  const auto far_short = localisation_error(150, 20, 10, rng);
  const auto far_long = localisation_error(150, 40, 10, rng);
  const auto near_long = localisation_error(60, 40, 10, rng);
  for (auto [name, e] :
       {std::pair{"150 m, baseline 20 m", far_short}, std::pair{"150 m, baseline 40 m", far_long},
        std::pair{" 60 m, baseline 40 m", near_long}}) {
    std::cout << "range " << name << ": 2-ray RMS " << e.two_ray << " m, 10-ray " << e.n_ray
              << " m, covariance predicts " << e.predicted << " m\n";
  }
  EXPECT_LT(far_long.n_ray, 0.6 * far_short.n_ray);  // error ~ range^2 / baseline
  EXPECT_LT(near_long.n_ray, 0.3 * far_long.n_ray);
  EXPECT_LT(far_long.n_ray, far_long.two_ray);
  EXPECT_LT(near_long.n_ray, near_long.two_ray);
  // The covariance is honest where the geometry is well conditioned.
  EXPECT_NEAR(near_long.predicted / near_long.n_ray, 1.0, 0.3);
}

TEST(Triangulation, DegenerateSetsGetAStatus) {
  const Ray a{{0, 0, 0}, {1, 0, 0}};
  const Ray b{{0, 1, 0}, {1, 0, 0}};
  const Ray one[1] = {a};
  EXPECT_EQ(triangulate(one).status, RayStatus::Parallel);
  const Ray parallel[2] = {a, b};
  EXPECT_EQ(triangulate(parallel).status, RayStatus::Parallel);
  const Ray bad[2] = {a, {{0, 1, 0}, {NAN, 0, 0}}};
  EXPECT_EQ(triangulate(bad).status, RayStatus::NonFinite);
  const Ray behind[2] = {{{0, 0, 0}, {1, 0, 0}}, {{5, 5, 0}, {0, 1, 0}}};
  EXPECT_EQ(triangulate(behind).status, RayStatus::BehindCamera);
}

TEST(Frames, BadCamerasAndPosesAreClearErrors) {
  Camera c = test_camera();
  c.fx = 0;
  EXPECT_THROW(pixel_to_ray(c, Pose{}, Gimbal{}, {1, 1}), Error);
  c = test_camera({0.1, 0.2, 0.3});
  EXPECT_THROW(pixel_to_ray(c, Pose{}, Gimbal{}, {1, 1}), Error);
  Pose p;
  p.yaw = NAN;
  EXPECT_THROW(pixel_to_ray(test_camera(), p, Gimbal{}, {1, 1}), Error);
  EXPECT_THROW(pixel_to_ray(test_camera(), Pose{}, Gimbal{}, {NAN, 1}), Error);
  EXPECT_THROW(project(test_camera(), Pose{}, Gimbal{}, Eigen::Vector3d(INFINITY, 0, 0)), Error);
  EXPECT_THROW(Camera::from_fov(640, 480, 0), Error);
}

}  // namespace
}  // namespace sightline
