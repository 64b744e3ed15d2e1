// sightline.cluster, minimum_enclosing_circle, Cylinder, bounding_cylinders, path_crossing,
// FeatureMap and Terrain (mapping.hpp, terrain.hpp; reference paper, III).
//
// Points are copied into Eigen vectors (convert.hpp); the GIL is released while the library
// clusters, builds a terrain or casts rays. Cylinder and MapPoint validate themselves (core).
// Coordinates are NED (down); names with altitude or height are up (README "Conventions").
#include <climits>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sightline/mapping.hpp"
#include "sightline/terrain.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

using convert::number;
using convert::rows_of;
using convert::vector_text;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string optional_text(const std::optional<double>& v) { return v ? number(*v) : "None"; }

// Clustering and circles.

py::array_t<long long> cluster_py(const py::object& points, double threshold,
                                  const std::string& linkage, int min_size) {
  const auto p = rows_of<3>(points, "cluster: points");
  const Linkage method = convert::calling("cluster", [&] { return parse_linkage(linkage); });
  std::vector<int> labels;
  {
    py::gil_scoped_release release;
    labels = cluster(p, threshold, method, min_size);
  }
  py::array_t<long long> out(static_cast<py::ssize_t>(labels.size()));
  long long* o = out.mutable_data();
  for (std::size_t i = 0; i < labels.size(); ++i) o[i] = labels[i];
  return out;
}

py::tuple minimum_enclosing_circle_py(const py::object& points) {
  const Circle c = minimum_enclosing_circle(rows_of<2>(points, "minimum_enclosing_circle: points"));
  return py::make_tuple(convert::vector_array<2>(c.centre), c.radius);
}

// Cylinders.

std::optional<double> floor_of(const py::object& floor, const std::string& name) {
  if (floor.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(floor))
    throw py::type_error(name + " must be None or a number, got str");
  const double v = PyFloat_AsDouble(floor.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw py::type_error(name + " must be None or a number, got " + convert::type_name(floor));
  }
  return v;
}

Cylinder make_cylinder(const py::object& centre, double radius, double top, const py::object& floor,
                       int label, int count) {
  Cylinder c;
  c.centre = convert::vector2_of(centre, "Cylinder: centre", false);
  c.radius = radius;
  c.top = top;
  c.floor = floor_of(floor, "Cylinder: floor");
  c.label = label;
  c.count = count;
  c.validate();
  return c;
}

std::string cylinder_repr(const Cylinder& c) {
  return "Cylinder(label=" + std::to_string(c.label) + ", count=" + std::to_string(c.count) +
         ", centre=" + vector_text<2>(c.centre) + ", radius=" + number(c.radius) +
         ", top=" + number(c.top) + ", floor=" + optional_text(c.floor) + ")";
}

std::vector<Cylinder> bounding_cylinders_py(const py::object& points, const py::object& labels,
                                            const Terrain* terrain) {
  const auto p = rows_of<3>(points, "bounding_cylinders: points");
  const auto raw =
      convert::integers_of(labels, "bounding_cylinders: labels", "an (N,) array-like of ints");
  if (raw.size() != 0 && raw.ndim() != 1) {
    throw Error("bounding_cylinders: labels must have shape (N,), got " +
                convert::describe_array(raw));
  }
  std::vector<int> l(static_cast<std::size_t>(raw.size()));
  for (py::ssize_t i = 0; i < raw.size(); ++i) {
    const long long v = raw.data()[i];
    if (v < INT_MIN || v > INT_MAX) {
      throw Error("bounding_cylinders: labels must fit in an int, got " + std::to_string(v) +
                  " at " + std::to_string(i));
    }
    l[static_cast<std::size_t>(i)] = static_cast<int>(v);
  }
  py::gil_scoped_release release;
  return bounding_cylinders(p, l, terrain);
}

std::optional<PathCrossing> path_crossing_py(const Cylinder& cylinder, const py::object& start,
                                             const py::object& end, double margin) {
  return path_crossing(cylinder, convert::vector3_of(start, "path_crossing: start"),
                       convert::vector3_of(end, "path_crossing: end"), margin);
}

std::optional<std::size_t> nearest_crossing_py(const py::object& cylinder_list,
                                               const py::object& start, const py::object& end,
                                               double margin) {
  const auto cylinders = convert::cylinders_of(cylinder_list, "nearest_crossing: cylinders");
  const Eigen::Vector3d a = convert::vector3_of(start, "nearest_crossing: start");
  const Eigen::Vector3d b = convert::vector3_of(end, "nearest_crossing: end");
  return convert::calling("nearest_crossing",
                          [&] { return nearest_crossing(cylinders, a, b, margin); });
}

// The feature map.

MapPoint make_map_point(int id, const py::object& position, const py::object& covariance,
                        double last_seen) {
  MapPoint p;
  p.id = id;
  p.position = convert::vector3_of(position, "MapPoint: position", false);
  if (!covariance.is_none()) p.covariance = convert::matrix3_of(covariance, "MapPoint: covariance");
  p.last_seen = last_seen;
  p.validate();
  return p;
}

std::string map_point_repr(const MapPoint& p) {
  return "MapPoint(id=" + std::to_string(p.id) + ", position=" + vector_text<3>(p.position) +
         ", last_seen=" + number(p.last_seen) + ")";
}

// Terrain.

// A filesystem path: a str or an os.PathLike that gives one.
std::optional<std::string> path_of(const py::object& obj) {
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::hasattr(obj, "__fspath__")) {
    const py::object p = py::module_::import("os").attr("fspath")(obj);
    if (py::isinstance<py::str>(p)) return p.cast<std::string>();
  }
  return std::nullopt;
}

std::string required_path(const py::object& obj, const std::string& name) {
  const auto p = path_of(obj);
  if (!p)
    throw py::type_error(name + " must be a str or os.PathLike path, got " +
                         convert::type_name(obj));
  return *p;
}

std::unique_ptr<Terrain> flat_py(double altitude, double half_extent) {
  py::gil_scoped_release release;
  return std::make_unique<Terrain>(Terrain::flat(altitude, half_extent));
}

std::unique_ptr<Terrain> from_heightmap_py(const py::object& heightmap, const py::object& origin,
                                           double cell_size, double height_scale,
                                           double height_offset) {
  HeightmapGeometry g;
  const Eigen::Vector2d o = convert::vector2_of(origin, "Terrain.from_heightmap: origin");
  g.origin_north = o.x();
  g.origin_east = o.y();
  g.cell_size = cell_size;
  g.height_scale = height_scale;
  g.height_offset = height_offset;
  if (const auto path = path_of(heightmap)) {
    py::gil_scoped_release release;
    return std::make_unique<Terrain>(Terrain::from_heightmap_file(*path, g));
  }
  const auto a = convert::reals_of(heightmap, "Terrain.from_heightmap: heightmap",
                                   "a 2-D array-like of numbers or a path");
  if (a.ndim() != 2) {
    throw py::type_error("Terrain.from_heightmap: heightmap must be a 2-D array, got " +
                         convert::describe_array(a));
  }
  if (a.shape(0) > INT_MAX || a.shape(1) > INT_MAX) {
    throw Error("Terrain.from_heightmap: heightmap is too large, got " +
                convert::describe_array(a));
  }
  const cv::Mat values(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_64FC1,
                       const_cast<double*>(a.data()));
  py::gil_scoped_release release;
  return std::make_unique<Terrain>(Terrain::from_heightmap(values, g));
}

std::unique_ptr<Terrain> from_mesh_py(const py::object& path) {
  const std::string p = required_path(path, "Terrain.from_mesh: path");
  py::gil_scoped_release release;
  return std::make_unique<Terrain>(Terrain::from_mesh(p));
}

std::unique_ptr<Terrain> from_triangles_py(const py::object& vertices,
                                           const py::object& triangles) {
  const auto v = rows_of<3>(vertices, "Terrain.from_triangles: vertices");
  const auto raw = convert::integers_of(triangles, "Terrain.from_triangles: triangles",
                                        "an (M, 3) array-like of ints");
  if (raw.size() != 0 && (raw.ndim() != 2 || raw.shape(1) != 3)) {
    throw Error("Terrain.from_triangles: triangles must have shape (M, 3), got " +
                convert::describe_array(raw));
  }
  std::vector<Eigen::Vector3i> t(static_cast<std::size_t>(raw.size() / 3));
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const long long index = raw.data()[3 * i + k];
      if (index < 0 || index >= static_cast<long long>(v.size())) {
        throw Error("Terrain.from_triangles: triangles row " + std::to_string(i) +
                    " refers to vertex " + std::to_string(index) + " of " +
                    std::to_string(v.size()));
      }
      t[i][k] = static_cast<int>(index);
    }
  }
  return convert::calling("Terrain.from_triangles", [&] {
    py::gil_scoped_release release;
    return std::make_unique<Terrain>(Terrain::from_triangles(v, t));
  });
}

py::array_t<double> heights_at_py(const Terrain& terrain, const py::object& north_east) {
  const auto ne = rows_of<2>(north_east, "Terrain.heights_at: north_east");
  std::vector<std::optional<double>> h;
  {
    py::gil_scoped_release release;
    h = terrain.heights_at(ne);
  }
  py::array_t<double> out(static_cast<py::ssize_t>(h.size()));
  double* o = out.mutable_data();
  for (std::size_t i = 0; i < h.size(); ++i) o[i] = h[i].value_or(kNaN);
  return out;
}

py::object raycast_py(const Terrain& terrain, const py::object& origins,
                      const py::object& directions) {
  bool single_origin = false, single_direction = false;
  const auto o = rows_of<3>(origins, "Terrain.raycast: origins", &single_origin);
  const auto d = rows_of<3>(directions, "Terrain.raycast: directions", &single_direction);
  // One origin (or one direction) goes with every row of the other.
  const std::size_t n = single_origin ? d.size() : (single_direction ? o.size() : o.size());
  if (!single_origin && !single_direction && o.size() != d.size()) {
    throw Error("Terrain.raycast: origins and directions differ in length (" +
                std::to_string(o.size()) + " and " + std::to_string(d.size()) + ")");
  }
  std::vector<Ray> rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    rays[i].origin = o[single_origin ? 0 : i];
    rays[i].direction = d[single_direction ? 0 : i];
    if (rays[i].direction.squaredNorm() == 0) {
      throw Error("Terrain.raycast: directions" +
                  (single_direction ? std::string() : " row " + std::to_string(i)) +
                  " has zero length");
    }
  }
  std::vector<double> t;
  {
    py::gil_scoped_release release;
    t = terrain.raycast(rays);
  }
  if (single_origin && single_direction) return py::float_(t[0]);
  py::array_t<double> out(static_cast<py::ssize_t>(t.size()));
  std::copy(t.begin(), t.end(), out.mutable_data());
  return out;
}

}  // namespace

namespace {

void bind_terrain(py::module_& m) {
  py::class_<Terrain>(m, "Terrain",
                      R"doc(The known ground: an Embree scene of triangles, for the floors of
bounding cylinders and for casting rays.

Build one with Terrain.flat(), Terrain.from_heightmap(), Terrain.from_mesh() or
Terrain.from_triangles(). Heights and altitudes (height_at, heights_at, lowest_ground_altitude,
vertex altitudes) are up positive; lowest_ground and ray coordinates are NED down (-altitude).
Thread-safe.)doc")
      .def_static("flat", &flat_py, py::arg("altitude"), py::arg("half_extent") = 1e5,
                  R"doc(flat(altitude, half_extent=1e5) -> Terrain

A horizontal plane at `altitude` (metres, up positive) reaching half_extent metres from the origin
north and east each way.)doc")
      .def_static(
          "from_heightmap", &from_heightmap_py, py::arg("heightmap"),
          py::arg("origin") = py::make_tuple(0.0, 0.0), py::arg("cell_size") = 1.0,
          py::arg("height_scale") = 1.0, py::arg("height_offset") = 0.0,
          R"doc(from_heightmap(heightmap, origin=(0, 0), cell_size=1.0, height_scale=1.0, height_offset=0.0) -> Terrain

A grid of two triangles per cell from a heightmap: a 2-D array-like of numbers (at least 2x2), or
the path (str or os.PathLike) of a one-channel 8- or 16-bit PNG or TIFF.

Value (row r, column c) is at north = origin[0] - r * cell_size, east = origin[1] + c * cell_size
(row 0 is the northern edge, like a map), altitude = value * height_scale + height_offset.

Raises ValueError for NaN values, a non-positive cell size, a missing or unreadable file;
TypeError for an array that is not 2-D or not numbers.)doc")
      .def_static("from_mesh", &from_mesh_py, py::arg("path"),
                  R"doc(from_mesh(path) -> Terrain

A triangle mesh from an OBJ or PLY file (ASCII or binary little-endian) whose vertices are
(north, east, altitude); polygons are fanned into triangles. Raises ValueError for a missing file,
an unknown extension or a malformed or empty mesh.)doc")
      .def_static("from_triangles", &from_triangles_py, py::arg("vertices"), py::arg("triangles"),
                  R"doc(from_triangles(vertices, triangles) -> Terrain

A mesh from (N, 3) vertices (north, east, altitude) and (M, 3) integer triangles (vertex
indices).)doc")
      .def(
          "height_at",
          [](const Terrain& t, double north, double east) { return t.height_at(north, east); },
          py::arg("north"), py::arg("east"),
          "height_at(north, east) -> float | None\n\nThe altitude (up positive) of the highest "
          "ground at (north, east), or None where there is none.")
      .def("heights_at", &heights_at_py, py::arg("north_east"),
           "heights_at(north_east) -> numpy.ndarray\n\nThe altitudes (N,) of the highest ground "
           "at (N, 2) (north, east) positions; NaN where there is none. The GIL is released.")
      .def("raycast", &raycast_py, py::arg("origins"), py::arg("directions"),
           R"doc(raycast(origins, directions) -> numpy.ndarray | float

The distance along each ray (NED origin and direction; the direction need not be unit) to its first
hit, in units of the direction's length; inf where it hits nothing.

origins, directions  (N, 3) arrays; either may be one (3,) vector shared by every ray

Returns (N,) float64, or a float when both are single vectors. Raises ValueError for NaN or
zero-length directions. The GIL is released (packets of 16 rays over the library's threads).)doc")
      .def(
          "lowest_ground",
          [](const Terrain& t, const py::object& centre, double radius) {
            return t.lowest_ground(convert::vector2_of(centre, "Terrain.lowest_ground: centre"),
                                   radius);
          },
          py::arg("centre"), py::arg("radius"),
          "lowest_ground(centre, radius) -> float | None\n\nNED down (not altitude: the name "
          "is kept from before the conventions) of the lowest ground under the disc (centre "
          "(north, east), radius metres; sampled on the centre and 8 rings of 32 points), or None "
          "when no sample finds ground. lowest_ground_altitude() is the same as an altitude.")
      .def(
          "lowest_ground_altitude",
          [](const Terrain& t, const py::object& centre, double radius) -> std::optional<double> {
            const auto down = convert::calling("Terrain.lowest_ground_altitude", [&] {
              return t.lowest_ground(
                  convert::vector2_of(centre, "Terrain.lowest_ground_altitude: centre"), radius);
            });
            if (!down) return std::nullopt;
            return -*down;
          },
          py::arg("centre"), py::arg("radius"),
          "lowest_ground_altitude(centre, radius) -> float | None\n\nThe altitude (up "
          "positive) of the lowest ground under the disc: -lowest_ground(centre, radius).")
      .def_property_readonly("triangle_count", &Terrain::triangle_count,
                             "The number of triangles in the scene.")
      .def(
          "__repr__",
          [](const Terrain& t) {
            return "Terrain(triangle_count=" + std::to_string(t.triangle_count()) + ")";
          },
          "Terrain(triangle_count=...).");
}

void bind_clustering_functions(py::module_& m) {
  m.def("cluster", &cluster_py, py::arg("points"), py::arg("threshold"),
        py::arg("linkage") = "single", py::arg("min_size") = 1,
        R"doc(cluster(points, threshold, linkage="single", min_size=1) -> numpy.ndarray

Flat clusters of an agglomerative clustering of (N, 3) points cut at the distance `threshold`
(metres): the same partition as scipy.cluster.hierarchy.fcluster(linkage(points, method),
threshold, criterion="distance") (reference paper, III).

linkage   "single" (the paper's: closest members; O(n log n), no size limit), "complete"
          (farthest members) or "average" (UPGMA); the last two take O(n^2) memory, at most
          6000 points.
min_size  clusters with fewer points are dropped (label -1): the paper's wrong correlations.

Returns int64 labels (N,): 0, 1, ... in the order of each cluster's first point, -1 for dropped
points. Raises ValueError for a negative or non-finite threshold, min_size < 1, an unknown
linkage, NaN points or too many points for complete/average. The GIL is released.)doc");

  m.def("minimum_enclosing_circle", &minimum_enclosing_circle_py, py::arg("points"),
        R"doc(minimum_enclosing_circle(points) -> (centre, radius)

The smallest circle enclosing (N, 2) points, N >= 1 (Welzl's algorithm; exact up to rounding):
centre as a float64 (2,) array and the radius. One point gives radius 0. Raises ValueError for no
points or NaN ones.)doc");
}

void bind_cylinder(py::module_& m) {
  py::class_<Cylinder> cylinder(m, "Cylinder",
                                R"doc(A vertical cylinder around one obstacle cluster (NED).

Cylinder(centre, radius, top, floor=None, label=0, count=0)

centre  (north, east) of the disc axis, metres
radius  metres, >= 0
top     NED down of the highest point (the most negative down): -40 for a 40 m wall on ground at 0
floor   NED down of the ground under the disc, or None: open, extending downward without end
top_altitude, floor_altitude  the same as altitudes (up positive): -top, -floor
label   the cluster's label; count: the points in it

bounding_cylinders() makes them; AvoidanceManager.update() flies around them.)doc");
  cylinder
      .def(py::init(&make_cylinder), py::arg("centre"), py::arg("radius"), py::arg("top"),
           py::arg("floor") = py::none(), py::arg("label") = 0, py::arg("count") = 0,
           "A cylinder from its axis (north, east), radius, top and floor (NED down, None for "
           "open). ValueError for NaN values or a negative radius.")
      .def_property(
          "label", [](const Cylinder& c) { return c.label; },
          [](Cylinder& c, int v) { c.label = v; }, "The cluster's label.")
      .def_property(
          "count", [](const Cylinder& c) { return c.count; },
          [](Cylinder& c, int v) { convert::assign_validated(c, &Cylinder::count, v); },
          "The number of points in the cluster.");
  convert::def_vector<Cylinder, 2>(cylinder, "centre", &Cylinder::centre, "Cylinder",
                                   "(north, east) of the axis, metres, a read-only float64 array "
                                   "(assign the whole vector).");
  convert::def_number(cylinder, "radius", &Cylinder::radius, "The radius in metres.");
  convert::def_number(cylinder, "top", &Cylinder::top,
                      "NED down of the top (the highest point): -40 for a 40 m wall on ground at "
                      "0. top_altitude is the same, up positive.");
  cylinder
      .def_property(
          "floor", [](const Cylinder& c) { return c.floor; },
          [](Cylinder& c, const py::object& v) {
            convert::assign_validated(c, &Cylinder::floor, floor_of(v, "Cylinder: floor"));
          },
          "NED down of the ground under the disc, or None when the cylinder is open below. "
          "floor_altitude is the same, up positive.")
      .def_property(
          "top_altitude", &Cylinder::top_altitude,
          [](Cylinder& c, double altitude) {
            convert::assign_validated(c, &Cylinder::top, -altitude);
          },
          "The altitude of the top in metres, up positive: -top (40 for a 40 m wall on ground at "
          "0).")
      .def_property(
          "floor_altitude", &Cylinder::floor_altitude,
          [](Cylinder& c, const py::object& v) {
            const std::optional<double> altitude = floor_of(v, "Cylinder: floor_altitude");
            convert::assign_validated(c, &Cylinder::floor,
                                      altitude ? std::optional<double>(-*altitude) : std::nullopt);
          },
          "The altitude of the ground under the disc, up positive (-floor), or None when open.")
      .def("spans", &Cylinder::spans, py::arg("down"),
           "spans(down) -> bool\n\nWhether NED down `down` lies within the cylinder's height "
           "range (top <= down <= floor; no lower bound when open).")
      .def("__repr__", &cylinder_repr,
           "Cylinder(label=..., count=..., centre=(n, e), radius=..., top=..., floor=...).");
}

void bind_cylinder_functions(py::module_& m) {
  m.def("bounding_cylinders", &bounding_cylinders_py, py::arg("points"), py::arg("labels"),
        py::arg("terrain") = py::none(),
        R"doc(bounding_cylinders(points, labels, terrain=None) -> list[Cylinder]

One vertical cylinder per label >= 0 (in label order) around the (N, 3) NED points with that label
(e.g. cluster()'s labels): the disc is the minimum enclosing circle of their (north, east), the top
the highest point, the floor the lowest ground of `terrain` under the disc, or None (open) without a
terrain or where it has no ground. Labels -1 are ignored. The GIL is released.)doc");
}

void bind_path_crossing(py::module_& m) {
  py::class_<PathCrossing>(m, "PathCrossing",
                           R"doc(Where a path segment crosses a cylinder (path_crossing()).

entry, exit  fractions of the segment (0..1) where it enters and leaves the cylinder
distance     metres along the segment from its start to the entry)doc")
      .def_readonly("entry", &PathCrossing::entry, "Fraction of the segment at the entry, 0..1.")
      .def_readonly("exit", &PathCrossing::exit, "Fraction of the segment at the exit, 0..1.")
      .def_readonly("distance", &PathCrossing::distance,
                    "Metres along the segment from its start to the entry.")
      .def(
          "__repr__",
          [](const PathCrossing& x) {
            return "PathCrossing(entry=" + number(x.entry) + ", exit=" + number(x.exit) +
                   ", distance=" + number(x.distance) + ")";
          },
          "PathCrossing(entry=..., exit=..., distance=...).");
}

void bind_crossing_functions(py::module_& m) {
  m.def("path_crossing", &path_crossing_py, py::arg("cylinder"), py::arg("start"), py::arg("end"),
        py::arg("margin") = 0.0,
        R"doc(path_crossing(cylinder, start, end, margin=0) -> PathCrossing | None

Where the segment start -> end (NED points) enters the cylinder inflated by `margin` metres, counting
only the part of the segment within the cylinder's height range; None when it does not cross.
Raises ValueError for non-finite points or a negative margin.)doc");

  m.def("nearest_crossing", &nearest_crossing_py, py::arg("cylinders"), py::arg("start"),
        py::arg("end"), py::arg("margin") = 0.0,
        R"doc(nearest_crossing(cylinders, start, end, margin=0) -> int | None

The index in `cylinders` (a sequence of Cylinder) of the one whose crossing of the segment
start -> end is nearest `start`, or None when none crosses.)doc");
}

void bind_map_point(py::module_& m) {
  py::class_<MapPoint> map_point(m, "MapPoint", R"doc(A located feature in a FeatureMap.

MapPoint(id, position, covariance=None, last_seen=0.0)

id          the track id
position    (north, east, down), metres
covariance  3x3 (metres^2); None: zeros
last_seen   seconds)doc");
  map_point
      .def(py::init(&make_map_point), py::arg("id"), py::arg("position"),
           py::arg("covariance") = py::none(), py::arg("last_seen") = 0.0,
           "ValueError for a NaN position, covariance or time.")
      .def_readwrite("id", &MapPoint::id, "The track id.");
  convert::def_vector<MapPoint, 3>(map_point, "position", &MapPoint::position, "MapPoint",
                                   "(north, east, down) in metres, a read-only float64 array "
                                   "(assign the whole vector).");
  map_point.def_property(
      "covariance", [](const MapPoint& p) { return convert::matrix_array(p.covariance, false); },
      [](MapPoint& p, const py::object& v) {
        convert::assign_validated(p, &MapPoint::covariance,
                                  Eigen::Matrix3d(convert::matrix3_of(v, "MapPoint: covariance")));
      },
      "The 3x3 position covariance in metres^2, a read-only array (assign the whole matrix).");
  convert::def_number(map_point, "last_seen", &MapPoint::last_seen,
                      "When the feature was last seen, seconds.");
  map_point.def("__repr__", &map_point_repr,
                "MapPoint(id=..., position=(n, e, d), last_seen=...).");
}

void bind_feature_map(py::module_& m) {
  py::class_<FeatureMap>(m, "FeatureMap", R"doc(A sparse map of located features keyed by track id.

FeatureMap(max_age=10.0)

Points not seen for more than max_age seconds are dropped by age_out(now).)doc")
      .def(py::init<double>(), py::arg("max_age") = 10.0,
           "ValueError for a max_age that is not positive.")
      .def("update", &FeatureMap::update, py::arg("point"),
           "update(point) -> None\n\nInserts the MapPoint, or replaces the one with its id.")
      .def("erase", &FeatureMap::erase, py::arg("id"),
           "erase(id) -> bool\n\nRemoves the point of track `id`; whether there was one.")
      .def("age_out", &FeatureMap::age_out, py::arg("now"),
           "age_out(now) -> int\n\nDrops every point last seen before now - max_age; returns how "
           "many.")
      .def("points", &FeatureMap::points,
           "points() -> list[MapPoint]\n\nCopies of the points, by id.")
      .def(
          "positions", [](const FeatureMap& f) { return convert::rows_array<3>(f.positions()); },
          "positions() -> numpy.ndarray\n\nThe points' positions as a float64 (N, 3) array, by "
          "id (ready for cluster()).")
      .def_property_readonly("max_age", &FeatureMap::max_age, "The age limit in seconds.")
      .def("__len__", &FeatureMap::size, "The number of points.")
      .def(
          "__repr__",
          [](const FeatureMap& f) {
            return "FeatureMap(" + std::to_string(f.size()) +
                   " points, max_age=" + number(f.max_age()) + ")";
          },
          "FeatureMap(N points, max_age=...).");
}

}  // namespace

void bind_mapping(py::module_& m) {
  bind_terrain(m);
  bind_clustering_functions(m);
  bind_cylinder(m);
  bind_cylinder_functions(m);
  bind_path_crossing(m);
  bind_crossing_functions(m);
  bind_map_point(m);
  bind_feature_map(m);
}

}  // namespace sightline::python
