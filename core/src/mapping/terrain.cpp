// Terrain as an Embree 3 scene: small RAII owners, an error callback turned into exceptions.
#include "sightline/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>

#include <embree3/rtcore.h>
#include <opencv2/imgcodecs.hpp>
#include <tiny_obj_loader.h>

#include "parallel.hpp"
#include "sightline/embree_packet.hpp"
#include "sightline/types.hpp"

namespace sightline {
namespace {

// Embree reports errors through a callback; it records the first, and check() throws it.
struct ErrorSink {
  std::mutex mutex;
  std::string message;
};

void on_embree_error(void* user, RTCError code, const char* text) {
  auto* sink = static_cast<ErrorSink*>(user);
  std::lock_guard lock(sink->mutex);
  if (sink->message.empty()) sink->message = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (text ? text : "");
}

struct Mesh {
  std::vector<float> vertices;    // x y z (north, east, down) per vertex
  std::vector<unsigned> indices;  // three per triangle
};

[[noreturn]] void fail(const std::string& what) { throw Error(what); }

// Fans polygon `face` (vertex indices) into triangles.
void add_polygon(Mesh& mesh, const std::vector<long long>& face, std::size_t vertex_count, const std::string& path) {
  for (long long i : face)
    if (i < 0 || static_cast<std::size_t>(i) >= vertex_count) fail(path + ": a face refers to vertex " + std::to_string(i) + " of " + std::to_string(vertex_count));
  for (std::size_t k = 1; k + 1 < face.size(); ++k) {
    mesh.indices.push_back(static_cast<unsigned>(face[0]));
    mesh.indices.push_back(static_cast<unsigned>(face[k]));
    mesh.indices.push_back(static_cast<unsigned>(face[k + 1]));
  }
}

bool in_domain(double v) { return std::abs(v) <= kMaxTerrainCoordinate; }  // false for NaN too

void add_vertex(Mesh& mesh, double north, double east, double altitude, const std::string& where) {
  if (!std::isfinite(north) || !std::isfinite(east) || !std::isfinite(altitude)) fail(where + ": a vertex is not finite");
  if (!in_domain(north) || !in_domain(east) || !in_domain(altitude))
    fail(where + ": a vertex lies beyond +-1e9 m (" + std::to_string(north) + ", " + std::to_string(east) + ", " +
         std::to_string(altitude) + ")");
  mesh.vertices.push_back(static_cast<float>(north));
  mesh.vertices.push_back(static_cast<float>(east));
  mesh.vertices.push_back(static_cast<float>(-altitude));
}

Mesh read_obj(const std::string& path) {
  tinyobj::ObjReader reader;
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  if (!reader.ParseFromFile(path, config)) fail(path + ": not a readable OBJ file: " + reader.Error());
  const auto& attrib = reader.GetAttrib();
  Mesh mesh;
  const std::size_t n = attrib.vertices.size() / 3;
  for (std::size_t i = 0; i < n; ++i) add_vertex(mesh, attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2], path);
  for (const auto& shape : reader.GetShapes()) {
    // tinyobjloader counts a face's vertices in an unsigned char: a polygon of more than 255 wraps
    // around and the faces after it are read from the wrong indices. The counts then no longer add
    // up to the indices read.
    std::size_t total = 0;
    for (unsigned char count : shape.mesh.num_face_vertices) total += count;
    if (total != shape.mesh.indices.size())
      fail(path + ": shape '" + shape.name + "' has a face of more than 255 vertices (split it into smaller polygons)");
    std::size_t offset = 0;
    for (unsigned char count : shape.mesh.num_face_vertices) {
      std::vector<long long> face;
      for (unsigned k = 0; k < count; ++k) face.push_back(shape.mesh.indices[offset + k].vertex_index);
      offset += count;
      add_polygon(mesh, face, n, path);
    }
  }
  return mesh;
}

// PLY: vertex x y z (any numeric type) and face vertex_indices lists; ASCII or binary little-endian.
Mesh read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) fail(path + ": not a PLY file (no 'ply' magic)");
  struct Property {
    std::string name, type, count_type;  // count_type non-empty: a list
  };
  struct Element {
    std::string name;
    std::size_t count = 0;
    std::vector<Property> properties;
  };
  std::vector<Element> elements;
  std::string format;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    if (word == "format") ss >> format;
    else if (word == "element") {
      Element e;
      long long count = -1;
      ss >> e.name >> count;
      if (!ss || count < 0) fail(path + ": malformed PLY element line '" + line + "'");
      e.count = static_cast<std::size_t>(count);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) fail(path + ": property before any element");
      Property p;
      ss >> p.type;
      if (p.type == "list") ss >> p.count_type >> p.type;
      ss >> p.name;
      elements.back().properties.push_back(p);
    } else if (word == "end_header") break;
  }
  if (!in) fail(path + ": the PLY header has no end_header");
  if (format != "ascii" && format != "binary_little_endian") fail(path + ": PLY format '" + format + "' is not supported (ascii or binary_little_endian)");
  // Every entry of an element takes at least one byte per property (ASCII: a character), so a count
  // the rest of the file cannot hold is malformed, and an element without properties must be empty:
  // either would otherwise loop for as long as the count says.
  {
    const std::streampos data = in.tellg();
    in.seekg(0, std::ios::end);
    const auto remaining = static_cast<unsigned long long>(in.tellg() - data);
    in.seekg(data);
    for (const Element& e : elements) {
      if (e.count > 0 && e.properties.empty())
        fail(path + ": PLY element '" + e.name + "' has " + std::to_string(e.count) + " entries but no properties");
      if (e.count > remaining / std::max<std::size_t>(1, e.properties.size()))
        fail(path + ": PLY element '" + e.name + "' claims " + std::to_string(e.count) + " entries, more than the file's " +
             std::to_string(remaining) + " bytes of data can hold");
    }
  }
  const bool binary = format == "binary_little_endian";
  const auto size_of = [&](const std::string& t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    fail(path + ": unknown PLY type '" + t + "'");
  };
  const auto read_value = [&](const std::string& t) -> double {
    if (!binary) {
      double v;
      if (!(in >> v)) fail(path + ": truncated or malformed PLY data");
      return v;
    }
    unsigned char b[8];
    const int n = size_of(t);
    if (!in.read(reinterpret_cast<char*>(b), n)) fail(path + ": truncated PLY data");
    if (t == "char" || t == "int8") return static_cast<std::int8_t>(b[0]);
    if (t == "uchar" || t == "uint8") return b[0];
    if (t == "short" || t == "int16") { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    if (t == "ushort" || t == "uint16") { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    if (t == "int" || t == "int32") { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    if (t == "uint" || t == "uint32") { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    if (t == "float" || t == "float32") { float v; std::memcpy(&v, b, 4); return v; }
    double v;
    std::memcpy(&v, b, 8);
    return v;
  };
  Mesh mesh;
  std::size_t vertex_count = 0;
  for (const Element& e : elements) {
    for (std::size_t i = 0; i < e.count; ++i) {
      double xyz[3] = {NAN, NAN, NAN};
      std::vector<long long> face;
      for (const Property& p : e.properties) {
        if (!p.count_type.empty()) {
          const double n = read_value(p.count_type);
          if (!(n >= 0 && n < 1e6)) fail(path + ": malformed PLY list length");
          std::vector<long long> values;
          for (int k = 0; k < static_cast<int>(n); ++k) {
            // Entries are indices: a value beyond 64 bits is malformed (and its conversion would overflow).
            const double value = read_value(p.type);
            if (!(std::abs(value) < 9.0e18)) fail(path + ": malformed PLY list entry");
            values.push_back(static_cast<long long>(value));
          }
          if (e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index")) face = std::move(values);
          continue;
        }
        const double v = read_value(p.type);
        if (e.name == "vertex") {
          if (p.name == "x") xyz[0] = v;
          else if (p.name == "y") xyz[1] = v;
          else if (p.name == "z") xyz[2] = v;
        }
      }
      if (e.name == "vertex") {
        add_vertex(mesh, xyz[0], xyz[1], xyz[2], path);
        ++vertex_count;
      } else if (e.name == "face") {
        add_polygon(mesh, face, vertex_count, path);
      }
    }
  }
  return mesh;
}

}  // namespace

struct Terrain::Impl {
  ErrorSink errors;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::size_t triangles = 0;
  std::vector<float> vertices;    // kept for mesh_vertices()
  std::vector<unsigned> indices;
  float top_down = 0;  // NED down of the scene's highest point (its bounds' lower z)

  void check(const char* what) {
    std::lock_guard lock(errors.mutex);
    if (!errors.message.empty()) {
      std::string m = std::move(errors.message);
      errors.message.clear();
      throw Error(std::string("terrain: ") + what + ": " + m);
    }
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Terrain::Terrain(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Terrain::Terrain(Terrain&&) noexcept = default;
Terrain& Terrain::operator=(Terrain&&) noexcept = default;
Terrain::~Terrain() = default;

namespace {

std::unique_ptr<Terrain::Impl> build(const Mesh& mesh, const std::string& source) {
  if (mesh.indices.empty()) throw Error("terrain: " + source + " has no triangles");
  auto impl = std::make_unique<Terrain::Impl>();
  // Default configuration: a thread count here would make Embree cap TBB for the whole process.
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device) throw Error("terrain: cannot create an Embree device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rtcSetDeviceErrorFunction(impl->device, on_embree_error, &impl->errors);
  impl->scene = rtcNewScene(impl->device);
  rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const std::size_t nv = mesh.vertices.size() / 3, nt = mesh.indices.size() / 3;
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  if (v && t) {
    std::copy(mesh.vertices.begin(), mesh.vertices.end(), v);
    std::copy(mesh.indices.begin(), mesh.indices.end(), t);
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl->scene);
  impl->check(("building the scene of " + source).c_str());
  impl->triangles = nt;
  impl->vertices = mesh.vertices;
  impl->indices = mesh.indices;
  RTCBounds bounds;
  rtcGetSceneBounds(impl->scene, &bounds);
  impl->top_down = bounds.lower_z;
  return impl;
}

}  // namespace

Terrain Terrain::flat(double altitude, double half_extent) {
  if (!in_domain(altitude)) throw Error("Terrain.flat: altitude must be finite and within +-1e9 m, got " + std::to_string(altitude));
  if (!(half_extent > 0) || !in_domain(half_extent))
    throw Error("Terrain.flat: half_extent must be positive and at most 1e9 m, got " + std::to_string(half_extent));
  Mesh m;
  for (auto [n, e] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}}) add_vertex(m, n * half_extent, e * half_extent, altitude, "flat");
  m.indices = {0, 1, 2, 0, 2, 3};
  return Terrain(build(m, "a flat plane"));
}

Terrain Terrain::from_heightmap(const cv::Mat& values, const HeightmapGeometry& g) {
  if (values.empty()) throw Error("Terrain.from_heightmap: the heightmap is empty");
  if (values.channels() != 1) throw Error("Terrain.from_heightmap: the heightmap must have one channel, got " + std::to_string(values.channels()));
  if (values.rows < 2 || values.cols < 2) throw Error("Terrain.from_heightmap: the heightmap must be at least 2x2");
  if (!(g.cell_size > 0) || !std::isfinite(g.cell_size)) throw Error("Terrain.from_heightmap: cell_size must be positive");
  if (!std::isfinite(g.height_scale) || !std::isfinite(g.height_offset) || !std::isfinite(g.origin_north) || !std::isfinite(g.origin_east))
    throw Error("Terrain.from_heightmap: the geometry must be finite");
  cv::Mat h;
  values.convertTo(h, CV_64F);
  if (!cv::checkRange(h)) throw Error("Terrain.from_heightmap: the heightmap contains NaN or infinite values");
  Mesh m;
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c)
      add_vertex(m, g.origin_north - r * g.cell_size, g.origin_east + c * g.cell_size, h.at<double>(r, c) * g.height_scale + g.height_offset, "heightmap");
  const auto at = [&](int r, int c) { return static_cast<unsigned>(r * h.cols + c); };
  for (int r = 0; r + 1 < h.rows; ++r)
    for (int c = 0; c + 1 < h.cols; ++c) {
      m.indices.insert(m.indices.end(), {at(r, c), at(r + 1, c), at(r + 1, c + 1)});
      m.indices.insert(m.indices.end(), {at(r, c), at(r + 1, c + 1), at(r, c + 1)});
    }
  return Terrain(build(m, "the heightmap"));
}

Terrain Terrain::from_heightmap_file(const std::string& path, const HeightmapGeometry& g) {
  if (!std::filesystem::exists(path)) throw Error("Terrain.from_heightmap: " + path + " does not exist");
  // PNG or TIFF by their signatures, before OpenCV sees the bytes: imread picks a decoder by content,
  // and some (DICOM's gdcm) abort the process on malformed input (found by heightmap_fuzz).
  char head[8] = {};
  std::ifstream(path, std::ios::binary).read(head, sizeof head);
  const bool png = std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0;
  const bool tiff = std::memcmp(head, "II*\0", 4) == 0 || std::memcmp(head, "MM\0*", 4) == 0;
  if (!png && !tiff) throw Error("Terrain.from_heightmap: " + path + " is not a PNG or TIFF file");
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {  // e.g. a header claiming more pixels than imread allows (heightmap_fuzz)
    throw Error("Terrain.from_heightmap: " + path + " cannot be decoded: " + e.err);
  }
  if (img.empty()) throw Error("Terrain.from_heightmap: " + path + " is not an image OpenCV can read");
  return from_heightmap(img, g);
}

Terrain Terrain::from_mesh(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("Terrain.from_mesh: " + path + " does not exist");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  Mesh m;
  if (ext == ".obj") m = read_obj(path);
  else if (ext == ".ply") m = read_ply(path);
  else throw Error("Terrain.from_mesh: " + path + ": unknown mesh format '" + ext + "' (use .obj or .ply)");
  return Terrain(build(m, path));
}

Terrain Terrain::from_triangles(std::span<const Eigen::Vector3d> vertices, std::span<const Eigen::Vector3i> triangles) {
  Mesh m;
  for (const auto& v : vertices) add_vertex(m, v.x(), v.y(), v.z(), "from_triangles");
  for (const auto& t : triangles) add_polygon(m, {t.x(), t.y(), t.z()}, vertices.size(), "from_triangles");
  return Terrain(build(m, "the triangles"));
}

std::vector<double> Terrain::raycast(std::span<const Ray> rays) const {
  const auto inside = [](const Eigen::Vector3d& v) { return in_domain(v.x()) && in_domain(v.y()) && in_domain(v.z()); };
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!inside(rays[i].origin))
      throw Error("Terrain.raycast: ray " + std::to_string(i) + "'s origin is not finite or lies beyond +-1e9 m");
    // float32 directions: a component under ~1e-38 would flush to zero.
    if (!inside(rays[i].direction) || !(rays[i].direction.cwiseAbs().maxCoeff() >= 1e-30))
      throw Error("Terrain.raycast: ray " + std::to_string(i) + "'s direction is zero, not finite or has a component beyond 1e9");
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
        set_packet_lane(packet, k, r.origin, r.direction);
      }
      rtcIntersect16(valid, impl_->scene, &context, &packet);
      for (int k = 0; k < 16; ++k) {
        const std::size_t i = static_cast<std::size_t>(p) * 16 + k;
        if (i < rays.size() && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) out[i] = packet.ray.tfar[k];
      }
    }
  });
  impl_->check("ray casting");
  return out;
}

std::vector<std::optional<double>> Terrain::heights_at(std::span<const Eigen::Vector2d> ne) const {
  // Rays start a metre above the highest point: Embree's float32 hit distance then resolves heights
  // to the terrain's own precision (a start 1e7 m up would round them to whole metres).
  // (Clamped to the domain: a terrain whose top lies within a metre of its edge still answers.)
  const double kAbove = std::max(static_cast<double>(impl_->top_down) - 1.0, -kMaxTerrainCoordinate);
  std::vector<Ray> rays;
  rays.reserve(ne.size());
  for (std::size_t i = 0; i < ne.size(); ++i) {
    if (!in_domain(ne[i].x()) || !in_domain(ne[i].y()))
      throw Error("Terrain.heights_at: north_east row " + std::to_string(i) + " (" + std::to_string(ne[i].x()) + ", " +
                  std::to_string(ne[i].y()) + ") is not finite or lies beyond +-1e9 m");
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
    throw Error("Terrain.height_at: (north, east) = (" + std::to_string(north) + ", " + std::to_string(east) +
                ") is not finite or lies beyond +-1e9 m");
  const Eigen::Vector2d one[1] = {{north, east}};
  return heights_at(one).front();
}

std::optional<double> Terrain::lowest_ground(const Eigen::Vector2d& centre, double radius) const {
  if (!in_domain(centre.x()) || !in_domain(centre.y()) || !(radius >= 0) || !std::isfinite(radius))
    throw Error("Terrain.lowest_ground: centre must be finite and within +-1e9 m, radius finite and >= 0");
  // Samples beyond the domain are moved to its edge: no ground lies farther out.
  const auto clamp = [](double v) { return std::clamp(v, -kMaxTerrainCoordinate, kMaxTerrainCoordinate); };
  std::vector<Eigen::Vector2d> samples = {centre};
  if (radius > 0)
    for (int ring = 1; ring <= 8; ++ring)
      for (int k = 0; k < 32; ++k) {
        const double a = 2 * CV_PI * k / 32, r = radius * ring / 8;
        samples.emplace_back(clamp(centre.x() + r * std::cos(a)), clamp(centre.y() + r * std::sin(a)));
      }
  std::optional<double> lowest;
  for (const auto& h : heights_at(samples))
    if (h && (!lowest || -*h > *lowest)) lowest = -*h;
  return lowest;
}

std::size_t Terrain::triangle_count() const noexcept { return impl_->triangles; }
std::span<const float> Terrain::mesh_vertices() const noexcept { return impl_->vertices; }
std::span<const unsigned> Terrain::mesh_indices() const noexcept { return impl_->indices; }

}  // namespace sightline
