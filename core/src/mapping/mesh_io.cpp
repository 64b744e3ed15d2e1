// The meshes a Terrain is made of: OBJ (through tinyobjloader) and PLY (ASCII and binary, read
// here), each vertex checked, polygons fanned into triangles. See mesh_io.hpp.
#include "mapping/mesh_io.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <tiny_obj_loader.h>

#include "sightline/terrain.hpp"
#include "sightline/types.hpp"

namespace sightline::mesh_io {

namespace {

[[noreturn]] void fail(const std::string& what) { throw Error(what); }

bool in_domain(double v) { return std::abs(v) <= kMaxTerrainCoordinate; }  // false for NaN too

}  // namespace

// Fans polygon `face` (vertex indices) into triangles.
void add_polygon(Mesh& mesh, const std::vector<long long>& face, std::size_t vertex_count,
                 const std::string& path) {
  for (long long i : face)
    if (i < 0 || static_cast<std::size_t>(i) >= vertex_count)
      fail(path + ": a face refers to vertex " + std::to_string(i) + " of " +
           std::to_string(vertex_count));
  for (std::size_t k = 1; k + 1 < face.size(); ++k) {
    mesh.indices.push_back(static_cast<unsigned>(face[0]));
    mesh.indices.push_back(static_cast<unsigned>(face[k]));
    mesh.indices.push_back(static_cast<unsigned>(face[k + 1]));
  }
}

void add_vertex(Mesh& mesh, double north, double east, double altitude, const std::string& where) {
  if (!std::isfinite(north) || !std::isfinite(east) || !std::isfinite(altitude))
    fail(where + ": a vertex is not finite");
  if (!in_domain(north) || !in_domain(east) || !in_domain(altitude))
    fail(where + ": a vertex lies beyond +-1e9 m (" + std::to_string(north) + ", " +
         std::to_string(east) + ", " + std::to_string(altitude) + ")");
  mesh.vertices.push_back(static_cast<float>(north));
  mesh.vertices.push_back(static_cast<float>(east));
  mesh.vertices.push_back(static_cast<float>(-altitude));
}

Mesh read_obj(const std::string& path) {
  tinyobj::ObjReader reader;
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  if (!reader.ParseFromFile(path, config))
    fail(path + ": not a readable OBJ file: " + reader.Error());
  const auto& attrib = reader.GetAttrib();
  Mesh mesh;
  const std::size_t n = attrib.vertices.size() / 3;
  for (std::size_t i = 0; i < n; ++i)
    add_vertex(mesh, attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2],
               path);
  for (const auto& shape : reader.GetShapes()) {
    // tinyobjloader counts a face's vertices in an unsigned char: a polygon of more than 255 wraps
    // around and the faces after it are read from the wrong indices. The counts then no longer add
    // up to the indices read.
    std::size_t total = 0;
    for (unsigned char count : shape.mesh.num_face_vertices) total += count;
    if (total != shape.mesh.indices.size())
      fail(path + ": shape '" + shape.name +
           "' has a face of more than 255 vertices (split it into smaller polygons)");
    std::size_t offset = 0;
    for (unsigned char count : shape.mesh.num_face_vertices) {
      std::vector<long long> face;
      for (unsigned k = 0; k < count; ++k)
        face.push_back(shape.mesh.indices[offset + k].vertex_index);
      offset += count;
      add_polygon(mesh, face, n, path);
    }
  }
  return mesh;
}

// PLY: vertex x y z (any numeric type) and face vertex_indices lists; ASCII or binary
// little-endian.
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
    if (word == "format")
      ss >> format;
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
    } else if (word == "end_header")
      break;
  }
  if (!in) fail(path + ": the PLY header has no end_header");
  if (format != "ascii" && format != "binary_little_endian")
    fail(path + ": PLY format '" + format + "' is not supported (ascii or binary_little_endian)");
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
        fail(path + ": PLY element '" + e.name + "' has " + std::to_string(e.count) +
             " entries but no properties");
      if (e.count > remaining / std::max<std::size_t>(1, e.properties.size()))
        fail(path + ": PLY element '" + e.name + "' claims " + std::to_string(e.count) +
             " entries, more than the file's " + std::to_string(remaining) +
             " bytes of data can hold");
    }
  }
  const bool binary = format == "binary_little_endian";
  const auto size_of = [&](const std::string& t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" ||
        t == "float32")
      return 4;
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
    if (t == "short" || t == "int16") {
      std::int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    if (t == "ushort" || t == "uint16") {
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    if (t == "int" || t == "int32") {
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    if (t == "uint" || t == "uint32") {
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    if (t == "float" || t == "float32") {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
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
            // Entries are indices: a value beyond 64 bits is malformed (and its conversion would
            // overflow).
            const double value = read_value(p.type);
            if (!(std::abs(value) < 9.0e18)) fail(path + ": malformed PLY list entry");
            values.push_back(static_cast<long long>(value));
          }
          if (e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index"))
            face = std::move(values);
          continue;
        }
        const double v = read_value(p.type);
        if (e.name == "vertex") {
          if (p.name == "x")
            xyz[0] = v;
          else if (p.name == "y")
            xyz[1] = v;
          else if (p.name == "z")
            xyz[2] = v;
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

}  // namespace sightline::mesh_io
