// sightline.VehicleModel, VehicleState, VehicleCommand, Waypoint, WaypointFollower,
// OrbitController and AvoidanceManager (guidance.hpp; paper, IV; docs/architecture.md "Guidance").
//
// Plain value classes whose fields validate themselves (core); waypoints are Waypoint objects or
// (north, east, altitude) triples. Everything here is cheap, so the GIL is kept.
#include <cmath>
#include <numbers>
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
#include "sightline/guidance.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

using convert::number;
using convert::require_positive;

// Vehicle state and command.

VehicleState make_state(double north, double east, double altitude, double course, double airspeed,
                        std::optional<double> heading, std::optional<double> ground_speed,
                        double roll, double pitch, double course_rate, double climb_rate) {
  VehicleState s;
  s.north = north;
  s.east = east;
  s.altitude = altitude;
  s.course = course;
  s.airspeed = airspeed;
  // Without a model's word, still air and level flight: heading = course, ground speed = airspeed.
  s.heading = heading.value_or(course);
  s.ground_speed = ground_speed.value_or(airspeed);
  s.roll = roll;
  s.pitch = pitch;
  s.course_rate = course_rate;
  s.climb_rate = climb_rate;
  s.validate();
  return s;
}

std::string state_repr(const VehicleState& s) {
  return "VehicleState(north=" + number(s.north) + ", east=" + number(s.east) +
         ", altitude=" + number(s.altitude) + ", course=" + number(s.course) +
         ", airspeed=" + number(s.airspeed) + ", heading=" + number(s.heading) +
         ", ground_speed=" + number(s.ground_speed) + ", roll=" + number(s.roll) +
         ", pitch=" + number(s.pitch) + ")";
}

VehicleCommand make_command(double course, double altitude, double airspeed) {
  const VehicleCommand c{course, altitude, airspeed};
  c.validate();
  return c;
}

std::string command_repr(const VehicleCommand& c) {
  return "VehicleCommand(course=" + number(c.course) + ", altitude=" + number(c.altitude) +
         ", airspeed=" + number(c.airspeed) + ")";
}

// Waypoints.

Waypoint make_waypoint(double north, double east, double altitude) {
  const Waypoint w{north, east, altitude};
  w.validate();
  return w;
}

std::string waypoint_repr(const Waypoint& w) {
  return "Waypoint(north=" + number(w.north) + ", east=" + number(w.east) +
         ", altitude=" + number(w.altitude) + ")";
}

// Waypoint objects or (north, east, altitude) triples, as a sequence or an (N, 3) array.
std::vector<Waypoint> waypoints_of(const py::object& obj, const std::string& who) {
  const std::string name = who + ": waypoints";
  std::vector<Waypoint> out;
  if (py::isinstance<py::array>(obj)) {
    for (const auto& r : convert::rows_of<3>(obj, name)) out.push_back({r.x(), r.y(), r.z()});
    return out;
  }
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj) ||
      py::isinstance<py::bytes>(obj)) {
    throw py::type_error(name +
                         " must be a sequence of Waypoint or (north, east, altitude) "
                         "triples, got " +
                         convert::type_name(obj));
  }
  const auto seq = obj.cast<py::sequence>();
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const py::object item = seq[i];
    if (py::isinstance<Waypoint>(item)) {
      out.push_back(item.cast<Waypoint>());
    } else {
      const Eigen::Vector3d v = convert::vector3_of(item, name + "[" + std::to_string(i) + "]");
      out.push_back({v.x(), v.y(), v.z()});
    }
  }
  return out;
}

PathParams path_params(double chi_inf, double k_path) {
  PathParams p;
  p.chi_inf = chi_inf;
  p.k_path = k_path;
  return p;
}

// The vehicle model.

VehicleModel make_model(double alpha_course, double alpha_altitude, double alpha_airspeed,
                        double max_bank, double max_climb_rate, double min_airspeed,
                        double max_airspeed, const py::object& wind) {
  VehicleParams p;
  p.alpha_course = alpha_course;
  p.alpha_altitude = alpha_altitude;
  p.alpha_airspeed = alpha_airspeed;
  p.limits.max_bank = max_bank;
  p.limits.max_climb_rate = max_climb_rate;
  p.limits.min_airspeed = min_airspeed;
  p.limits.max_airspeed = max_airspeed;
  p.wind = convert::vector2_of(wind, "VehicleModel: wind");
  return VehicleModel(p);
}

std::string model_repr(const VehicleModel& m) {
  const VehicleParams& p = m.params();
  return "VehicleModel(alpha_course=" + number(p.alpha_course) +
         ", alpha_altitude=" + number(p.alpha_altitude) +
         ", alpha_airspeed=" + number(p.alpha_airspeed) +
         ", max_bank=" + number(p.limits.max_bank) +
         ", max_climb_rate=" + number(p.limits.max_climb_rate) +
         ", min_airspeed=" + number(p.limits.min_airspeed) +
         ", max_airspeed=" + number(p.limits.max_airspeed) +
         ", wind=" + convert::vector_text<2>(p.wind) + ")";
}

void check_direction(int direction, const std::string& who) {
  if (direction != 1 && direction != -1) {
    throw Error(who + ": direction must be +1 (clockwise) or -1 (counter-clockwise), got " +
                std::to_string(direction));
  }
}

// The avoidance manager.

AvoidanceManager make_manager(const py::object& waypoints, const std::optional<VehicleModel>& model,
                              double safety_margin, double association_distance, double k,
                              double kappa, double epsilon, double chi_inf, double k_path) {
  AvoidanceParams p;
  p.safety_margin = safety_margin;
  p.association_distance = association_distance;
  p.orbit.k = k;
  p.orbit.kappa = kappa;
  p.orbit.epsilon = epsilon;
  p.path = path_params(chi_inf, k_path);
  const std::vector<Waypoint> path = waypoints_of(waypoints, "AvoidanceManager");
  return convert::calling("AvoidanceManager", [&] {
    return AvoidanceManager(path, model.value_or(VehicleModel{}), p);
  });
}

std::string status_repr(const AvoidanceStatus& s) {
  if (!s.avoiding) return "AvoidanceStatus(avoiding=False)";
  return std::string("AvoidanceStatus(avoiding=True, direction=") + std::to_string(s.direction) +
         ", orbit_radius=" + number(s.orbit_radius) +
         ", radius_raised=" + (s.radius_raised ? "True" : "False") +
         ", cannot_avoid=" + (s.cannot_avoid ? "True" : "False") + ")";
}

}  // namespace

namespace {

void bind_guidance_functions(py::module_& m) {
  m.attr("GRAVITY") = kGravity;

  m.def("wrap_angle", py::vectorize([](double a) { return wrap_angle(a); }), py::arg("angle"),
        "wrap_angle(angle) -> float | numpy.ndarray\n\nThe angle (radians) wrapped into (-pi, "
        "pi]; element-wise for arrays.");

  m.def(
      "min_turn_radius",
      [](double airspeed, double max_bank) {
        require_positive(airspeed, "min_turn_radius: airspeed");
        if (!(max_bank > 0 && max_bank < std::numbers::pi / 2)) {
          throw Error("min_turn_radius: max_bank must be in (0, pi/2) radians, got " +
                      number(max_bank));
        }
        return airspeed * airspeed / (kGravity * std::tan(max_bank));
      },
      py::arg("airspeed"), py::arg("max_bank") = VehicleLimits{}.max_bank,
      "min_turn_radius(airspeed, max_bank=radians(30)) -> float\n\nThe tightest coordinated "
      "turn radius V^2 / (g tan max_bank), metres (g = sightline.GRAVITY).");
}

void bind_vehicle_state(py::module_& m) {
  py::class_<VehicleState> state(m, "VehicleState", R"doc(The state of the kinematic vehicle model.

VehicleState(north=0, east=0, altitude=0, course=0, airspeed=13, *, heading=None,
             ground_speed=None, roll=0, pitch=0, course_rate=0, climb_rate=0)

north, east, altitude  metres (altitude up positive: NED down = -altitude)
course                 chi, radians from north, clockwise positive
airspeed               Va, m/s, positive
heading, ground_speed, roll, pitch, course_rate, climb_rate
                       derived by VehicleModel.step() / derive(); given None, heading = course and
                       ground_speed = airspeed (still air)

Every field can be assigned; NaN or infinite values (and a non-positive airspeed) raise
ValueError.)doc");
  state.def(py::init(&make_state), py::arg("north") = 0.0, py::arg("east") = 0.0,
            py::arg("altitude") = 0.0, py::arg("course") = 0.0, py::arg("airspeed") = 13.0,
            py::kw_only(), py::arg("heading") = py::none(), py::arg("ground_speed") = py::none(),
            py::arg("roll") = 0.0, py::arg("pitch") = 0.0, py::arg("course_rate") = 0.0,
            py::arg("climb_rate") = 0.0, "A state; see the class docstring.");
  convert::def_number(state, "north", &VehicleState::north, "North, metres.");
  convert::def_number(state, "east", &VehicleState::east, "East, metres.");
  convert::def_number(state, "altitude", &VehicleState::altitude, "Altitude, metres, up positive.");
  convert::def_number(state, "course", &VehicleState::course,
                      "Course chi, radians from north, clockwise positive.");
  convert::def_number(state, "airspeed", &VehicleState::airspeed, "Airspeed Va, m/s (positive).");
  convert::def_number(state, "heading", &VehicleState::heading,
                      "Heading psi (derived: course plus the wind's crab angle), radians.");
  convert::def_number(state, "ground_speed", &VehicleState::ground_speed,
                      "Ground speed (derived), m/s.");
  convert::def_number(state, "roll", &VehicleState::roll,
                      "Roll (derived from the turn rate), radians.");
  convert::def_number(state, "pitch", &VehicleState::pitch,
                      "Pitch (derived from the climb rate), radians.");
  convert::def_number(state, "course_rate", &VehicleState::course_rate,
                      "Course rate (derived), rad/s.");
  convert::def_number(state, "climb_rate", &VehicleState::climb_rate,
                      "Climb rate (derived), m/s, up positive.");
  state
      .def_property_readonly(
          "position",
          [](const VehicleState& s) { return convert::vector_array<3>(s.position(), false); },
          "(north, east, down) in metres, a read-only float64 array (down = -altitude; set "
          "north, east and altitude to move the state).")
      .def("pose", &VehicleState::pose,
           "pose() -> Pose\n\nThe pose of the body for the camera: position, yaw = heading, "
           "pitch, roll.")
      .def("__repr__", &state_repr, "VehicleState(north=..., east=..., altitude=..., ...).");
}

void bind_vehicle_command(py::module_& m) {
  py::class_<VehicleCommand> command(m, "VehicleCommand", R"doc(What the autopilot is told to fly.

VehicleCommand(course=0, altitude=0, airspeed=13)

course radians from north (clockwise positive), altitude metres (up positive), airspeed m/s.)doc");
  command.def(py::init(&make_command), py::arg("course") = 0.0, py::arg("altitude") = 0.0,
              py::arg("airspeed") = 13.0,
              "A command; ValueError for NaN values or a non-positive airspeed.");
  convert::def_number(command, "course", &VehicleCommand::course, "Commanded course, radians.");
  convert::def_number(command, "altitude", &VehicleCommand::altitude,
                      "Commanded altitude, metres, up positive.");
  convert::def_number(command, "airspeed", &VehicleCommand::airspeed, "Commanded airspeed, m/s.");
  command.def("__repr__", &command_repr, "VehicleCommand(course=..., altitude=..., airspeed=...).");
}

void bind_vehicle_model(py::module_& m) {
  const VehicleParams defaults;
  py::class_<VehicleModel>(m, "VehicleModel",
                           R"doc(Beard & McLain's kinematic fixed-wing model (ch. 9).

VehicleModel(*, alpha_course=1.5, alpha_altitude=0.8, alpha_airspeed=1.0, max_bank=radians(30),
             max_climb_rate=3.0, min_airspeed=8.0, max_airspeed=25.0, wind=(0, 0))

chi' = alpha_course (chi_c - chi), limited to the coordinated-turn rate g tan(max_bank) / V_g;
h' = alpha_altitude (h_c - h), limited to max_climb_rate; Va' = alpha_airspeed (Va_c - Va), the
command clamped to [min_airspeed, max_airspeed]. Heading and ground speed follow from the wind
(north, east, m/s) triangle; roll from the turn, pitch from the climb.)doc")
      .def(py::init(&make_model), py::kw_only(), py::arg("alpha_course") = defaults.alpha_course,
           py::arg("alpha_altitude") = defaults.alpha_altitude,
           py::arg("alpha_airspeed") = defaults.alpha_airspeed,
           py::arg("max_bank") = defaults.limits.max_bank,
           py::arg("max_climb_rate") = defaults.limits.max_climb_rate,
           py::arg("min_airspeed") = defaults.limits.min_airspeed,
           py::arg("max_airspeed") = defaults.limits.max_airspeed,
           py::arg("wind") = py::make_tuple(0.0, 0.0),
           "ValueError for non-positive bandwidths, max_bank outside (0, pi/2), bad airspeed "
           "limits, or wind not below min_airspeed.")
      .def("step", &VehicleModel::step, py::arg("state"), py::arg("command"), py::arg("dt"),
           R"doc(step(state, command, dt) -> VehicleState

The state dt seconds later (dt > 0) with the command held: fixed-step RK4 in sub-steps of at most
0.05 s, then the derived quantities. ValueError for a NaN state or command, a non-positive airspeed
or dt.)doc")
      .def("derive", &VehicleModel::derive, py::arg("state"), py::arg("command"),
           "derive(state, command) -> VehicleState\n\nThe state with its derived quantities "
           "(heading, ground speed, roll, pitch, rates) computed for the command.")
      .def(
          "min_turn_radius",
          [](const VehicleModel& model, double airspeed) {
            require_positive(airspeed, "VehicleModel.min_turn_radius: airspeed");
            return model.min_turn_radius(airspeed);
          },
          py::arg("airspeed"),
          "min_turn_radius(airspeed) -> float\n\nThe tightest turn radius at full bank, V^2 / (g "
          "tan max_bank), metres.")
      .def_property_readonly(
          "alpha_course", [](const VehicleModel& v) { return v.params().alpha_course; },
          "Course bandwidth, 1/s.")
      .def_property_readonly(
          "alpha_altitude", [](const VehicleModel& v) { return v.params().alpha_altitude; },
          "Altitude bandwidth, 1/s.")
      .def_property_readonly(
          "alpha_airspeed", [](const VehicleModel& v) { return v.params().alpha_airspeed; },
          "Airspeed bandwidth, 1/s.")
      .def_property_readonly(
          "max_bank", [](const VehicleModel& v) { return v.params().limits.max_bank; },
          "Bank limit, radians.")
      .def_property_readonly(
          "max_climb_rate", [](const VehicleModel& v) { return v.params().limits.max_climb_rate; },
          "Climb-rate limit, m/s.")
      .def_property_readonly(
          "min_airspeed", [](const VehicleModel& v) { return v.params().limits.min_airspeed; },
          "Lowest commanded airspeed, m/s.")
      .def_property_readonly(
          "max_airspeed", [](const VehicleModel& v) { return v.params().limits.max_airspeed; },
          "Highest commanded airspeed, m/s.")
      .def_property_readonly(
          "wind",
          [](const VehicleModel& v) { return convert::vector_array<2>(v.params().wind, false); },
          "Wind (north, east), m/s, a read-only float64 array.")
      .def("__repr__", &model_repr, "VehicleModel(alpha_course=..., ..., wind=(n, e)).");
}

void bind_waypoint(py::module_& m) {
  py::class_<Waypoint> waypoint(m, "Waypoint", R"doc(A point of the planned path.

Waypoint(north, east, altitude)

metres; altitude up positive. Where waypoints are expected, (north, east, altitude) triples work
too.)doc");
  waypoint.def(py::init(&make_waypoint), py::arg("north"), py::arg("east"), py::arg("altitude"),
               "ValueError for NaN or infinite values.");
  convert::def_number(waypoint, "north", &Waypoint::north, "North, metres.");
  convert::def_number(waypoint, "east", &Waypoint::east, "East, metres.");
  convert::def_number(waypoint, "altitude", &Waypoint::altitude, "Altitude, metres, up positive.");
  waypoint
      .def_property_readonly(
          "position",
          [](const Waypoint& w) { return convert::vector_array<3>(w.position(), false); },
          "(north, east, down) in metres, a read-only float64 array (down = -altitude).")
      .def("__repr__", &waypoint_repr, "Waypoint(north=..., east=..., altitude=...).");
}

void bind_waypoint_follower(py::module_& m) {
  const PathParams path_defaults;
  py::class_<WaypointFollower>(m, "WaypointFollower",
                               R"doc(Straight-line path following (Beard & McLain ch. 10).

WaypointFollower(waypoints, *, chi_inf=1.0472, k_path=0.02)

waypoints  at least two Waypoint or (north, east, altitude) triples, consecutive ones apart
chi_inf    approach angle far from the path, radians in (0, pi/2]
k_path     1/m, > 0

The commanded course is chi_q - chi_inf (2 / pi) atan(k_path e_py), with e_py the cross-track
error; the leg advances when the vehicle crosses the half plane through its target waypoint.)doc")
      .def(py::init([](const py::object& waypoints, double chi_inf, double k_path) {
             return WaypointFollower(waypoints_of(waypoints, "WaypointFollower"),
                                     path_params(chi_inf, k_path));
           }),
           py::arg("waypoints"), py::kw_only(), py::arg("chi_inf") = path_defaults.chi_inf,
           py::arg("k_path") = path_defaults.k_path,
           "ValueError for fewer than two waypoints, coinciding or NaN ones, or bad gains.")
      .def(
          "command",
          [](WaypointFollower& f, const VehicleState& s, double airspeed) {
            require_positive(airspeed, "WaypointFollower.command: airspeed");
            return f.command(s, airspeed);
          },
          py::arg("state"), py::arg("airspeed"),
          "command(state, airspeed) -> VehicleCommand\n\nThe course, altitude (the target "
          "waypoint's) and airspeed to fly; advances to the next leg first when the vehicle has "
          "crossed the half plane through the target.")
      .def(
          "restart_from",
          [](WaypointFollower& f, const py::object& ne) {
            f.restart_from(convert::vector2_of(ne, "WaypointFollower.restart_from: north_east"));
          },
          py::arg("north_east"),
          "restart_from(north_east) -> None\n\nRestarts the current leg from (north, east), e.g. "
          "after an avoidance manoeuvre.")
      .def_property_readonly("finished", &WaypointFollower::finished,
                             "Whether the vehicle has passed the final waypoint.")
      .def_property_readonly("target_index", &WaypointFollower::target_index,
                             "The index of the waypoint flown to (1 at the start).")
      .def_property_readonly(
          "target", [](const WaypointFollower& f) { return f.target(); },
          "The Waypoint flown to (a copy).")
      .def_property_readonly(
          "leg_start",
          [](const WaypointFollower& f) { return convert::vector_array<2>(f.leg_start(), false); },
          "(north, east) where the current leg starts, a read-only float64 array.")
      .def_property_readonly(
          "waypoints", [](const WaypointFollower& f) { return f.waypoints(); },
          "The waypoints (copies).")
      .def(
          "__repr__",
          [](const WaypointFollower& f) {
            return "WaypointFollower(" + std::to_string(f.waypoints().size()) +
                   " waypoints, target_index=" + std::to_string(f.target_index()) +
                   ", finished=" + (f.finished() ? "True" : "False") + ")";
          },
          "WaypointFollower(N waypoints, target_index=..., finished=...).");
}

void bind_orbit_controller(py::module_& m) {
  const OrbitParams orbit_defaults;
  py::class_<OrbitController>(
      m, "OrbitController",
      R"doc(The sliding-mode orbit law (reference paper, eqs. 13-14, re-derived).

OrbitController(*, k=0.05, kappa=0.6, epsilon=0.1, alpha=1.5)

k        1/m: convergence of the vector field chi_d = gamma + c (pi/2 + atan(k (delta - r)))
kappa    rad/s: reaction to course error
epsilon  radians: width of the sliding band
alpha    1/s: the vehicle's course bandwidth (VehicleModel.alpha_course)

direction +1 flies the circle clockwise seen from above (north up, east right), -1
counter-clockwise.)doc")
      .def(py::init([](double k, double kappa, double epsilon, double alpha) {
             OrbitParams p;
             p.k = k;
             p.kappa = kappa;
             p.epsilon = epsilon;
             p.alpha = alpha;
             return OrbitController(p);
           }),
           py::kw_only(), py::arg("k") = orbit_defaults.k, py::arg("kappa") = orbit_defaults.kappa,
           py::arg("epsilon") = orbit_defaults.epsilon, py::arg("alpha") = orbit_defaults.alpha,
           "ValueError for gains that are not positive and finite.")
      .def(
          "command",
          [](const OrbitController& o, const VehicleState& s, const py::object& centre,
             double radius, int direction) {
            check_direction(direction, "OrbitController.command");
            return o.command(s, convert::vector2_of(centre, "OrbitController.command: centre"),
                             radius, direction);
          },
          py::arg("state"), py::arg("centre"), py::arg("radius"), py::arg("direction"),
          R"doc(command(state, centre, radius, direction) -> float

The commanded course (radians) that makes the course error reach the sliding band in finite time
and the vehicle converge to the circle around centre (north, east) of radius metres (> 0), in
direction +1 (clockwise) or -1. Uses the state's position, course and ground speed.)doc")
      .def(
          "desired_course",
          [](const OrbitController& o, const py::object& position, const py::object& centre,
             double radius, int direction) {
            check_direction(direction, "OrbitController.desired_course");
            require_positive(radius, "OrbitController.desired_course: radius");
            return o.desired_course(
                convert::vector2_of(position, "OrbitController.desired_course: position"),
                convert::vector2_of(centre, "OrbitController.desired_course: centre"), radius,
                direction);
          },
          py::arg("position"), py::arg("centre"), py::arg("radius"), py::arg("direction"),
          "desired_course(position, centre, radius, direction) -> float\n\nThe vector field's "
          "course (radians) at position (north, east): toward the centre far away, tangent on the "
          "circle, outward inside it.")
      .def_property_readonly(
          "k", [](const OrbitController& o) { return o.params().k; }, "Field convergence, 1/m.")
      .def_property_readonly(
          "kappa", [](const OrbitController& o) { return o.params().kappa; },
          "Course-error reaction, rad/s.")
      .def_property_readonly(
          "epsilon", [](const OrbitController& o) { return o.params().epsilon; },
          "Sliding band, radians.")
      .def_property_readonly(
          "alpha", [](const OrbitController& o) { return o.params().alpha; },
          "Course bandwidth, 1/s.")
      .def(
          "__repr__",
          [](const OrbitController& o) {
            const OrbitParams& p = o.params();
            return "OrbitController(k=" + number(p.k) + ", kappa=" + number(p.kappa) +
                   ", epsilon=" + number(p.epsilon) + ", alpha=" + number(p.alpha) + ")";
          },
          "OrbitController(k=..., kappa=..., epsilon=..., alpha=...).");
}

void bind_avoidance_status(py::module_& m) {
  py::class_<AvoidanceStatus>(m, "AvoidanceStatus",
                              R"doc(What the AvoidanceManager is doing and why (a snapshot).

avoiding       whether it is flying around an obstacle
obstacle       the Cylinder avoided (updated frame by frame), or None
direction      +1 clockwise, -1 counter-clockwise, 0 when not avoiding
orbit_radius   the cylinder's radius plus the margin, raised to the minimum turn radius
radius_raised  whether that orbit was tighter than the vehicle can fly
cannot_avoid   the crossing is too close to turn away in time, or the vehicle is inside
direction_changes  times this avoidance's direction changed: the grown model's centre moved over
               the path, or the orbit would have entered another obstacle
episode        the avoidances begun so far (a new one when the orbit hands over to another
               obstacle in its way)
message        a human-readable account of the above)doc")
      .def_readonly("avoiding", &AvoidanceStatus::avoiding, "Whether an obstacle is being avoided.")
      .def_readonly("obstacle", &AvoidanceStatus::obstacle, "The Cylinder avoided, or None.")
      .def_readonly("direction", &AvoidanceStatus::direction,
                    "+1 clockwise, -1 counter-clockwise, 0 when not avoiding.")
      .def_readonly("orbit_radius", &AvoidanceStatus::orbit_radius, "The orbit radius, metres.")
      .def_readonly("radius_raised", &AvoidanceStatus::radius_raised,
                    "Whether the orbit was raised to the minimum turn radius.")
      .def_readonly("cannot_avoid", &AvoidanceStatus::cannot_avoid,
                    "Whether the vehicle may hit the obstacle.")
      .def_readonly("direction_changes", &AvoidanceStatus::direction_changes,
                    "Times this avoidance's direction changed.")
      .def_readonly("episode", &AvoidanceStatus::episode, "The avoidances begun so far.")
      .def_readonly("message", &AvoidanceStatus::message, "A human-readable account.")
      .def("__repr__", &status_repr, "AvoidanceStatus(avoiding=..., direction=..., ...).");
}

void bind_avoidance_manager(py::module_& m) {
  const AvoidanceParams avoidance_defaults;
  py::class_<AvoidanceManager>(
      m, "AvoidanceManager",
      R"doc(Waypoint following with avoidance of the cylinders that cross the path.

AvoidanceManager(waypoints, model=None, *, safety_margin=15.0, association_distance=30.0,
                 k=0.05, kappa=0.6, epsilon=0.1, chi_inf=1.0472, k_path=0.02)

waypoints             as for WaypointFollower
model                 the VehicleModel flown (None: the default); its minimum turn radius bounds
                      the orbit and its alpha_course is the orbit law's alpha
safety_margin         metres added to each cylinder's radius, >= 0
association_distance  metres: an updated cylinder this close to the avoided one is the same obstacle
k, kappa, epsilon     the orbit law's gains (OrbitController)
chi_inf, k_path       the path follower's gains (WaypointFollower)

Each update() checks the cylinders against the path from the vehicle to its next waypoint; the
crossing nearest the vehicle is flown around by the orbit law (clockwise when the obstacle lies on
the right of the path or on it; the other way when the grown model's centre moves over the path, or
when the orbit would enter another obstacle and the other way is clear, else that obstacle is
avoided instead) until the path to the waypoint is clear, then waypoint following resumes toward
that waypoint.)doc")
      .def(py::init(&make_manager), py::arg("waypoints"), py::arg("model") = py::none(),
           py::kw_only(), py::arg("safety_margin") = avoidance_defaults.safety_margin,
           py::arg("association_distance") = avoidance_defaults.association_distance,
           py::arg("k") = avoidance_defaults.orbit.k,
           py::arg("kappa") = avoidance_defaults.orbit.kappa,
           py::arg("epsilon") = avoidance_defaults.orbit.epsilon,
           py::arg("chi_inf") = avoidance_defaults.path.chi_inf,
           py::arg("k_path") = avoidance_defaults.path.k_path,
           "ValueError for bad waypoints (as WaypointFollower), a negative margin or bad gains.")
      .def(
          "update",
          [](AvoidanceManager& a, const VehicleState& s, const py::object& cylinders,
             double airspeed) {
            require_positive(airspeed, "AvoidanceManager.update: airspeed");
            return a.update(s,
                            convert::cylinders_of(cylinders, "AvoidanceManager.update: cylinders"),
                            airspeed);
          },
          py::arg("state"), py::arg("cylinders"), py::arg("airspeed"),
          R"doc(update(state, cylinders, airspeed) -> VehicleCommand

One guidance cycle: the command for the state given the known obstacles (a sequence of Cylinder,
e.g. from bounding_cylinders()) and the airspeed to fly (m/s, positive). See .status for what it
decided.)doc")
      .def_property_readonly(
          "status", [](const AvoidanceManager& a) { return a.status(); },
          "The AvoidanceStatus after the last update (a copy).")
      .def_property_readonly("finished", &AvoidanceManager::finished,
                             "Whether the vehicle has passed the final waypoint.")
      .def_property_readonly(
          "target_index", [](const AvoidanceManager& a) { return a.follower().target_index(); },
          "The index of the waypoint flown to.")
      .def_property_readonly(
          "target", [](const AvoidanceManager& a) { return a.follower().target(); },
          "The Waypoint flown to (a copy).")
      .def(
          "__repr__",
          [](const AvoidanceManager& a) {
            return "AvoidanceManager(target_index=" + std::to_string(a.follower().target_index()) +
                   ", finished=" + (a.finished() ? "True" : "False") + ", " +
                   status_repr(a.status()) + ")";
          },
          "AvoidanceManager(target_index=..., finished=..., AvoidanceStatus(...)).");
}

}  // namespace

void bind_guidance(py::module_& m) {
  bind_guidance_functions(m);
  bind_vehicle_state(m);
  bind_vehicle_command(m);
  bind_vehicle_model(m);
  bind_waypoint(m);
  bind_waypoint_follower(m);
  bind_orbit_controller(m);
  bind_avoidance_status(m);
  bind_avoidance_manager(m);
}

}  // namespace sightline::python
