// sightline.Camera, Pose and Gimbal; rays through pixels, projection, the rotation homography and
// the localisation of features from their rays (geometry.hpp; reference paper, II.E).
//
// Inputs are small, so they are copied into Eigen and OpenCV types (convert.hpp); results come
// back as new float64 numpy arrays, values read from a Pose or Gimbal as read-only ones. Rays are
// (origin, direction) arrays in Python. Pose, Gimbal and Camera validate themselves (core).
#include <cmath>
#include <limits>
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
#include "sightline/geometry.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

using convert::number;
using convert::rows_of;
using convert::vector3_of;
using convert::vector_text;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> distortion_of(const py::object& obj, const std::string& name) {
  const auto a = convert::reals_of(obj, name, "a sequence of 0, 4, 5 or 8 numbers");
  if (a.size() == 0) return {};
  if (a.ndim() != 1) {
    throw Error(name + " must be a flat sequence of 0, 4, 5 or 8 numbers, got " +
                convert::describe_array(a));
  }
  return {a.data(), a.data() + a.size()};
}

Camera make_camera(double fx, double fy, double cx, double cy, int width, int height,
                   const py::object& distortion) {
  Camera c;
  c.fx = fx;
  c.fy = fy;
  c.cx = cx;
  c.cy = cy;
  c.width = width;
  c.height = height;
  c.distortion = distortion_of(distortion, "Camera: distortion");
  c.validate();
  return c;
}

// A setter that changes a copy and validates it, so that a Camera is never left invalid.
template <class T>
auto camera_setter(T Camera::*field) {
  return [field](Camera& c, T value) {
    Camera changed = c;
    changed.*field = std::move(value);
    changed.validate();
    c = std::move(changed);
  };
}

std::string camera_repr(const Camera& c) {
  std::string d = "[";
  for (std::size_t i = 0; i < c.distortion.size(); ++i) {
    if (i) d += ", ";
    d += number(c.distortion[i]);
  }
  return "Camera(fx=" + number(c.fx) + ", fy=" + number(c.fy) + ", cx=" + number(c.cx) +
         ", cy=" + number(c.cy) + ", width=" + std::to_string(c.width) +
         ", height=" + std::to_string(c.height) + ", distortion=" + d + "])";
}

Pose make_pose(const py::object& position, double yaw, double pitch, double roll) {
  Pose p;
  p.position = vector3_of(position, "Pose: position", false);
  p.yaw = yaw;
  p.pitch = pitch;
  p.roll = roll;
  p.validate();
  return p;
}

std::string pose_repr(const Pose& p) {
  return "Pose(position=" + vector_text<3>(p.position) + ", yaw=" + number(p.yaw) +
         ", pitch=" + number(p.pitch) + ", roll=" + number(p.roll) + ")";
}

Gimbal make_gimbal(double azimuth, double elevation, const py::object& offset) {
  Gimbal g;
  g.azimuth = azimuth;
  g.elevation = elevation;
  g.offset = vector3_of(offset, "Gimbal: offset", false);
  g.validate();
  return g;
}

std::string gimbal_repr(const Gimbal& g) {
  return "Gimbal(azimuth=" + number(g.azimuth) + ", elevation=" + number(g.elevation) +
         ", offset=" + vector_text<3>(g.offset) + ")";
}

py::tuple pixel_to_ray_py(const Camera& camera, const Pose& pose, const py::object& pixels,
                          const std::optional<Gimbal>& gimbal) {
  bool single = false;
  const std::vector<cv::Point2d> points =
      convert::points_of(pixels, "pixel_to_ray: pixels", &single, true);
  const std::vector<Ray> rays = convert::calling("pixel_to_ray", [&] {
    return pixels_to_rays(camera, pose, gimbal.value_or(Gimbal{}), points);
  });
  if (single)
    return py::make_tuple(convert::vector_array<3>(rays[0].origin),
                          convert::vector_array<3>(rays[0].direction));
  std::vector<Eigen::Vector3d> origins, directions;
  origins.reserve(rays.size());
  directions.reserve(rays.size());
  for (const Ray& r : rays) {
    origins.push_back(r.origin);
    directions.push_back(r.direction);
  }
  return py::make_tuple(convert::rows_array<3>(origins), convert::rows_array<3>(directions));
}

py::array_t<double> project_py(const Camera& camera, const Pose& pose, const py::object& points,
                               const std::optional<Gimbal>& gimbal) {
  bool single = false;
  const auto rows = rows_of<3>(points, "project: points", &single);
  const auto pixels = project(camera, pose, gimbal.value_or(Gimbal{}), rows);
  std::vector<Eigen::Vector2d> out;
  out.reserve(pixels.size());
  for (const auto& p : pixels)
    out.push_back(p ? Eigen::Vector2d(p->x, p->y) : Eigen::Vector2d(kNaN, kNaN));
  if (single) return py::array_t<double>(py::ssize_t{2}, out[0].data());
  return convert::rows_array<2>(out);
}

RayIntersection closest_points_py(const py::object& p1, const py::object& v1, const py::object& p2,
                                  const py::object& v2, double min_angle) {
  // min_angle is checked by the core. Non-finite rays are reported by the status, not raised.
  const Ray a{vector3_of(p1, "closest_points: p1", false),
              vector3_of(v1, "closest_points: v1", false)};
  const Ray b{vector3_of(p2, "closest_points: p2", false),
              vector3_of(v2, "closest_points: v2", false)};
  return closest_points(a, b, min_angle);
}

py::tuple intersect_rays_py(const py::object& p1, const py::object& v1, const py::object& p2,
                            const py::object& v2, double min_angle) {
  const RayIntersection r = intersect_rays(
      vector3_of(p1, "intersect_rays: p1"), vector3_of(v1, "intersect_rays: v1"),
      vector3_of(p2, "intersect_rays: p2"), vector3_of(v2, "intersect_rays: v2"), min_angle);
  return py::make_tuple(convert::vector_array<3>(r.point), r.gap);
}

std::string failure_reason(RayStatus status) {
  switch (status) {
    case RayStatus::Parallel:
      return "fewer than two rays, or rays within min_angle of parallel (no parallax)";
    case RayStatus::BehindCamera:
      return "the point lies behind a ray's origin";
    case RayStatus::NonFinite:
      return "a ray has a NaN or infinite origin or a zero, NaN or infinite direction";
    case RayStatus::NoBaseline:
      return "every ray starts at the same origin (no baseline, so no parallax)";
    case RayStatus::Ok:
      break;
  }
  return "ok";
}

py::tuple triangulate_py(const py::object& origins, const py::object& directions,
                         double sigma_angle, double min_angle) {
  // sigma_angle and min_angle are checked by the core.
  const auto o = rows_of<3>(origins, "triangulate: origins");
  const auto d = rows_of<3>(directions, "triangulate: directions");
  if (o.size() != d.size()) {
    throw Error("triangulate: origins and directions differ in length (" +
                std::to_string(o.size()) + " and " + std::to_string(d.size()) + ")");
  }
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i].norm() == 0)
      throw Error("triangulate: directions row " + std::to_string(i) + " has zero length");
  std::vector<Ray> rays(o.size());
  for (std::size_t i = 0; i < o.size(); ++i) rays[i] = {o[i], d[i]};
  const Triangulation t = triangulate(rays, sigma_angle, min_angle);
  if (t.status != RayStatus::Ok) {
    throw Error("triangulate: cannot locate the point (status '" +
                std::string(ray_status_name(t.status)) + "'): " + failure_reason(t.status));
  }
  return py::make_tuple(convert::vector_array<3>(t.point), convert::matrix_array(t.covariance));
}

}  // namespace

namespace {

void bind_camera(py::module_& m) {
  py::class_<Camera> camera(m, "Camera", R"doc(Pinhole intrinsics with OpenCV's distortion model.

Camera(fx, fy, cx, cy, width, height, distortion=())

fx, fy      focal lengths in pixels, positive
cx, cy      the principal point in pixels (x right, y down; pixel centres at integers)
width, height  the image size in pixels, positive
distortion  OpenCV's coefficients k1 k2 p1 p2 [k3 [k4 k5 k6]]: 0, 4, 5 or 8 numbers

Every field can be assigned; an assignment that would make the camera invalid raises ValueError
and leaves it unchanged. The camera frame has x right, y down and z along the optical axis.)doc");
  camera
      .def(py::init(&make_camera), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
           py::arg("width"), py::arg("height"), py::arg("distortion") = py::tuple(),
           "Checks every field: ValueError for a non-positive or non-finite focal length, a "
           "non-positive size or a distortion of the wrong length.")
      .def_static("from_fov", &Camera::from_fov, py::arg("width"), py::arg("height"),
                  py::arg("fov"),
                  R"doc(from_fov(width, height, fov) -> Camera

A distortion-free camera with the horizontal field of view `fov` (radians, in (0, pi)), square
pixels and the principal point at the image centre ((width - 1) / 2, (height - 1) / 2).)doc")
      .def(
          "matrix", [](const Camera& c) { return convert::matx_array(c.matrix()); },
          "matrix() -> numpy.ndarray\n\nThe 3x3 float64 intrinsic matrix K = [[fx, 0, cx], [0, "
          "fy, cy], [0, 0, 1]].")
      .def_property(
          "fx", [](const Camera& c) { return c.fx; }, camera_setter(&Camera::fx),
          "Horizontal focal length in pixels.")
      .def_property(
          "fy", [](const Camera& c) { return c.fy; }, camera_setter(&Camera::fy),
          "Vertical focal length in pixels.")
      .def_property(
          "cx", [](const Camera& c) { return c.cx; }, camera_setter(&Camera::cx),
          "Principal point x in pixels.")
      .def_property(
          "cy", [](const Camera& c) { return c.cy; }, camera_setter(&Camera::cy),
          "Principal point y in pixels.")
      .def_property(
          "width", [](const Camera& c) { return c.width; }, camera_setter(&Camera::width),
          "Image width in pixels.")
      .def_property(
          "height", [](const Camera& c) { return c.height; }, camera_setter(&Camera::height),
          "Image height in pixels.")
      .def_property(
          "distortion",
          [](const Camera& c) {
            return convert::read_only(py::array_t<double>(
                static_cast<py::ssize_t>(c.distortion.size()), c.distortion.data()));
          },
          [](Camera& c, const py::object& value) {
            Camera changed = c;
            changed.distortion = distortion_of(value, "Camera: distortion");
            changed.validate();
            c = std::move(changed);
          },
          "OpenCV's distortion coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]]) as a read-only float64 "
          "array (assign the whole sequence to change them); empty for none.")
      .def("__repr__", &camera_repr, "Camera(fx=..., fy=..., cx=..., cy=..., width=..., ...).");
}

void bind_pose(py::module_& m) {
  py::class_<Pose> pose(m, "Pose", R"doc(The vehicle's position and attitude.

Pose(position=(0, 0, 0), yaw=0, pitch=0, roll=0)

position  (north, east, down) in metres (NED: altitude h is down = -h)
yaw, pitch, roll  Z-Y-X Euler angles in radians: body-to-NED rotation Rz(yaw) Ry(pitch) Rx(roll)

NaN or infinite values raise ValueError, at construction and on assignment. position reads as a
read-only array: assign the whole vector (pose.position = (n, e, d)) to change it.)doc");
  pose.def(py::init(&make_pose), py::arg("position") = py::make_tuple(0.0, 0.0, 0.0),
           py::arg("yaw") = 0.0, py::arg("pitch") = 0.0, py::arg("roll") = 0.0,
           "A pose from a NED position (3 numbers) and Z-Y-X angles in radians.");
  convert::def_vector<Pose, 3>(pose, "position", &Pose::position, "Pose",
                               "(north, east, down) in metres, a read-only float64 array (assign "
                               "the whole vector to change it).");
  pose.def_property(
      "altitude", [](const Pose& p) { return -p.position.z(); },
      [](Pose& p, double altitude) {
        Eigen::Vector3d position = p.position;
        position.z() = -altitude;
        convert::assign_validated(p, &Pose::position, position);
      },
      "Altitude in metres, up positive: -position[2].");
  convert::def_number(pose, "yaw", &Pose::yaw, "Yaw (heading) in radians, about down.");
  convert::def_number(pose, "pitch", &Pose::pitch, "Pitch in radians, nose up positive.");
  convert::def_number(pose, "roll", &Pose::roll, "Roll in radians, right wing down positive.");
  pose.def("__repr__", &pose_repr, "Pose(position=(n, e, d), yaw=..., pitch=..., roll=...).");
}

void bind_gimbal(py::module_& m) {
  py::class_<Gimbal> gimbal(m, "Gimbal", R"doc(Where the camera points relative to the body.

Gimbal(azimuth=0, elevation=0, offset=(0, 0, 0))

azimuth    radians about the body's z (down) axis, positive to the right
elevation  radians about the gimbal's y axis, positive up (negative looks down)
offset     the camera centre in the body frame (forward, right, down), metres

The default looks straight ahead along the body's x axis. NaN or infinite values raise ValueError.)doc");
  gimbal.def(py::init(&make_gimbal), py::arg("azimuth") = 0.0, py::arg("elevation") = 0.0,
             py::arg("offset") = py::make_tuple(0.0, 0.0, 0.0),
             "A gimbal from azimuth and elevation (radians) and the camera's body-frame offset.");
  convert::def_number(gimbal, "azimuth", &Gimbal::azimuth,
                      "Azimuth in radians, positive to the right.");
  convert::def_number(gimbal, "elevation", &Gimbal::elevation,
                      "Elevation in radians, positive up.");
  convert::def_vector<Gimbal, 3>(gimbal, "offset", &Gimbal::offset, "Gimbal",
                                 "The camera centre in the body frame (forward, right, down), "
                                 "metres, a read-only float64 array (assign the whole vector).");
  gimbal.def("__repr__", &gimbal_repr, "Gimbal(azimuth=..., elevation=..., offset=(x, y, z)).");
}

void bind_frames_and_rays(py::module_& m) {
  m.def("body_to_ned", &body_to_ned, py::arg("pose"),
        "body_to_ned(pose) -> numpy.ndarray\n\nThe 3x3 rotation from the body frame to NED: "
        "Rz(yaw) Ry(pitch) Rx(roll).");
  m.def(
      "camera_to_ned",
      [](const Pose& p, const std::optional<Gimbal>& g) {
        return camera_to_ned(p, g.value_or(Gimbal{}));
      },
      py::arg("pose"), py::arg("gimbal") = py::none(),
      "camera_to_ned(pose, gimbal=None) -> numpy.ndarray\n\nThe 3x3 rotation from the camera "
      "frame (x right, y down, z optical axis) to NED; its columns are the camera's axes in NED.");
  m.def(
      "camera_centre",
      [](const Pose& p, const std::optional<Gimbal>& g) {
        return camera_centre(p, g.value_or(Gimbal{}));
      },
      py::arg("pose"), py::arg("gimbal") = py::none(),
      "camera_centre(pose, gimbal=None) -> numpy.ndarray\n\nThe camera centre in NED (3,): the "
      "pose's position plus the gimbal offset rotated into NED.");

  m.def("pixel_to_ray", &pixel_to_ray_py, py::arg("camera"), py::arg("pose"), py::arg("pixels"),
        py::arg("gimbal") = py::none(),
        R"doc(pixel_to_ray(camera, pose, pixels, gimbal=None) -> (origin, direction)

The rays through pixels: each pixel (x, y) is undistorted with OpenCV (iterated to 1e-14), then
rotated into NED through the gimbal (default: looking straight ahead) and the pose.

pixels  one pixel (x, y), or N of them: (N, 2), OpenCV's (N, 1, 2), or select_features' (N, 3)
        (x, y, strength: the third column ignored); (3,) is one such row

Returns float64 arrays: origin (3,) and unit direction (3,) for one pixel, (N, 3) and (N, 3) for
N pixels. The origin is the camera centre (camera_centre(pose, gimbal)). Raises ValueError for
pixels of the wrong shape or with NaN, TypeError for non-numbers.)doc");

  m.def("project", &project_py, py::arg("camera"), py::arg("pose"), py::arg("points"),
        py::arg("gimbal") = py::none(),
        R"doc(project(camera, pose, points, gimbal=None) -> numpy.ndarray

The pixels (x, y) that NED points project to, with the camera's distortion (cv2.projectPoints):
the inverse of pixel_to_ray.

points  one point (north, east, down), or an (N, 3) array-like of them

Returns a float64 (2,) array for one point, (N, 2) for N points; a point on or behind the camera's
image plane gives (nan, nan). Raises ValueError for points of the wrong shape or with NaN.)doc");

  m.def(
      "rotation_homography",
      [](const Camera& camera, const Pose& from, const Pose& to, const std::optional<Gimbal>& g) {
        return convert::matx_array(rotation_homography(camera, from, to, g.value_or(Gimbal{})));
      },
      py::arg("camera"), py::arg("pose_from"), py::arg("pose_to"), py::arg("gimbal") = py::none(),
      R"doc(rotation_homography(camera, pose_from, pose_to, gimbal=None) -> numpy.ndarray

The 3x3 homography K R K^-1 (normalised so that H[2, 2] = 1) that maps pixels of the image taken
at pose_from to the image at pose_to for points at infinity (distortion ignored): the tracker's
search prediction while the vehicle turns (Tracker.update(frame, homography=...)).)doc");

  // An enum.IntEnum, like sightline.TrackStatus: members are ints, named by ray_status_name().
  py::list members;
  for (int code = 0; code <= static_cast<int>(RayStatus::NoBaseline); ++code) {
    members.append(
        py::make_tuple(std::string(ray_status_name(static_cast<RayStatus>(code))), code));
  }
  py::object status_enum = py::module_::import("enum").attr("IntEnum")(
      "RayStatus", members, py::arg("module") = "sightline");
  status_enum.attr("__doc__") =
      R"doc(Why a feature could not be localised from its rays, an enum.IntEnum.

ok             localised
parallel       fewer than two rays, or rays within min_angle of parallel (no parallax)
behind_camera  the closest points lie behind a ray's origin
non_finite     a NaN or infinite input, or a zero-length direction
no_baseline    every ray starts at the same origin: no parallax, whatever the directions)doc";
  m.attr("RayStatus") = status_enum;
  // Kept for the process's lifetime (the module holds it too), so no destructor runs after Python.
  const py::handle status_type = status_enum.release();

  py::class_<RayIntersection>(m, "RayIntersection",
                              R"doc(The closest points of two rays (closest_points()).

status  a sightline.RayStatus (only "ok" and "behind_camera" set the other fields; two rays from
        one origin are "no_baseline")
point   the midpoint of the two closest points, NED (3,)
gap     the distance between the two closest points, metres
k1, k2  the distances along the (unit) directions from each origin to its closest point)doc")
      .def_property_readonly(
          "status",
          [status_type](const RayIntersection& r) {
            return status_type(static_cast<int>(r.status));
          },
          "The sightline.RayStatus.")
      .def_property_readonly(
          "point",
          [](const RayIntersection& r) { return convert::vector_array<3>(r.point, false); },
          "The midpoint of the closest points, NED (3,), a read-only array.")
      .def_readonly("gap", &RayIntersection::gap, "The distance between the closest points.")
      .def_readonly("k1", &RayIntersection::k1, "Distance along the first ray's unit direction.")
      .def_readonly("k2", &RayIntersection::k2, "Distance along the second ray's unit direction.")
      .def_property_readonly(
          "ok", [](const RayIntersection& r) { return r.status == RayStatus::Ok; },
          "Whether status is RayStatus.ok.")
      .def(
          "__repr__",
          [](const RayIntersection& r) {
            return "RayIntersection(status=" + std::string(ray_status_name(r.status)) +
                   ", point=" + vector_text<3>(r.point) + ", gap=" + number(r.gap) +
                   ", k1=" + number(r.k1) + ", k2=" + number(r.k2) + ")";
          },
          "RayIntersection(status=..., point=(n, e, d), gap=..., k1=..., k2=...).");
}

void bind_intersection_functions(py::module_& m) {
  m.def("closest_points", &closest_points_py, py::arg("p1"), py::arg("v1"), py::arg("p2"),
        py::arg("v2"), py::arg("min_angle") = 1e-4,
        R"doc(closest_points(p1, v1, p2, v2, min_angle=1e-4) -> RayIntersection

The closest points of the rays p1 + k1 v1 and p2 + k2 v2 (reference paper, eqs. 7-12), reporting
failure in .status rather than raising (see intersect_rays for the raising form). Directions need
not be unit. Rays closer than min_angle (radians) to parallel give RayStatus.parallel.)doc");

  m.def("intersect_rays", &intersect_rays_py, py::arg("p1"), py::arg("v1"), py::arg("p2"),
        py::arg("v2"), py::arg("min_angle") = 1e-4,
        R"doc(intersect_rays(p1, v1, p2, v2, min_angle=1e-4) -> (point, gap)

A feature's position from two rays p1 + k1 v1 and p2 + k2 v2 (NED; reference paper, eqs. 7-12):
the midpoint of their closest points (float64 (3,)) and the distance between them (metres).

Raises ValueError (sightline.Error) when p1 and p2 coincide (no baseline), when the rays are closer
than min_angle (radians) to parallel, when the closest points lie behind an origin, for a
zero-length or non-finite vector, and for arguments that are not 3 numbers.)doc");

  m.def(
      "triangulate", &triangulate_py, py::arg("origins"), py::arg("directions"),
      py::arg("sigma_angle") = 1e-3, py::arg("min_angle") = 1e-4,
      R"doc(triangulate(origins, directions, sigma_angle=1e-3, min_angle=1e-4) -> (point, covariance)

The least-squares point closest to N >= 2 rays (origins and directions (N, 3), NED; directions need
not be unit), weighted by the angular noise sigma_angle (radians; pixel sigma / focal length) at
each ray's range, and its 3x3 covariance (sum_i w_i (I - v_i v_i^T))^-1, w_i = 1 / (range_i
sigma_angle)^2.

Raises ValueError (sightline.Error) naming the failure's RayStatus ("parallel": fewer than two rays
or no parallax; "no_baseline": every origin the same; "behind_camera"; "non_finite") and for
malformed arrays.)doc");
}

}  // namespace

void bind_geometry(py::module_& m) {
  bind_camera(m);
  bind_pose(m);
  bind_gimbal(m);
  bind_frames_and_rays(m);
  bind_intersection_functions(m);
}

}  // namespace sightline::python
