// The synthetic camera: pixels agree with project()/pixel_to_ray, truth points are exact, the image
// has texture at every range, sky is uniform and NaN, and the bits depend on nothing but the
// inputs.
#include "sightline/sim/renderer.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "sightline/backend.hpp"

namespace sightline::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// The default scene: flat ground at 0, an 80 m box of height 60 at the origin, a 640x480 camera
// with a 60 degree field of view looking straight ahead.
Scenario test_scene(double noise_sigma = 1.0) {
  Scenario s;
  Obstacle box;
  box.height = 60;
  s.obstacles = {box};
  s.camera.camera = Camera::from_fov(640, 480, 60 * kPi / 180);
  s.image_noise.sigma = noise_sigma;
  return s;
}

Scenario cylinder_scene() {
  Scenario s = test_scene();
  Obstacle c;
  c.shape = Obstacle::Shape::Cylinder;
  c.radius = 20;
  c.height = 50;
  s.obstacles = {c};
  return s;
}

// The vehicle at altitude 40 m flying east, `east` metres along the approach.
Pose approach(double east) {
  Pose p;
  p.position = Eigen::Vector3d(0, east, -40);
  p.yaw = kPi / 2;
  return p;
}

struct ThreadsGuard {
  ~ThreadsGuard() { set_num_threads(0); }
};

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

Eigen::Vector3d point_at(const RenderedFrame& f, int u, int v) {
  const cv::Vec3f p = f.points.at<cv::Vec3f>(v, u);
  return {p[0], p[1], p[2]};
}

// Mean over 11x11 windows of the grey-level standard deviation, where every pixel shows `object`.
double local_contrast(const RenderedFrame& f, int object) {
  double sum = 0;
  int windows = 0;
  for (int y = 5; y + 5 < f.image.rows; y += 11)
    for (int x = 5; x + 5 < f.image.cols; x += 11) {
      const cv::Rect r(x - 5, y - 5, 11, 11);
      if (cv::countNonZero(f.object(r) != object) > 0) continue;
      cv::Scalar mean, sd;
      cv::meanStdDev(f.image(r), mean, sd);
      sum += sd[0];
      ++windows;
    }
  return windows ? sum / windows : 0;
}

TEST(Renderer, PixelCentreOnTheWestFaceIsWhereProjectPutsIt) {
  const Renderer renderer(test_scene());
  for (const double east : {-400.0, -250.0, -100.0}) {
    const Pose pose = approach(east);
    const RenderedFrame f = renderer.render(pose, 0);
    for (const cv::Point pixel : {cv::Point(320, 240), cv::Point(290, 210), cv::Point(365, 280)}) {
      // The exact point on the face (east = -40) seen through this pixel centre.
      const Ray ray = pixel_to_ray(renderer.camera(), pose, renderer.gimbal(), pixel);
      const Eigen::Vector3d p =
          ray.origin + ((-40 - ray.origin.y()) / ray.direction.y()) * ray.direction;
      ASSERT_LT(std::abs(p.x()), 40) << "the test pixel must see the west face";
      ASSERT_GT(-p.z(), 0);
      ASSERT_LT(-p.z(), 60);
      const auto back = project(renderer.camera(), pose, renderer.gimbal(), p);
      ASSERT_TRUE(back);
      EXPECT_NEAR(back->x, pixel.x, 1e-6);
      EXPECT_NEAR(back->y, pixel.y, 1e-6);
      EXPECT_EQ(f.object.at<int>(pixel), 1) << "east " << east;
      EXPECT_LT((point_at(f, pixel.x, pixel.y) - p).norm(), 0.02) << "east " << east;
    }
  }
}

TEST(Renderer, BoxCornerSeparatesFaceFromSky) {
  const Renderer renderer(test_scene());
  const Pose pose = approach(-250);
  const RenderedFrame f = renderer.render(pose, 0);
  // The west face's top north corner: the top-left corner of the face in the image (camera right is
  // south).
  const auto c = project(renderer.camera(), pose, renderer.gimbal(), Eigen::Vector3d(40, -40, -60));
  ASSERT_TRUE(c);
  const int u = static_cast<int>(std::lround(c->x)), v = static_cast<int>(std::lround(c->y));
  EXPECT_EQ(f.object.at<int>(v + 2, u + 2), 1);
  EXPECT_EQ(f.object.at<int>(v - 2, u - 2), kSky);
  EXPECT_EQ(f.object.at<int>(v - 2, u + 2), kSky);  // above the roof line
  EXPECT_NE(f.object.at<int>(v + 2, u - 2), 1);     // north of the face
  EXPECT_LT((point_at(f, u + 2, v + 2) - Eigen::Vector3d(40, -40, -60)).norm(), 1.5);
}

TEST(Renderer, TraceThroughProjectedPixelReturnsThePoint) {
  const Renderer renderer(test_scene());
  const Pose pose = approach(-250);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(12.3, -40, -25.7), Eigen::Vector3d(-37.1, -40, -59.5),
        Eigen::Vector3d(5, -150, 0)}) {
    const auto pixel = project(renderer.camera(), pose, renderer.gimbal(), p);
    ASSERT_TRUE(pixel);
    const Hit hit = renderer.trace(pose, *pixel);
    EXPECT_EQ(hit.object, p.y() == -40 ? 1 : kTerrain);
    EXPECT_LT((hit.point - p).norm(), 1e-6) << hit.point.transpose();
    EXPECT_NEAR(hit.distance, (p - camera_centre(pose, renderer.gimbal())).norm(), 1e-6);
  }
  // Straight up: nothing.
  const Hit sky = renderer.trace(Ray{Eigen::Vector3d(0, -300, -40), Eigen::Vector3d(0, 0, -1)});
  EXPECT_EQ(sky.object, kSky);
  EXPECT_TRUE(std::isnan(sky.point.x()));
  EXPECT_TRUE(std::isinf(sky.distance));
}

TEST(Renderer, BuildingHasTextureNearAndFarAndSkyIsUniform) {
  const Renderer renderer(test_scene(0.0));  // no image noise: contrast is the texture's own
  for (const double east : {-340.0, -100.0, -60.0}) {  // 300, 60 and 20 m before the face
    const RenderedFrame f = renderer.render(approach(east), 3);
    std::printf("range %.0f m: local contrast building %.2f ground %.2f\n", -40 - east,
                local_contrast(f, 1), local_contrast(f, kTerrain));
    EXPECT_GT(local_contrast(f, 1), 4.0) << "east " << east;
    if (east < -300) {
      EXPECT_GT(local_contrast(f, kTerrain), 1.0);
    }
    const cv::Mat sky = f.object == kSky;
    if (east > -300) continue;  // the face fills the view
    ASSERT_GT(cv::countNonZero(sky), 1000);
    double lo, hi;
    cv::minMaxLoc(f.image, &lo, &hi, nullptr, nullptr, sky);
    EXPECT_EQ(lo, 200);
    EXPECT_EQ(hi, 200);
  }
}

TEST(Renderer, SkyPixelsHaveNaNPoints) {
  const Renderer renderer(test_scene());
  const RenderedFrame f = renderer.render(approach(-400), 0);
  int sky = 0;
  for (int v = 0; v < f.image.rows; ++v)
    for (int u = 0; u < f.image.cols; ++u) {
      const bool is_sky = f.object.at<int>(v, u) == kSky;
      EXPECT_EQ(is_sky, std::isnan(f.points.at<cv::Vec3f>(v, u)[0])) << u << "," << v;
      sky += is_sky;
    }
  EXPECT_EQ(f.object.at<int>(0, 0), kSky);
  EXPECT_EQ(f.object.at<int>(479, 0), kTerrain);
  EXPECT_GT(sky, 640 * 100);
}

TEST(Renderer, SameBitsAtEveryThreadCountAndOnRepeat) {
  const ThreadsGuard restore;
  const Renderer renderer(test_scene());
  const Pose pose = approach(-180);
  set_num_threads(1);
  const RenderedFrame one = renderer.render(pose, 7);
  set_num_threads(2);
  const RenderedFrame two = renderer.render(pose, 7);
  RenderedFrame again;
  renderer.render(pose, 7, again);
  for (const RenderedFrame* f : {&two, static_cast<const RenderedFrame*>(&again)}) {
    EXPECT_TRUE(same_bits(one.image, f->image));
    EXPECT_TRUE(same_bits(one.points, f->points));
    EXPECT_TRUE(same_bits(one.object, f->object));
  }
  // The noise changes with the frame index, nothing else does.
  const RenderedFrame next = renderer.render(pose, 8);
  EXPECT_FALSE(same_bits(one.image, next.image));
  EXPECT_TRUE(same_bits(one.points, next.points));
  cv::Mat diff;
  cv::absdiff(one.image, next.image, diff);
  double worst;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LE(worst, 12);
}

TEST(Renderer, ImageNoiseIsGaussianWithTheScenarioSigma) {
  Scenario s = test_scene(2.0);
  s.obstacles.clear();
  const Renderer renderer(s);
  Pose up = approach(-400);
  up.pitch = 1.2;  // looking up: all sky
  const RenderedFrame f = renderer.render(up, 5);
  ASSERT_EQ(cv::countNonZero(f.object == kSky), 640 * 480);
  cv::Mat grey;
  f.image.convertTo(grey, CV_64F, 1, -200);
  cv::Scalar mean, sd;
  cv::meanStdDev(grey, mean, sd);
  EXPECT_NEAR(mean[0], 0, 0.02);
  EXPECT_NEAR(sd[0], std::sqrt(4 + 1.0 / 12), 0.02);  // sigma 2 plus the rounding's 1/12
  EXPECT_NEAR(cv::countNonZero(cv::abs(grey) > 4.5) / (640.0 * 480), 0.0244,
              0.003);  // two-sided tail P(|z| > 2.25)
}

TEST(Renderer, CylinderRendersWhereItStands) {
  const Renderer renderer(cylinder_scene());
  const Pose pose = approach(-200);
  const RenderedFrame f = renderer.render(pose, 0);
  const auto pixel_of = [&](const Eigen::Vector3d& p) {
    const auto q = project(renderer.camera(), pose, renderer.gimbal(), p);
    return cv::Point(static_cast<int>(std::lround(q->x)), static_cast<int>(std::lround(q->y)));
  };
  const cv::Point front = pixel_of({0, -20, -30});
  EXPECT_EQ(f.object.at<int>(front), 1);
  const Eigen::Vector3d seen = point_at(f, front.x, front.y);
  EXPECT_NEAR(std::hypot(seen.x(), seen.y()), 20, 1e-3);
  EXPECT_LT((seen - Eigen::Vector3d(0, -20, -30)).norm(), 0.5);
  EXPECT_EQ(f.object.at<int>(pixel_of({19, 0, -30})), 1);  // inside the silhouette
  EXPECT_EQ(f.object.at<int>(pixel_of({-19, 0, -30})), 1);
  EXPECT_NE(f.object.at<int>(pixel_of({22, 0, -30})), 1);  // beside it
  EXPECT_NE(f.object.at<int>(pixel_of({-22, 0, -30})), 1);
  EXPECT_EQ(f.object.at<int>(pixel_of({0, -20, -49})), 1);  // below the top
  EXPECT_EQ(f.object.at<int>(pixel_of({0, -20, -51.5})), kSky);
  EXPECT_GT(local_contrast(f, 1), 4.0);
  // Exact truth on the curved surface.
  const Eigen::Vector3d p(10, -std::sqrt(300.0), -20);
  const Hit hit = renderer.trace(pose, *project(renderer.camera(), pose, renderer.gimbal(), p));
  EXPECT_EQ(hit.object, 1);
  EXPECT_LT((hit.point - p).norm(), 1e-6);
}

TEST(Renderer, YawedBoxAndDistortedCameraAgreeWithTheCameraModel) {
  Scenario s = test_scene();
  s.obstacles[0].yaw = 0.4;
  s.camera.camera.distortion = {-0.12, 0.03, 0.001, -0.0005};
  const Renderer renderer(s);
  const Pose pose = approach(-150);
  const RenderedFrame f = renderer.render(pose, 0);
  for (const cv::Point pixel :
       {cv::Point(10, 300), cv::Point(320, 240), cv::Point(630, 470), cv::Point(600, 20)}) {
    const Hit hit = renderer.trace(pose, pixel);
    EXPECT_EQ(f.object.at<int>(pixel), hit.object);
    if (hit.object != kSky) {
      EXPECT_LT((point_at(f, pixel.x, pixel.y) - hit.point).norm(), 1e-3 * (1 + hit.distance));
    }
  }
  const Eigen::Vector3d corner(40 * std::cos(0.4) + 40 * std::sin(0.4),
                               40 * std::sin(0.4) - 40 * std::cos(0.4), -30);
  const auto c = project(renderer.camera(), pose, renderer.gimbal(), corner);
  ASSERT_TRUE(c);
  const Hit hit = renderer.trace(pose, *c);
  EXPECT_LT((hit.point - corner).norm(), 1e-4);
}

// Not a check: SIGHTLINE_RENDER_PREVIEW=<folder> writes the default frames at 300 m and 60 m, and a
// facade box beside a cylinder, for a look at the textures.
TEST(Renderer, WritesPreviewImagesWhenAsked) {
  const char* folder = std::getenv("SIGHTLINE_RENDER_PREVIEW");
  if (!folder) GTEST_SKIP() << "set SIGHTLINE_RENDER_PREVIEW to a folder to write previews";
  const Renderer renderer(test_scene());
  for (const double range : {300.0, 60.0}) {
    const RenderedFrame f = renderer.render(approach(-40 - range), 0);
    cv::imwrite(
        std::string(folder) + "/render_" + std::to_string(static_cast<int>(range)) + "m.png",
        f.image);
  }
  Scenario s = cylinder_scene();
  s.obstacles[0].north = 45;
  Obstacle facade;
  facade.north = -40;
  facade.size_north = facade.size_east = 40;
  facade.height = 45;
  facade.yaw = 0.3;
  facade.texture = Texture::Facade;
  s.obstacles.push_back(facade);
  const RenderedFrame f = Renderer(s).render(approach(-160), 0);
  cv::imwrite(std::string(folder) + "/render_facade_cylinder.png", f.image);
}

}  // namespace
}  // namespace sightline::sim
