// Recorded flights (sightline/sim/replay.hpp) behind sightline.replay, and the simulator's recorder
// behind sightline.simulate(record_dir=...) (sightline/simulate.py, sightline/replay.py).
//
// The result is the run's tables as dicts of 1-D numpy arrays, one per CSV column, with the CSV's
// names and units, so a table reads the same from Python as from the files. The GIL is released
// while frames are processed and taken back about every half second, when Ctrl-C is noticed.
#include <array>
#include <chrono>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sightline/sim/flight.hpp"
#include "sightline/sim/replay.hpp"
#include "sightline/sim/scenario.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

// Thrown through the run to stop it when Ctrl-C was pressed; the Python error waits in `error`.
struct Interrupted {};

class SignalCheck {
 public:
  void operator()(const sim::FlightProgress&) {
    const Clock::time_point now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      error_ = std::make_exception_ptr(py::error_already_set());
      throw Interrupted{};
    }
  }
  [[noreturn]] void rethrow() const { std::rethrow_exception(error_); }

 private:
  Clock::time_point last_ = Clock::now();
  std::exception_ptr error_;
};

template <class T, class F>
py::array column(const std::vector<T>& rows, F&& value) {
  using V = decltype(value(rows.front()));
  py::array_t<V> out(static_cast<py::ssize_t>(rows.size()));
  auto a = out.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < rows.size(); ++i) a(static_cast<py::ssize_t>(i)) = value(rows[i]);
  return out;
}

py::dict tables(const sim::ReplayResult& r) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  py::dict features;
  const auto& f = r.features;
  features["id"] = column(f, [](const auto& x) { return x.id; });
  features["north"] = column(f, [](const auto& x) { return x.point.x(); });
  features["east"] = column(f, [](const auto& x) { return x.point.y(); });
  features["down"] = column(f, [](const auto& x) { return x.point.z(); });
  features["range"] = column(f, [](const auto& x) { return x.range; });
  features["track_length"] = column(f, [](const auto& x) { return x.track_length; });
  features["observations"] = column(f, [](const auto& x) { return x.observations; });
  features["frame"] = column(f, [](const auto& x) { return x.frame; });

  py::dict cylinders;
  const auto& c = r.cylinders;
  cylinders["frame"] = column(c, [](const auto& x) { return x.frame; });
  cylinders["time"] = column(c, [](const auto& x) { return x.time; });
  cylinders["label"] = column(c, [](const auto& x) { return x.cylinder.label; });
  cylinders["count"] = column(c, [](const auto& x) { return x.cylinder.count; });
  cylinders["center_n"] = column(c, [](const auto& x) { return x.cylinder.centre.x(); });
  cylinders["center_e"] = column(c, [](const auto& x) { return x.cylinder.centre.y(); });
  cylinders["radius"] = column(c, [](const auto& x) { return x.cylinder.radius; });
  cylinders["top"] = column(c, [](const auto& x) { return -x.cylinder.top; });
  cylinders["bottom"] =
      column(c, [nan](const auto& x) { return x.cylinder.floor ? -*x.cylinder.floor : nan; });
  cylinders["avoided"] = column(c, [](const auto& x) { return x.avoided; });

  py::dict decisions;
  const auto& d = r.decisions;
  decisions["frame"] = column(d, [](const auto& x) { return x.frame; });
  decisions["time"] = column(d, [](const auto& x) { return x.time; });
  decisions["avoiding"] = column(d, [](const auto& x) { return x.avoiding; });
  decisions["command_course"] = column(d, [](const auto& x) { return x.course * kDeg; });
  decisions["command_altitude"] = column(d, [](const auto& x) { return x.altitude; });
  decisions["command_airspeed"] = column(d, [](const auto& x) { return x.airspeed; });
  decisions["target_waypoint"] = column(d, [](const auto& x) { return x.target_waypoint; });
  decisions["obstacle_label"] =
      column(d, [](const auto& x) { return x.obstacle ? x.obstacle->label : -1; });
  decisions["obstacle_n"] =
      column(d, [nan](const auto& x) { return x.obstacle ? x.obstacle->centre.x() : nan; });
  decisions["obstacle_e"] =
      column(d, [nan](const auto& x) { return x.obstacle ? x.obstacle->centre.y() : nan; });
  decisions["obstacle_radius"] =
      column(d, [nan](const auto& x) { return x.obstacle ? x.obstacle->radius : nan; });
  decisions["direction"] = column(d, [](const auto& x) { return x.direction; });
  decisions["orbit_radius"] =
      column(d, [nan](const auto& x) { return x.avoiding ? x.orbit_radius : nan; });
  decisions["cannot_avoid"] = column(d, [](const auto& x) { return x.cannot_avoid; });

  py::dict trajectory;
  const auto& t = r.trajectory;
  trajectory["frame"] = column(t, [&t](const auto& x) { return static_cast<int>(&x - t.data()); });
  trajectory["time"] = column(t, [](const auto& x) { return x.time; });
  trajectory["video_time"] = column(t, [](const auto& x) { return x.video_time; });
  trajectory["north"] = column(t, [](const auto& x) { return x.pose.position.x(); });
  trajectory["east"] = column(t, [](const auto& x) { return x.pose.position.y(); });
  trajectory["altitude"] = column(t, [](const auto& x) { return -x.pose.position.z(); });
  trajectory["yaw"] = column(t, [](const auto& x) { return x.pose.yaw * kDeg; });
  trajectory["pitch"] = column(t, [](const auto& x) { return x.pose.pitch * kDeg; });
  trajectory["roll"] = column(t, [](const auto& x) { return x.pose.roll * kDeg; });

  py::dict out;
  out["features"] = features;
  out["cylinders"] = cylinders;
  out["decisions"] = decisions;
  out["trajectory"] = trajectory;
  out["summary_json"] = r.json;
  return out;
}

py::dict replay(const std::string& video, const std::string& telemetry,
                const std::string& calibration, const std::string& mount,
                const std::string& terrain, const std::string& waypoints,
                const std::string& settings, const std::vector<std::string>& overrides,
                std::optional<double> fps, double time_offset,
                std::optional<std::array<double, 3>> origin,
                const std::optional<std::string>& out_dir, const std::string& backend, int threads,
                bool video_out) {
  if (threads < 0) throw Error("replay: threads must be >= 0, got " + std::to_string(threads));
  sim::ReplayInputs in;
  in.video = video;
  in.telemetry = telemetry;
  in.calibration = calibration;
  in.mount = mount;
  in.terrain = terrain;
  in.waypoints = waypoints;
  in.settings = settings;
  in.overrides = overrides;
  in.fps = fps;
  in.time_offset = time_offset;
  in.origin = origin;
  sim::ReplayOptions options;
  options.backend = convert::backend_of(backend, "replay");
  options.threads = threads;
  if (out_dir) options.out_dir = *out_dir;
  options.video = video_out;
  SignalCheck check;
  options.progress = [&check](const sim::FlightProgress& p) { check(p); };
  sim::ReplayResult result;
  try {
    py::gil_scoped_release release;
    result = convert::calling("replay", [&] { return sim::replay(in, options); });
  } catch (const Interrupted&) {
    check.rethrow();
  }
  return tables(result);
}

std::string record(const std::string& yaml_text, const std::string& source,
                   const std::vector<std::string>& overrides, const std::string& base_dir,
                   const std::string& record_dir, const std::optional<std::string>& out_dir,
                   const std::string& backend, int threads, bool video) {
  if (threads < 0) throw Error("simulate: threads must be >= 0, got " + std::to_string(threads));
  const sim::Scenario scenario = sim::parse_scenario(yaml_text, source, overrides, base_dir);
  sim::FlightOptions options;
  options.backend = convert::backend_of(backend, "simulate");
  options.threads = threads;
  options.record_dir = record_dir;
  if (out_dir) options.out_dir = *out_dir;
  options.video = video;
  SignalCheck check;
  options.progress = [&check](const sim::FlightProgress& p) { check(p); };
  try {
    py::gil_scoped_release release;
    return sim::fly(scenario, options).json;
  } catch (const Interrupted&) {
    check.rethrow();
  }
}

}  // namespace

void bind_replay(py::module_& m) {
  m.def(
      "_replay", &replay, py::arg("video"), py::arg("telemetry"), py::arg("calibration"),
      py::arg("mount"), py::arg("terrain"), py::arg("waypoints"), py::arg("settings"),
      py::arg("overrides"), py::arg("fps"), py::arg("time_offset"), py::arg("origin"),
      py::arg("out_dir"), py::arg("backend"), py::arg("threads"), py::arg("video_out"),
      R"doc(_replay(video, telemetry, calibration, mount, terrain, waypoints, settings, overrides, fps, time_offset, origin, out_dir, backend, threads, video_out) -> dict

A recorded flight through the pipeline (empty strings: not given). Returns {"features", "cylinders",
"decisions", "trajectory": dicts of 1-D arrays named and in the units of the CSV columns,
"summary_json": str}. Use sightline.replay().)doc");
  m.def(
      "_record", &record, py::arg("yaml_text"), py::arg("source"), py::arg("overrides"),
      py::arg("base_dir"), py::arg("record_dir"), py::arg("out_dir"), py::arg("backend"),
      py::arg("threads"), py::arg("video"),
      R"doc(_record(yaml_text, source, overrides, base_dir, record_dir, out_dir, backend, threads, video) -> str

Flies the scenario and writes it as a recording into record_dir (video.mkv, telemetry.csv,
calibration.yaml, mount.yaml, waypoints.csv, settings.json); returns summary.json's text. Use
sightline.simulate(record_dir=...).)doc");
}

}  // namespace sightline::python
