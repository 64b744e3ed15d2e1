// Reading the meshes a Terrain is made of (internal to the library): OBJ and PLY files into one
// triangle list, every vertex finite and within the terrain's coordinate domain, polygons fanned
// into triangles. Every problem is an Error naming the file.
#pragma once

#include <string>
#include <vector>

namespace sightline::mesh_io {

struct Mesh {
  std::vector<float> vertices;    // x y z (north, east, down) per vertex
  std::vector<unsigned> indices;  // three per triangle
};

// Appends a vertex given as an altitude (up positive); `where` names the source in errors.
void add_vertex(Mesh& mesh, double north, double east, double altitude, const std::string& where);

// Fans polygon `face` (indices of the vertices so far, vertex_count of them) into triangles.
void add_polygon(Mesh& mesh, const std::vector<long long>& face, std::size_t vertex_count,
                 const std::string& where);

Mesh read_obj(const std::string& path);
Mesh read_ply(const std::string& path);  // ASCII or binary (either byte order)

}  // namespace sightline::mesh_io
