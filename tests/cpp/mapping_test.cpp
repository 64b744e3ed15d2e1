// Clustering (against a naive O(n^3) agglomeration), enclosing circles, cylinders, crossings,
// terrain and the feature map.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <cstdint>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "sightline/mapping.hpp"
#include "sightline/terrain.hpp"
#include "sightline/types.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

// The textbook agglomeration: merge the two closest clusters while they are within t.
std::vector<int> naive_clusters(const std::vector<Eigen::Vector3d>& p, double t, Linkage linkage) {
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < static_cast<int>(p.size()); ++i) groups.push_back({i});
  const auto link = [&](const std::vector<int>& a, const std::vector<int>& b) {
    double best = linkage == Linkage::Single ? std::numeric_limits<double>::infinity() : 0, sum = 0;
    for (int i : a)
      for (int j : b) {
        const double d = (p[i] - p[j]).norm();
        if (linkage == Linkage::Single)
          best = std::min(best, d);
        else if (linkage == Linkage::Complete)
          best = std::max(best, d);
        sum += d;
      }
    return linkage == Linkage::Average ? sum / (a.size() * b.size()) : best;
  };
  while (groups.size() > 1) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t bi = 0, bj = 0;
    for (std::size_t i = 0; i < groups.size(); ++i)
      for (std::size_t j = i + 1; j < groups.size(); ++j) {
        const double d = link(groups[i], groups[j]);
        if (d < best) best = d, bi = i, bj = j;
      }
    if (best > t) break;
    groups[bi].insert(groups[bi].end(), groups[bj].begin(), groups[bj].end());
    groups.erase(groups.begin() + static_cast<long>(bj));
  }
  std::vector<int> label(p.size());
  for (std::size_t g = 0; g < groups.size(); ++g)
    for (int i : groups[g]) label[i] = static_cast<int>(g);
  return label;
}

// Whether two labelings describe the same partition.
bool same_partition(const std::vector<int>& a, const std::vector<int>& b) {
  std::map<int, int> ab, ba;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (ab.count(a[i]) && ab[a[i]] != b[i]) return false;
    if (ba.count(b[i]) && ba[b[i]] != a[i]) return false;
    ab[a[i]] = b[i];
    ba[b[i]] = a[i];
  }
  return true;
}

std::vector<Eigen::Vector3d> blobs(std::mt19937& rng, int n, int centres, double spread) {
  std::uniform_real_distribution<double> where(-100, 100);
  std::normal_distribution<double> noise(0, spread);
  std::vector<Eigen::Vector3d> c(centres), p;
  for (auto& x : c) x = Eigen::Vector3d(where(rng), where(rng), where(rng) / 4);
  for (int i = 0; i < n; ++i)
    p.push_back(c[i % centres] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  return p;
}

TEST(Clustering, EveryLinkageEqualsTheNaiveAgglomeration) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  for (int round = 0; round < 12; ++round) {
    const auto p =
        blobs(rng, std::uniform_int_distribution<int>(1, 90)(rng), 1 + round % 6, 2 + round);
    const double t = std::uniform_real_distribution<double>(0.5, 25)(rng);
    for (Linkage l : {Linkage::Single, Linkage::Complete, Linkage::Average}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " round " << round << " "
                                        << linkage_name(l) << " t " << t);
      EXPECT_TRUE(same_partition(cluster(p, t, l), naive_clusters(p, t, l)));
    }
  }
}

TEST(Clustering, LabelsInOrderOfFirstPointAndSmallClustersDropped) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0},     {100, 0, 0}, {1, 0, 0},
                                          {100.5, 0, 0}, {50, 50, 0}, {2, 0, 0}};
  EXPECT_EQ(cluster(p, 1.5), (std::vector<int>{0, 1, 0, 1, 2, 0}));
  EXPECT_EQ(cluster(p, 1.5, Linkage::Single, 2), (std::vector<int>{0, 1, 0, 1, -1, 0}));
  EXPECT_EQ(cluster(p, 1.5, Linkage::Single, 3), (std::vector<int>{0, -1, 0, -1, -1, 0}));
  EXPECT_TRUE(cluster({}, 1.0).empty());
  // Coincident points at threshold 0 merge; others do not.
  const std::vector<Eigen::Vector3d> q = {{1, 1, 1}, {2, 2, 2}, {1, 1, 1}};
  EXPECT_EQ(cluster(q, 0.0), (std::vector<int>{0, 1, 0}));
  EXPECT_THROW(cluster(p, -1), Error);
  EXPECT_THROW(cluster(p, NAN), Error);
  EXPECT_THROW(cluster(p, 1, Linkage::Single, 0), Error);
  EXPECT_THROW(cluster(std::vector<Eigen::Vector3d>{{NAN, 0, 0}}, 1), Error);
  EXPECT_THROW(parse_linkage("ward"), Error);
}

TEST(MinimumEnclosingCircle, EqualsTheBruteForceCircle) {
  const std::uint32_t seed = test::test_seed();
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 10);
  for (int round = 0; round < 30; ++round) {
    std::vector<Eigen::Vector2d> p(1 + round * 3);
    for (auto& x : p) x = Eigen::Vector2d(g(rng), 0.3 * g(rng));
    const Circle c = minimum_enclosing_circle(p);
    // Brute force: the smallest circle through 2 or 3 of the points that contains them all.
    double best = p.size() == 1 ? 0 : std::numeric_limits<double>::infinity();
    const auto contains_all = [&](Eigen::Vector2d centre, double r) {
      return std::all_of(p.begin(), p.end(),
                         [&](const auto& q) { return (q - centre).norm() <= r + 1e-9; });
    };
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const Eigen::Vector2d m = 0.5 * (p[i] + p[j]);
        if (contains_all(m, (p[i] - m).norm())) best = std::min(best, (p[i] - m).norm());
        for (std::size_t k = j + 1; k < p.size(); ++k) {
          const Eigen::Vector2d a = p[i], b = p[j], cc = p[k];
          const double d =
              2 * (a.x() * (b.y() - cc.y()) + b.x() * (cc.y() - a.y()) + cc.x() * (a.y() - b.y()));
          if (std::abs(d) < 1e-12) continue;
          const Eigen::Vector2d o(
              (a.squaredNorm() * (b.y() - cc.y()) + b.squaredNorm() * (cc.y() - a.y()) +
               cc.squaredNorm() * (a.y() - b.y())) /
                  d,
              (a.squaredNorm() * (cc.x() - b.x()) + b.squaredNorm() * (a.x() - cc.x()) +
               cc.squaredNorm() * (b.x() - a.x())) /
                  d);
          if (contains_all(o, (a - o).norm())) best = std::min(best, (a - o).norm());
        }
      }
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " points " << p.size());
    EXPECT_NEAR(c.radius, best, 1e-9 * (1 + best));
    EXPECT_TRUE(contains_all(c.centre, c.radius));
  }
}

TEST(Cylinders, DiscTopAndFloorFromPointsAndTerrain) {
  // Two towers of points; ground at altitude 20 m (NED down -20).
  std::vector<Eigen::Vector3d> p = {
      {0, 0, -50}, {10, 0, -30}, {5, 5, -25}, {200, 200, -70}, {201, 200, -60}};
  const std::vector<int> labels = {0, 0, 0, 1, 1};
  const Terrain ground = Terrain::flat(20.0);
  const auto cyl = bounding_cylinders(p, labels, &ground);
  ASSERT_EQ(cyl.size(), 2u);
  EXPECT_NEAR(cyl[0].centre.x(), 5, 1e-9);
  EXPECT_NEAR(cyl[0].centre.y(), 0, 1e-9);
  EXPECT_NEAR(cyl[0].radius, 5, 1e-9);
  EXPECT_EQ(cyl[0].top, -50);
  ASSERT_TRUE(cyl[0].floor.has_value());
  EXPECT_NEAR(*cyl[0].floor, -20, 1e-4);
  EXPECT_EQ(cyl[1].count, 2);
  const auto open = bounding_cylinders(p, labels);
  EXPECT_FALSE(open[0].floor.has_value());
  const std::vector<Eigen::Vector3d> one = {{3, 4, -10}};
  EXPECT_EQ(bounding_cylinders(one, std::vector<int>{0})[0].radius, 0);  // radius 0 is valid
  EXPECT_THROW(bounding_cylinders(p, std::vector<int>{0, 1}), Error);
}

TEST(Cylinders, PathCrossingRespectsDiscMarginAndHeight) {
  Cylinder c;
  c.centre = {100, 0};
  c.radius = 10;
  c.top = -60;    // 60 m tall
  c.floor = 0.0;  // on the ground at altitude 0
  const Eigen::Vector3d from(0, 0, -40), to(200, 0, -40);
  const auto x = path_crossing(c, from, to);
  ASSERT_TRUE(x.has_value());
  EXPECT_NEAR(x->distance, 90, 1e-9);
  EXPECT_NEAR(x->exit, 110.0 / 200, 1e-12);
  EXPECT_FALSE(path_crossing(c, {0, 15, -40}, {200, 15, -40}).has_value());  // passes beside
  EXPECT_TRUE(
      path_crossing(c, {0, 15, -40}, {200, 15, -40}, 6.0).has_value());    // not with a margin
  EXPECT_FALSE(path_crossing(c, {0, 0, -80}, {200, 0, -80}).has_value());  // passes over
  EXPECT_TRUE(path_crossing(c, {0, 0, -80}, {200, 0, -40}).has_value());   // descending into it
  EXPECT_FALSE(path_crossing(c, {0, 0, -40}, {80, 0, -40}).has_value());   // stops short
  Cylinder far = c;
  far.centre = {150, 0};
  const std::vector<Cylinder> both = {far, c};
  EXPECT_EQ(nearest_crossing(both, from, to), 1u);
}

TEST(Terrain, HeightmapFlatAndMeshesAgree) {
  // A plane rising 0.1 m per metre northward: altitude = 10 + 0.1 north.
  cv::Mat h(21, 31, CV_32FC1);
  HeightmapGeometry g;
  g.origin_north = 100;
  g.origin_east = -50;
  g.cell_size = 5;
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c)
      h.at<float>(r, c) = static_cast<float>(10 + 0.1 * (g.origin_north - r * g.cell_size));
  const Terrain slope = Terrain::from_heightmap(h, g);
  EXPECT_EQ(slope.triangle_count(), 2u * 20 * 30);
  ASSERT_TRUE(slope.height_at(50, 10).has_value());
  EXPECT_NEAR(*slope.height_at(50, 10), 15, 1e-3);
  EXPECT_FALSE(slope.height_at(500, 10).has_value());  // off the map: no ground known
  // 16-bit PNG with a scale and offset.
  const auto dir =
      std::filesystem::temp_directory_path() / ("sightline_terrain_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  cv::Mat h16(h.size(), CV_16UC1);
  h.convertTo(h16, CV_16U, 100.0);  // centimetres
  cv::imwrite((dir / "h.png").string(), h16);
  HeightmapGeometry g16 = g;
  g16.height_scale = 0.01;
  EXPECT_NEAR(*Terrain::from_heightmap_file((dir / "h.png").string(), g16).height_at(50, 10), 15,
              0.01);
  // The same square as OBJ and as PLY: a pyramid's face, altitude = north / 2 on [0, 10]^2.
  {
    std::ofstream obj(dir / "m.obj");
    obj << "v 0 0 0\nv 10 0 5\nv 10 10 5\nv 0 10 0\nf 1 2 3 4\n";
    std::ofstream ply(dir / "m.ply");
    ply << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty "
           "float z\n"
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n10 0 5\n10 "
           "10 5\n0 10 0\n4 0 1 2 3\n";
  }
  for (const char* name : {"m.obj", "m.ply"}) {
    const Terrain mesh = Terrain::from_mesh((dir / name).string());
    EXPECT_EQ(mesh.triangle_count(), 2u) << name;
    EXPECT_NEAR(*mesh.height_at(4, 7), 2, 1e-5) << name;
  }
  // Batched ray casts: straight down from 100 m onto the flat ground at altitude 3.
  const Terrain flat = Terrain::flat(3.0);
  std::vector<Ray> rays;
  for (int i = 0; i < 37; ++i)
    rays.push_back({Eigen::Vector3d(i, -i, -100), Eigen::Vector3d(0, 0, 2)});
  rays.push_back({Eigen::Vector3d(0, 0, -100), Eigen::Vector3d(0, 0, -1)});  // up: misses
  const auto t = flat.raycast(rays);
  for (int i = 0; i < 37; ++i) EXPECT_NEAR(t[i], 97.0 / 2, 1e-4);
  EXPECT_TRUE(std::isinf(t.back()));
  // Bad input names the problem.
  std::ofstream(dir / "bad.ply") << "ply\nformat binary_big_endian 1.0\nend_header\n";
  std::ofstream(dir / "empty.obj") << "";
  EXPECT_THROW(Terrain::from_mesh((dir / "bad.ply").string()), Error);
  EXPECT_THROW(Terrain::from_mesh((dir / "empty.obj").string()), Error);
  EXPECT_THROW(Terrain::from_mesh((dir / "missing.obj").string()), Error);
  EXPECT_THROW(Terrain::from_mesh((dir / "h.png").string()), Error);
  cv::Mat nan_map = h.clone();
  nan_map.at<float>(3, 3) = NAN;
  EXPECT_THROW(Terrain::from_heightmap(nan_map, g), Error);
  EXPECT_THROW(Terrain::from_heightmap(cv::Mat(), g), Error);
  {
    // A TIFF whose header claims 60000 x 60000 pixels, more than imread allows: OpenCV throws, and
    // the caller gets an Error naming the file (found by heightmap_fuzz; it escaped as
    // cv::Exception).
    cv::imwrite((dir / "huge.tiff").string(), h16);
    std::fstream tiff(dir / "huge.tiff", std::ios::in | std::ios::out | std::ios::binary);
    char header[8];
    tiff.read(header, 8);
    ASSERT_EQ(std::string(header, 4), std::string("II*\0", 4));
    std::uint32_t ifd = 0;
    std::memcpy(&ifd, header + 4, 4);
    tiff.seekg(ifd);
    std::uint16_t entries = 0;
    tiff.read(reinterpret_cast<char*>(&entries), 2);
    int patched = 0;
    for (std::uint16_t e = 0; e < entries; ++e) {
      const std::streamoff at = static_cast<std::streamoff>(ifd) + 2 + 12 * e;
      std::uint16_t tag_type[2];
      tiff.seekg(at);
      tiff.read(reinterpret_cast<char*>(tag_type), 4);
      if (tag_type[0] != 256 && tag_type[0] != 257) continue;  // ImageWidth, ImageLength
      tiff.seekp(at + 8);
      if (tag_type[1] == 3) {
        const std::uint16_t v = 60000;
        tiff.write(reinterpret_cast<const char*>(&v), 2);
      } else {
        const std::uint32_t v = 60000;
        tiff.write(reinterpret_cast<const char*>(&v), 4);
      }
      ++patched;
    }
    tiff.close();
    ASSERT_EQ(patched, 2);
    try {
      (void)Terrain::from_heightmap_file((dir / "huge.tiff").string(), g16);
      ADD_FAILURE() << "no error for a TIFF of 60000 x 60000 pixels";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("huge.tiff"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(flat.raycast(std::vector<Ray>{{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0)}}),
               Error);
  std::filesystem::remove_all(dir);
}

TEST(FeatureMap, KeepsTheLatestPointPerTrackAndAgesOldOnesOut) {
  FeatureMap map(5.0);
  map.update({1, {1, 2, 3}, Eigen::Matrix3d::Identity(), 0.0});
  map.update({2, {4, 5, 6}, Eigen::Matrix3d::Identity(), 3.0});
  map.update({1, {1.5, 2, 3}, Eigen::Matrix3d::Identity(), 4.0});
  EXPECT_EQ(map.size(), 2u);
  EXPECT_EQ(map.points()[0].position.x(), 1.5);
  EXPECT_EQ(map.age_out(8.5), 1u);  // track 2, last seen at 3
  EXPECT_EQ(map.points()[0].id, 1);
  EXPECT_THROW(map.update({3, {NAN, 0, 0}, Eigen::Matrix3d::Identity(), 0.0}), Error);
  EXPECT_THROW(FeatureMap(0.0), Error);
}

}  // namespace
}  // namespace sightline
