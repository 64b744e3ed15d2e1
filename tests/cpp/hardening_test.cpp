// The edges of the input domain (issue 10): each case once crashed, hung or silently returned
// garbage. Every one must now give either a correct result within the promised complexity or an
// Error that names the argument.
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/features.hpp"
#include "sightline/geometry.hpp"
#include "sightline/guidance.hpp"
#include "sightline/harris.hpp"
#include "sightline/mapping.hpp"
#include "sightline/terrain.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

// Runs f and checks that it throws sightline::Error whose message contains `part`.
void expect_error(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no Error; expected one mentioning '" << part << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

class TempDir {
 public:
  TempDir()
      : path_(std::filesystem::temp_directory_path() /
              ("sightline_hardening_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

TEST(Hardening, TerrainCoordinatesBeyondFloatRangeAreErrorsNotEmbreeAborts) {
  const Terrain flat = Terrain::flat(0);
  // 1e39 is a finite double but an infinite float: Embree aborted the process on it.
  expect_error([&] { (void)flat.height_at(1e39, 0); }, "beyond +-1e9 m");
  expect_error([&] { (void)flat.height_at(0, -1e39); }, "beyond +-1e9 m");
  expect_error([&] { (void)flat.height_at(NAN, 0); }, "not finite");
  expect_error([&] { (void)flat.lowest_ground({1e39, 0}, 10); }, "lowest_ground");
  expect_error(
      [&] {
        (void)flat.raycast(
            std::vector<Ray>{{Eigen::Vector3d(0, 0, -1e39), Eigen::Vector3d(0, 0, 1)}});
      },
      "ray 0's origin");
  expect_error(
      [&] {
        (void)flat.raycast(
            std::vector<Ray>{{Eigen::Vector3d(0, 0, -10), Eigen::Vector3d(0, 0, 1e39)}});
      },
      "ray 0's direction");
  expect_error(
      [&] {
        (void)flat.raycast(
            std::vector<Ray>{{Eigen::Vector3d(0, 0, -10), Eigen::Vector3d(0, 0, 1e-300)}});
      },
      "ray 0's direction");
  expect_error([] { (void)Terrain::flat(1e39); }, "altitude");
  expect_error([] { (void)Terrain::flat(0, 1e39); }, "half_extent");
  const std::vector<Eigen::Vector3d> far = {{0, 0, 0}, {1e39, 0, 0}, {0, 1, 0}};
  const std::vector<Eigen::Vector3i> tri = {{0, 1, 2}};
  expect_error([&] { (void)Terrain::from_triangles(far, tri); }, "beyond +-1e9 m");
  // Inside the domain, a large but valid query still answers.
  EXPECT_NEAR(*Terrain::flat(7, 1e8).height_at(9e7, -9e7), 7, 1e-3);
}

TEST(Hardening, MalformedMeshFilesAreRejectedQuickly) {
  const TempDir dir;
  // An element count no file could hold, and properties-free elements with a huge count: both once
  // looped for as long as the count said.
  const std::string huge =
      dir.file("huge.ply",
               "ply\nformat binary_little_endian 1.0\nelement vertex 999999999999999\n"
               "property float x\nproperty float y\nproperty float z\nend_header\n0000");
  expect_error([&] { (void)Terrain::from_mesh(huge); }, "claims 999999999999999 entries");
  const std::string empty_element =
      dir.file("noprops.ply", "ply\nformat ascii 1.0\nelement junk 999999999999999\nend_header\n");
  expect_error([&] { (void)Terrain::from_mesh(empty_element); }, "no properties");
  expect_error(
      [&] {
        (void)Terrain::from_mesh(
            dir.file("neg.ply", "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n"));
      },
      "malformed PLY element line");
  expect_error(
      [&] {
        (void)Terrain::from_mesh(
            dir.file("nohead.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"));
      },
      "no end_header");
  // An OBJ polygon of 300 vertices: tinyobjloader counts them in a byte, so the faces after it were
  // read from the wrong indices.
  std::string obj;
  for (int i = 0; i < 300; ++i) {
    const double a = 2 * std::numbers::pi * i / 300;
    obj +=
        "v " + std::to_string(10 * std::cos(a)) + " " + std::to_string(10 * std::sin(a)) + " 0\n";
  }
  obj += "f";
  for (int i = 1; i <= 300; ++i)
    obj.append(" ").append(std::to_string(i));  // not " " + s: GCC 12's bogus -Wrestrict
  obj += "\nf 1 2 3\n";
  expect_error([&] { (void)Terrain::from_mesh(dir.file("big.obj", obj)); },
               "more than 255 vertices");
  // 255 is still fine: the disc's centre is on the ground.
  std::string ok;
  for (int i = 0; i < 255; ++i) {
    const double a = 2 * std::numbers::pi * i / 255;
    ok += "v " + std::to_string(10 * std::cos(a)) + " " + std::to_string(10 * std::sin(a)) + " 2\n";
  }
  ok += "f";
  for (int i = 1; i <= 255; ++i) ok.append(" ").append(std::to_string(i));
  ok += "\n";
  const Terrain disc = Terrain::from_mesh(dir.file("ok.obj", ok));
  EXPECT_EQ(disc.triangle_count(), 253u);
  EXPECT_NEAR(*disc.height_at(0.5, 0.5), 2, 1e-4);
}

// Single linkage promised O(n log n); 1e5 identical points sat in one grid cell and took O(n^2).
TEST(Hardening, SingleLinkageOnDuplicatesAndDenseClumpsIsFast) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector3d> same(100000, Eigen::Vector3d(3, -4, 5));
  const std::vector<int> labels = cluster(same, 1.0);
  for (int l : labels) ASSERT_EQ(l, 0);
  // Two dense clumps 1.5 thresholds apart stay two clusters; a bridge point joins them.
  std::vector<Eigen::Vector3d> clumps;
  for (int i = 0; i < 20000; ++i) clumps.emplace_back(1e-6 * (i % 100), 1e-6 * (i / 100), 0);
  for (int i = 0; i < 20000; ++i) clumps.emplace_back(1.5 + 1e-6 * (i % 100), 1e-6 * (i / 100), 0);
  const std::vector<int> two = cluster(clumps, 1.0);
  EXPECT_EQ(two.front(), 0);
  EXPECT_EQ(two.back(), 1);
  clumps.emplace_back(0.75, 0, 0);
  const std::vector<int> one = cluster(clumps, 1.0);
  EXPECT_EQ(one.back(), 0);
  EXPECT_EQ(one[20000], 0);
  // A generous bound (the quadratic version took minutes): this is a complexity check, not a
  // timing.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 60.0);
  // The grid's cell index must fit: coordinates a quadrillion thresholds out are an Error.
  const std::vector<Eigen::Vector3d> far = {{0, 0, 0}, {1e9, 0, 0}};
  expect_error([&] { (void)cluster(far, 1e-7); }, "too small for point 1");
  // Beyond the mapping domain every linkage refuses the point (complete and average linkage once
  // indexed their distance matrix with -1 when every distance overflowed: a double free).
  const std::vector<Eigen::Vector3d> huge = {{0, 0, 0}, {1e200, 0, 0}};
  for (Linkage l : {Linkage::Single, Linkage::Complete, Linkage::Average})
    expect_error([&] { (void)cluster(huge, 1.0, l); },
                 "point 1 is not finite or lies beyond +-1e9 m");
}

TEST(Hardening, PathCrossingOutsideItsDomainIsAnErrorNotACrossing) {
  Cylinder c;
  c.centre = {1e160, 0};
  c.radius = 10;
  c.top = -50;
  // The squares overflowed to NaN and the cylinder was reported crossed, so avoidance steered round
  // it.
  expect_error([&] { (void)path_crossing(c, {0, 0, -20}, {100, 0, -20}); }, "cylinder 0");
  c.centre = {50, 0};
  expect_error([&] { (void)path_crossing(c, {0, 0, -20}, {1e300, 0, -20}); }, "from and to");
  expect_error([&] { (void)path_crossing(c, {0, 0, -20}, {100, 0, -20}, 1e300); }, "margin");
  c.radius = -1;
  expect_error([&] { (void)path_crossing(c, {0, 0, -20}, {100, 0, -20}); }, "radius >= 0");
  c.radius = 10;
  const auto hit = path_crossing(c, {0, 0, -20}, {100, 0, -20});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 40, 1e-9);
}

TEST(Hardening, RayParametersOutsideTheirRangeAreErrors) {
  const Ray a{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  const Ray b{Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, -0.1, 0)};
  EXPECT_EQ(closest_points(a, b).status, RayStatus::Ok);
  // Beyond pi/2 the parallel test compared against a falling sine; NaN passed every test.
  for (double bad : {2.0, 1e300, -0.1, double(NAN)}) {
    expect_error([&] { (void)closest_points(a, b, bad); },
                 "closest_points: min_angle must be in [0, pi/2]");
    expect_error(
        [&] {
          (void)triangulate(std::vector<Ray>{a, b}, 1e-3, bad);
        },
        "triangulate: min_angle");
  }
  expect_error(
      [&] {
        (void)intersect_rays({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, -0.1, 0}, 2.0);
      },
      "intersect_rays: min_angle");
  expect_error([&] { (void)triangulate(std::vector<Ray>{a, b}, NAN); }, "sigma_angle");
  // Exactly parallel rays at the edge of the range are reported, not turned into NaN.
  const Ray c{Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0)};
  EXPECT_EQ(closest_points(a, c, std::numbers::pi / 2).status, RayStatus::Parallel);
  EXPECT_EQ(closest_points(a, c, 0).status, RayStatus::Parallel);
}

TEST(Hardening, VehicleModelStepsAreBoundedAndStable) {
  const VehicleModel model;
  VehicleState s;
  s.airspeed = 13;
  const VehicleCommand hold{0, 0, 13};
  // A huge dt once looped for ever (or, past ~1e8 s, overflowed the step count and returned the
  // state unmoved).
  expect_error([&] { (void)model.step(s, hold, 1e12); }, "dt must be in (0, 3600]");
  expect_error([&] { (void)model.step(s, hold, 3600.5); }, "dt must be in (0, 3600]");
  const VehicleState hour = model.step(s, hold, 3600);
  EXPECT_NEAR(hour.north, 13.0 * 3600, 1e-6 * 13 * 3600);
  // Large gains made the fixed 0.05 s RK4 step diverge (airspeed -8272 m/s); within the allowed
  // bandwidths the response settles on the command.
  VehicleParams fast;
  fast.alpha_course = fast.alpha_altitude = fast.alpha_airspeed = 100;
  const VehicleModel quick(fast);
  const VehicleState settled = quick.step(s, {0.3, 25, 20}, 10);
  EXPECT_NEAR(settled.airspeed, 20, 1e-6);
  EXPECT_NEAR(settled.course, 0.3, 1e-6);
  EXPECT_NEAR(settled.altitude, 25, 1e-6);
  VehicleParams too_fast = fast;
  too_fast.alpha_airspeed = 1e4;
  expect_error([&] { (void)VehicleModel(too_fast); }, "(0, 100]");
}

// The window-fits test added the half-width to a position near INT_MAX, overflowed and passed: the
// kernels then read far outside the frame (SIGSEGV on every backend).
TEST(Hardening, CorrelationWindowsNearIntMaxAreOutsideTheFrame) {
  const cv::Mat a(64, 64, CV_8UC1, cv::Scalar(7));
  constexpr int kMax = std::numeric_limits<int>::max(), kMin = std::numeric_limits<int>::min();
  for (const cv::Point p :
       {cv::Point(kMax, 60), cv::Point(30, kMax), cv::Point(kMin, 30), cv::Point(30, kMin)}) {
    for (Backend b : {Backend::Scalar, Backend::Simd}) {
      CorrelationOptions o;
      o.backend = b;
      expect_error(
          [&] {
            (void)correlation_surface(a, a, p, {30, 30}, o);
          },
          "correlation_surface: the 11x11 template");
      expect_error(
          [&] {
            (void)correlation_surface(a, a, {30, 30}, p, o);
          },
          "correlation_surface: the search area");
    }
  }
}

// Found by the Python property tests (tests/python/test_properties.py).
TEST(Hardening, RaysFromExtremePixelsAndDirections) {
  const Camera camera{500, 500, 32, 24, 64, 48, {}};
  // A far pixel's (x, y, 1) overflowed the norm: a zero direction came back.
  expect_error(
      [&] {
        (void)pixel_to_ray(camera, Pose{}, Gimbal{}, {1e300, 1e300});
      },
      "beyond +-1e9 px");
  const Ray far = pixel_to_ray(camera, Pose{}, Gimbal{}, {1e8, 24});
  EXPECT_NEAR(far.direction.norm(), 1.0, 1e-12);
  // A lens whose model does not invert at a pixel is an Error, not a NaN ray.
  const Camera wild{50, 50, 0, 57, 1, 115, {0, 0, 0, 0, 0, 0, 0, 0.03125}};
  try {
    const Ray r = pixel_to_ray(wild, Pose{}, Gimbal{}, {0, 0});
    EXPECT_TRUE(r.direction.allFinite());
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be undistorted"), std::string::npos) << e.what();
  }
  // Directions of length 1e300 are directions (the plain norm overflowed to "behind the camera").
  const RayIntersection x = intersect_rays({0, 0, 0}, {1e300, 0, 0}, {0, 1, 0}, {1e300, -1e300, 0});
  EXPECT_NEAR((x.point - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  // So are subnormal ones: only an exactly zero direction has no length.
  const RayIntersection tiny = intersect_rays({0, 0, 0}, {5e-324, 0, 0}, {0, 1, 0}, {1, -1, 0});
  EXPECT_NEAR((tiny.point - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  expect_error(
      [] {
        (void)intersect_rays({0, 0, 0}, {0, 0, 0}, {0, 1, 0}, {1, -1, 0});
      },
      "v1 has zero length");
  // sigma_angle at the extremes made the covariance NaN.
  const std::vector<Ray> rays = {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)},
                                 {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, -1, 0)}};
  for (double bad : {5e-324, 1e300})
    expect_error([&] { (void)triangulate(rays, bad); }, "sigma_angle must be in [1e-12, 1]");
  EXPECT_TRUE(triangulate(rays, 1e-12).covariance.allFinite());
}

TEST(Hardening, CirclesCylindersAndTerrainAtTheEdgeOfTheDomain) {
  const std::vector<Eigen::Vector2d> wide = {{1e300, 0}, {-1e300, 0}, {0, 1e300}};
  expect_error([&] { (void)minimum_enclosing_circle(wide); }, "beyond +-1e9 m");
  const std::vector<Eigen::Vector2d> edge = {{1e9, 0}, {-1e9, 0}, {0, 1e9}};
  EXPECT_NEAR(minimum_enclosing_circle(edge).radius, 1e9, 1);
  const std::vector<Eigen::Vector3d> points = {{1e300, 0, 0}, {-1e300, 0, 1e300}};
  const std::vector<int> labels = {0, 0};
  expect_error([&] { (void)bounding_cylinders(points, labels); }, "bounding_cylinders: point 0");
  // A cylinder as wide as the domain still gets its floor (samples past the edge are moved onto
  // it).
  const std::vector<Eigen::Vector3d> span = {{1e9, 0, -5}, {-1e9, 0, -5}};
  const Terrain flat = Terrain::flat(0, 1e9);
  const std::vector<Cylinder> c = bounding_cylinders(span, labels, &flat);
  ASSERT_EQ(c.size(), 1u);
  ASSERT_TRUE(c[0].floor.has_value());
  EXPECT_NEAR(*c[0].floor, 0, 1e-6);
  // A terrain whose top lies within a metre of the domain's edge answers its own height queries
  // (they once started from a point beyond the edge and were refused).
  EXPECT_NEAR(*Terrain::flat(1e9 - 1).height_at(0, 0), 1e9 - 1, 64);
}

TEST(Hardening, SelectionWithSpacingOrCountsNearIntMax) {
  cv::Mat img(40, 40, CV_8UC1);
  cv::randu(img, 0, 256);
  const cv::Mat r = harris(img);
  FeatureOptions o;
  o.margin = 0;
  o.min_relative_strength = 0;
  // The suppression grid's size overflowed (SIGSEGV); a spacing wider than the image admits one
  // pick.
  o.min_distance = std::numeric_limits<int>::max();
  EXPECT_EQ(select_features(r, o).size(), 1u);
  // Room was reserved for max_features picks (std::bad_alloc); there are only so many candidates.
  o.min_distance = 1;
  o.max_features = std::numeric_limits<int>::max();
  const std::vector<Feature> all = select_features(r, o);
  EXPECT_GT(all.size(), 10u);
  EXPECT_LT(all.size(), 40u * 40u);
}

// The top-up once scanned every track for every candidate (quadratic in a huge target count); the
// grid that replaced it must keep the rule: no new track within min_distance of any other track.
TEST(Hardening, TrackerTopUpKeepsItsSpacingWithManyTracks) {
  cv::Mat frame(240, 320, CV_8UC1);
  cv::randu(frame, 0, 256);
  TrackerOptions o;
  o.target_count = 1000000;
  o.features.min_distance = 3;
  o.features.margin = 13;
  o.features.min_relative_strength = 0;
  Tracker tracker(o);
  tracker.update(frame);
  cv::Mat next;
  cv::warpAffine(frame, next, cv::Matx23d(1, 0, 0.4, 0, 1, -0.3), frame.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT_101);
  const std::vector<Track>& tracks = tracker.update(next);
  ASSERT_GT(tracks.size(), 1000u);
  int fresh = 0;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    if (tracks[i].age > 0)
      continue;  // found in this frame: it must keep its distance from all others
    ++fresh;
    for (std::size_t j = 0; j < tracks.size(); ++j) {
      if (i == j) continue;
      const cv::Point2d d = tracks[i].position() - tracks[j].position();
      ASSERT_GT(std::max(std::abs(d.x), std::abs(d.y)), 3.0)
          << "tracks " << tracks[i].id << " and " << tracks[j].id;
    }
  }
  EXPECT_GT(fresh, 0);
  // A k whose response overflows to infinity is refused up front, naming k.
  TrackerOptions huge;
  huge.harris.k = 1e300;
  expect_error([&] { Tracker{huge}; }, "k (the Harris constant)");
}

// set_num_threads() from one thread while others run strips: the arena being replaced must outlive
// the calls inside it (it was destroyed under them), and every result keeps its bits.
TEST(Hardening, ChangingTheThreadCountWhileOthersRunIsSafe) {
  const cv::Mat image = test::make_mat(640, 480, test::Texture::Natural, 5);
  HarrisOptions o;
  o.backend = Backend::Simd;
  set_num_threads(1);
  const cv::Mat expected = harris(image, o);
  std::atomic<bool> stop{false};
  std::atomic<int> calls{0}, wrong{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 3; ++w)
    workers.emplace_back([&] {
      while (!stop.load()) {
        const cv::Mat r = harris(image, o);
        wrong += cv::norm(r, expected, cv::NORM_INF) != 0;
        ++calls;
      }
    });
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
  for (int k = 0; std::chrono::steady_clock::now() < until || calls.load() < 100; ++k)
    set_num_threads(1 + k % 3);
  stop = true;
  for (std::thread& t : workers) t.join();
  set_num_threads(0);
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_GE(calls.load(), 100);
}

}  // namespace

// A heightmap file is bounded by what its header declares, before any decoding: a few hundred bytes
// claiming a huge image are an Error naming the size, not gigabytes allocated (heightmap_fuzz).
TEST(Hardening, AHeightmapHeaderClaimingAHugeImageIsRefusedBeforeDecoding) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sightline-bomb-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::vector<unsigned char>& bytes) {
    std::ofstream(dir / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return (dir / name).string();
  };
  // A little-endian TIFF whose first IFD says 16388 x 4098 (SHORT values), and nothing else.
  const std::string tiff =
      write("bomb.tiff", {'I',  'I',  42, 0, 8, 0, 0, 0, 2,    0,           //
                          0x00, 0x01, 3,  0, 1, 0, 0, 0, 0x04, 0x40, 0, 0,  // ImageWidth 16388
                          0x01, 0x01, 3,  0, 1, 0, 0, 0, 0x02, 0x10, 0, 0,  // ImageLength 4098
                          0,    0,    0,  0});
  // A PNG whose IHDR says 100000 x 100000.
  const std::string png =
      write("bomb.png",
            {0x89, 'P',  'N',  'G',  '\r', '\n', 0x1a, '\n', 0,  0, 0, 13, 'I', 'H', 'D', 'R',  //
             0x00, 0x01, 0x86, 0xa0, 0x00, 0x01, 0x86, 0xa0, 16, 0, 0, 0,  0});
  for (const auto& [path, size] :
       {std::pair{tiff, "16388 x 4098"}, std::pair{png, "100000 x 100000"}}) {
    try {
      Terrain::from_heightmap_file(path, HeightmapGeometry{});
      ADD_FAILURE() << path << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("declares ") + size), std::string::npos)
          << e.what();
    }
  }
  // The bound is the caller's to lower: a real 16-bit heightmap under it loads, over it does not.
  cv::Mat values(40, 30, CV_16UC1, cv::Scalar(1000));
  const std::string small = (dir / "small.png").string();
  ASSERT_TRUE(cv::imwrite(small, values));
  EXPECT_NO_THROW(Terrain::from_heightmap_file(small, HeightmapGeometry{}, 1200));
  EXPECT_THROW(Terrain::from_heightmap_file(small, HeightmapGeometry{}, 1199), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace sightline
