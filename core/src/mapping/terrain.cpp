// Terrain as an Embree 3 scene, on the library's Embree owners (embree/embree_scene.hpp); the
// meshes it is made of are read in mesh_io.cpp.
#include "sightline/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>

#include <embree3/rtcore.h>
#include <opencv2/imgcodecs.hpp>

#include "embree/embree_scene.hpp"
#include "mapping/mesh_io.hpp"
#include "parallel.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

using mesh_io::add_polygon;
using mesh_io::add_vertex;
using mesh_io::Mesh;
using mesh_io::read_obj;
using mesh_io::read_ply;

bool in_domain(double v) { return std::abs(v) <= kMaxTerrainCoordinate; }  // false for NaN too

}  // namespace

struct Terrain::Impl {
  embree::Device device{"terrain"};
  embree::Scene scene{device};  // after device: released before it
  std::size_t triangles = 0;
  std::vector<float> vertices;  // kept for mesh_vertices()
  std::vector<unsigned> indices;
  float top_down = 0;  // NED down of the scene's highest point (its bounds' lower z)
};

Terrain::Terrain(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Terrain::Terrain(Terrain&&) noexcept = default;
Terrain& Terrain::operator=(Terrain&&) noexcept = default;
Terrain::~Terrain() = default;

namespace {

std::unique_ptr<Terrain::Impl> build(const Mesh& mesh, const std::string& source) {
  if (mesh.indices.empty()) throw Error("terrain: " + source + " has no triangles");
  auto impl = std::make_unique<Terrain::Impl>();
  const std::size_t nt = mesh.indices.size() / 3;
  impl->scene.attach(embree::triangle_mesh(impl->device, mesh.vertices, mesh.indices), 0);
  impl->scene.commit("building the scene of " + source);
  impl->triangles = nt;
  impl->vertices = mesh.vertices;
  impl->indices = mesh.indices;
  impl->top_down = impl->scene.bounds().lower_z;
  return impl;
}

}  // namespace

Terrain Terrain::flat(double altitude, double half_extent) {
  if (!in_domain(altitude))
    throw Error("Terrain.flat: altitude must be finite and within +-1e9 m, got " +
                std::to_string(altitude));
  if (!(half_extent > 0) || !in_domain(half_extent))
    throw Error("Terrain.flat: half_extent must be positive and at most 1e9 m, got " +
                std::to_string(half_extent));
  Mesh m;
  for (auto [n, e] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}})
    add_vertex(m, n * half_extent, e * half_extent, altitude, "flat");
  m.indices = {0, 1, 2, 0, 2, 3};
  return Terrain(build(m, "a flat plane"));
}

Terrain Terrain::from_heightmap(const cv::Mat& values, const HeightmapGeometry& g) {
  if (values.empty()) throw Error("Terrain.from_heightmap: the heightmap is empty");
  if (values.channels() != 1)
    throw Error("Terrain.from_heightmap: the heightmap must have one channel, got " +
                std::to_string(values.channels()));
  if (values.rows < 2 || values.cols < 2)
    throw Error("Terrain.from_heightmap: the heightmap must be at least 2x2");
  if (!(g.cell_size > 0) || !std::isfinite(g.cell_size))
    throw Error("Terrain.from_heightmap: cell_size must be positive");
  if (!std::isfinite(g.height_scale) || !std::isfinite(g.height_offset) ||
      !std::isfinite(g.origin_north) || !std::isfinite(g.origin_east))
    throw Error("Terrain.from_heightmap: the geometry must be finite");
  cv::Mat h;
  values.convertTo(h, CV_64F);
  if (!cv::checkRange(h))
    throw Error("Terrain.from_heightmap: the heightmap contains NaN or infinite values");
  Mesh m;
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c)
      add_vertex(m, g.origin_north - r * g.cell_size, g.origin_east + c * g.cell_size,
                 h.at<double>(r, c) * g.height_scale + g.height_offset, "heightmap");
  const auto at = [&](int r, int c) { return static_cast<unsigned>(r * h.cols + c); };
  for (int r = 0; r + 1 < h.rows; ++r)
    for (int c = 0; c + 1 < h.cols; ++c) {
      m.indices.insert(m.indices.end(), {at(r, c), at(r + 1, c), at(r + 1, c + 1)});
      m.indices.insert(m.indices.end(), {at(r, c), at(r + 1, c + 1), at(r, c + 1)});
    }
  return Terrain(build(m, "the heightmap"));
}

namespace {

// The width and height a PNG (IHDR) or TIFF (first IFD: ImageWidth 256, ImageLength 257) header
// declares, read before any decoder sees the file; none when the header does not say.
std::optional<std::pair<std::uint64_t, std::uint64_t>> declared_size(const std::string& path,
                                                                     bool png) {
  std::ifstream in(path, std::ios::binary);
  const auto read = [&in](std::streamoff at, std::size_t n, unsigned char* out) {
    in.seekg(at);
    return static_cast<bool>(
        in.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n)));
  };
  unsigned char b[24];
  if (png) {
    if (!read(0, 24, b) || std::memcmp(b + 12, "IHDR", 4) != 0) return std::nullopt;
    const auto be32 = [&b](int i) {
      return std::uint64_t{b[i]} << 24 | std::uint64_t{b[i + 1]} << 16 |
             std::uint64_t{b[i + 2]} << 8 | b[i + 3];
    };
    return std::pair{be32(16), be32(20)};
  }
  if (!read(0, 8, b)) return std::nullopt;
  const bool little = b[0] == 'I';
  const auto u16 = [little](const unsigned char* p) -> std::uint32_t {
    return little ? p[0] | p[1] << 8 : p[0] << 8 | p[1];
  };
  const auto u32 = [little](const unsigned char* p) -> std::uint64_t {
    return little ? std::uint64_t{p[0]} | std::uint64_t{p[1]} << 8 | std::uint64_t{p[2]} << 16 |
                        std::uint64_t{p[3]} << 24
                  : std::uint64_t{p[0]} << 24 | std::uint64_t{p[1]} << 16 |
                        std::uint64_t{p[2]} << 8 | p[3];
  };
  const std::uint64_t ifd = u32(b + 4);
  if (!read(static_cast<std::streamoff>(ifd), 2, b)) return std::nullopt;
  const std::uint32_t entries = u16(b);
  std::uint64_t width = 0, height = 0;
  for (std::uint32_t i = 0; i < entries && i < 4096; ++i) {
    if (!read(static_cast<std::streamoff>(ifd + 2 + 12 * i), 12, b)) break;
    const std::uint32_t tag = u16(b), type = u16(b + 2);
    if (type != 3 && type != 4) continue;  // only SHORT or LONG sizes count, as for libtiff
    const std::uint64_t value = type == 3 ? u16(b + 8) : u32(b + 8);
    if (tag == 256 && width == 0) width = value;  // the first of each, as libtiff reads them
    if (tag == 257 && height == 0) height = value;
  }
  if (width == 0 || height == 0) return std::nullopt;
  return std::pair{width, height};
}

}  // namespace

Terrain Terrain::from_heightmap_file(const std::string& path, const HeightmapGeometry& g,
                                     std::uint64_t max_pixels) {
  if (!std::filesystem::exists(path))
    throw Error("Terrain.from_heightmap: " + path + " does not exist");
  // PNG or TIFF by their signatures, before OpenCV sees the bytes: imread picks a decoder by
  // content, and some (DICOM's gdcm) abort the process on malformed input (found by
  // heightmap_fuzz).
  char head[8] = {};
  std::ifstream(path, std::ios::binary).read(head, sizeof head);
  const bool png = std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0;
  const bool tiff = std::memcmp(head, "II*\0", 4) == 0 || std::memcmp(head, "MM\0*", 4) == 0;
  if (!png && !tiff) throw Error("Terrain.from_heightmap: " + path + " is not a PNG or TIFF file");
  // Bounded before decoding: a 216-byte TIFF declaring 16388 x 4098 pixels made the decoder and the
  // mesh allocate gigabytes (heightmap_fuzz).
  const auto size = declared_size(path, png);
  if (!size)
    throw Error("Terrain.from_heightmap: " + path + " has no image size in its " +
                (png ? "PNG" : "TIFF") + " header");
  {
    const auto [width, height] = *size;
    if (width > 0xFFFFFFFFull / std::max<std::uint64_t>(height, 1) || width * height > max_pixels)
      throw Error("Terrain.from_heightmap: " + path + " declares " + std::to_string(width) + " x " +
                  std::to_string(height) + " pixels, more than the " + std::to_string(max_pixels) +
                  " a heightmap may have (max_pixels)");
  }
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&
               e) {  // e.g. a header claiming more pixels than imread allows (heightmap_fuzz)
    throw Error("Terrain.from_heightmap: " + path + " cannot be decoded: " + e.err);
  }
  if (img.empty())
    throw Error("Terrain.from_heightmap: " + path + " is not an image OpenCV can read");
  return from_heightmap(img, g);
}

Terrain Terrain::from_mesh(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("Terrain.from_mesh: " + path + " does not exist");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  Mesh m;
  if (ext == ".obj")
    m = read_obj(path);
  else if (ext == ".ply")
    m = read_ply(path);
  else
    throw Error("Terrain.from_mesh: " + path + ": unknown mesh format '" + ext +
                "' (use .obj or .ply)");
  return Terrain(build(m, path));
}

Terrain Terrain::from_triangles(std::span<const Eigen::Vector3d> vertices,
                                std::span<const Eigen::Vector3i> triangles) {
  Mesh m;
  for (const auto& v : vertices) add_vertex(m, v.x(), v.y(), v.z(), "from_triangles");
  for (const auto& t : triangles)
    add_polygon(m, {t.x(), t.y(), t.z()}, vertices.size(), "from_triangles");
  return Terrain(build(m, "the triangles"));
}

std::vector<double> Terrain::raycast(std::span<const Ray> rays) const {
  const auto inside = [](const Eigen::Vector3d& v) {
    return in_domain(v.x()) && in_domain(v.y()) && in_domain(v.z());
  };
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!inside(rays[i].origin))
      throw Error("Terrain.raycast: ray " + std::to_string(i) +
                  "'s origin is not finite or lies beyond +-1e9 m");
    // float32 directions: a component under ~1e-38 would flush to zero.
    if (!inside(rays[i].direction) || !(rays[i].direction.cwiseAbs().maxCoeff() >= 1e-30))
      throw Error("Terrain.raycast: ray " + std::to_string(i) +
                  "'s direction is zero, not finite or has a component beyond 1e9");
  }
  std::vector<double> out(rays.size(), std::numeric_limits<double>::infinity());
  const int packets = static_cast<int>((rays.size() + 15) / 16);
  detail::parallel_strips(packets, 16, [&](int begin, int end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (int p = begin; p < end; ++p) {
      alignas(64) RTCRayHit16 packet;
      alignas(64) int valid[16];
      for (int k = 0; k < 16; ++k) {
        const std::size_t i = static_cast<std::size_t>(p) * 16 + k;
        valid[k] = i < rays.size() ? -1 : 0;
        const Ray& r = rays[std::min(i, rays.size() - 1)];
        embree::set_packet_lane(packet, k, r.origin, r.direction);
      }
      rtcIntersect16(valid, impl_->scene.get(), &context, &packet);
      for (int k = 0; k < 16; ++k) {
        const std::size_t i = static_cast<std::size_t>(p) * 16 + k;
        if (i < rays.size() && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
          out[i] = packet.ray.tfar[k];
      }
    }
  });
  impl_->device.check("ray casting");
  return out;
}

std::vector<std::optional<double>> Terrain::heights_at(std::span<const Eigen::Vector2d> ne) const {
  // Rays start a metre above the highest point: Embree's float32 hit distance then resolves heights
  // to the terrain's own precision (a start 1e7 m up would round them to whole metres).
  // (Clamped to the domain: a terrain whose top lies within a metre of its edge still answers.)
  const double kAbove =
      std::max(static_cast<double>(impl_->top_down) - 1.0, -kMaxTerrainCoordinate);
  std::vector<Ray> rays;
  rays.reserve(ne.size());
  for (std::size_t i = 0; i < ne.size(); ++i) {
    if (!in_domain(ne[i].x()) || !in_domain(ne[i].y()))
      throw Error("Terrain.heights_at: north_east row " + std::to_string(i) + " (" +
                  std::to_string(ne[i].x()) + ", " + std::to_string(ne[i].y()) +
                  ") is not finite or lies beyond +-1e9 m");
    rays.push_back({Eigen::Vector3d(ne[i].x(), ne[i].y(), kAbove), Eigen::Vector3d(0, 0, 1)});
  }
  const std::vector<double> t = raycast(rays);
  std::vector<std::optional<double>> out(ne.size());
  for (std::size_t i = 0; i < ne.size(); ++i)
    if (std::isfinite(t[i])) out[i] = -(kAbove + t[i]);
  return out;
}

std::optional<double> Terrain::height_at(double north, double east) const {
  if (!in_domain(north) || !in_domain(east))
    throw Error("Terrain.height_at: (north, east) = (" + std::to_string(north) + ", " +
                std::to_string(east) + ") is not finite or lies beyond +-1e9 m");
  const Eigen::Vector2d one[1] = {{north, east}};
  return heights_at(one).front();
}

std::optional<double> Terrain::lowest_ground(const Eigen::Vector2d& centre, double radius) const {
  if (!in_domain(centre.x()) || !in_domain(centre.y()) || !(radius >= 0) || !std::isfinite(radius))
    throw Error(
        "Terrain.lowest_ground: centre must be finite and within +-1e9 m, radius finite and >= 0");
  // Samples beyond the domain are moved to its edge: no ground lies farther out.
  const auto clamp = [](double v) {
    return std::clamp(v, -kMaxTerrainCoordinate, kMaxTerrainCoordinate);
  };
  std::vector<Eigen::Vector2d> samples = {centre};
  if (radius > 0)
    for (int ring = 1; ring <= 8; ++ring)
      for (int k = 0; k < 32; ++k) {
        const double a = 2 * CV_PI * k / 32, r = radius * ring / 8;
        samples.emplace_back(clamp(centre.x() + r * std::cos(a)),
                             clamp(centre.y() + r * std::sin(a)));
      }
  std::optional<double> lowest;
  for (const auto& h : heights_at(samples))
    if (h && (!lowest || -*h > *lowest)) lowest = -*h;
  return lowest;
}

std::size_t Terrain::triangle_count() const noexcept { return impl_->triangles; }

double Terrain::highest_altitude() const noexcept { return -static_cast<double>(impl_->top_down); }
std::span<const float> Terrain::mesh_vertices() const noexcept { return impl_->vertices; }
std::span<const unsigned> Terrain::mesh_indices() const noexcept { return impl_->indices; }

}  // namespace sightline
