// The per-frame pipeline (sightline/pipeline.hpp) and the FeatureLocalizer (localization.hpp), for
// Python code that holds its own frames and poses. sightline/pipeline.py wraps _Pipeline: its
// parameters come from a scenario (the C++ reader and its defaults, as for simulate), so no default
// is written twice. FeatureLocalizer's keyword defaults are read off LocalizationOptions{}.
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sightline/localization.hpp"
#include "sightline/pipeline.hpp"
#include "sightline/sim/scenario.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

using convert::Image;

// One frame's result, copied out of the pipeline (its views end with the next frame).
struct PipelineFrame {
  int frame = -1;
  double time = 0;
  std::vector<Track> tracks;
  std::vector<LostTrack> lost;
  std::vector<StartedTrack> started;
  std::vector<LocatedFeature> located;
  std::vector<int> rejected;
  LocalizationCounts counts;
  std::vector<MapPoint> points;
  std::vector<int> labels;
  std::vector<Cylinder> cylinders;
  std::optional<VehicleCommand> command;
  std::optional<AvoidanceStatus> avoidance;
  std::optional<int> avoided_label;
  StageTimes times;
};

PipelineFrame copy_of(const FrameResult& r) {
  PipelineFrame f;
  f.frame = r.frame;
  f.time = r.time;
  f.tracks.assign(r.tracks.begin(), r.tracks.end());
  f.lost.assign(r.lost.begin(), r.lost.end());
  f.started.assign(r.started.begin(), r.started.end());
  f.located.assign(r.map.located.begin(), r.map.located.end());
  f.rejected.assign(r.map.rejected.begin(), r.map.rejected.end());
  f.counts = r.map.counts;
  f.points.assign(r.map.points.begin(), r.map.points.end());
  f.labels.assign(r.map.labels.begin(), r.map.labels.end());
  f.cylinders.assign(r.map.cylinders.begin(), r.map.cylinders.end());
  f.command = r.command;
  if (r.avoidance) f.avoidance = *r.avoidance;
  f.avoided_label = r.avoided_label;
  f.times = r.times;
  return f;
}

py::dict counts_dict(const LocalizationCounts& c) {
  py::dict d;
  d["located"] = c.located;
  d["waiting"] = c.waiting;
  d["epipolar_rejected"] = c.epipolar_rejected;
  d["reprojection_rejected"] = c.reprojection_rejected;
  d["failed"] = c.failed;
  return d;
}

// The points of a map as an (N, 3) array and their ids.
py::array positions_array(const std::vector<MapPoint>& points) {
  std::vector<Eigen::Vector3d> rows;
  rows.reserve(points.size());
  for (const MapPoint& p : points) rows.push_back(p.position);
  return convert::rows_array(rows, false);
}

py::array ints_array(const std::vector<int>& values) {
  return convert::read_only(
      py::array_t<int>(static_cast<py::ssize_t>(values.size()), values.data()));
}

// The pipeline, its terrain and a lock: one Pipeline may be shared by Python threads. A terrain
// given from Python is held by reference (Terrain is move-only); the scenario's is owned.
class PyPipeline {
 public:
  PyPipeline(const PipelineConfig& config, std::optional<Terrain> owned, py::object given)
      : owned_(std::move(owned)),
        given_(std::move(given)),
        pipeline_(config, owned_             ? &*owned_
                          : given_.is_none() ? nullptr
                                             : &given_.cast<const Terrain&>()) {}

  PipelineFrame process(const py::object& frame, double time, const Pose& pose,
                        const std::optional<VehicleState>& state) {
    const std::string who = "Pipeline.process";
    const Image image = convert::image_of(frame, CV_8UC1, who, "frame");
    if (pipeline_.guided() && !state)
      throw Error(who +
                  ": state: the pipeline has waypoints, so every frame needs the vehicle's state");
    const VehicleState s = state.value_or(VehicleState{});
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    return copy_of(convert::calling(
        who, [&]() -> const FrameResult& { return pipeline_.process(image.mat, time, pose, s); }));
  }

  template <class F>
  auto locked(F&& f) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return f(pipeline_);
  }

 private:
  std::optional<Terrain> owned_;
  py::object given_;
  FramePipeline pipeline_;
  std::mutex mutex_;
};

std::unique_ptr<PyPipeline> make_pipeline(const std::string& yaml_text, const std::string& source,
                                          const std::vector<std::string>& overrides,
                                          const std::string& base_dir,
                                          const std::optional<Camera>& camera,
                                          const std::optional<Gimbal>& gimbal,
                                          const std::optional<std::vector<Waypoint>>& waypoints,
                                          const py::object& terrain, const std::string& backend) {
  const std::string who = "Pipeline";
  const sim::Scenario s = sim::parse_scenario(yaml_text, source, overrides, base_dir);
  PipelineConfig config;
  config.camera = camera.value_or(s.camera.camera);
  config.gimbal = gimbal.value_or(s.camera.gimbal);
  config.spec = s.pipeline;
  config.backend = convert::backend_of(backend, who);
  config.waypoints = waypoints.value_or(s.waypoints);
  config.vehicle = s.vehicle.model;
  config.airspeed = s.vehicle.airspeed;
  std::optional<Terrain> owned;
  if (terrain.is_none()) {
    owned = convert::calling(who, [&] { return sim::make_terrain(s); });
  } else if (!py::isinstance<Terrain>(terrain)) {
    throw py::type_error(who + ": terrain must be a sightline.Terrain or None, got " +
                         convert::type_name(terrain));
  }
  return convert::calling(
      who, [&] { return std::make_unique<PyPipeline>(config, std::move(owned), terrain); });
}

std::unique_ptr<FeatureLocalizer> make_localizer(const Camera& camera, const Gimbal& gimbal,
                                                 double min_parallax, int min_observations,
                                                 int max_rays, bool two_ray, double pixel_sigma,
                                                 double max_epipolar_error, double min_baseline,
                                                 double max_reprojection_error,
                                                 double max_relative_sigma, double min_range,
                                                 double max_range, double map_max_age) {
  LocalizationOptions o;
  o.min_parallax = min_parallax;
  o.min_observations = min_observations;
  o.max_rays = max_rays;
  o.two_ray = two_ray;
  o.pixel_sigma = pixel_sigma;
  o.max_epipolar_error = max_epipolar_error;
  o.min_baseline = min_baseline;
  o.max_reprojection_error = max_reprojection_error;
  o.max_relative_sigma = max_relative_sigma;
  o.min_range = min_range;
  o.max_range = max_range;
  o.map_max_age = map_max_age;
  return convert::calling("FeatureLocalizer",
                          [&] { return std::make_unique<FeatureLocalizer>(camera, gimbal, o); });
}

void bind_located_feature(py::module_& m) {
  py::class_<LocatedFeature>(m, "LocatedFeature",
                             R"doc(A track localised by a FeatureLocalizer in one frame.

id            the track's id (also its map point's)
point         (3,) NED metres
covariance    (3, 3) m^2, from the triangulation
range         metres from the newest camera centre
observations  rays used; track_length: positions in the history; first_frame: the track's first)doc")
      .def_readonly("id", &LocatedFeature::id, "int: the track's id.")
      .def_property_readonly(
          "point", [](const LocatedFeature& f) { return convert::vector_array(f.point, false); },
          "numpy.ndarray: (3,) NED metres.")
      .def_property_readonly(
          "covariance",
          [](const LocatedFeature& f) { return convert::matrix_array(f.covariance, false); },
          "numpy.ndarray: (3, 3), m^2.")
      .def_readonly("range", &LocatedFeature::range, "float: metres from the newest camera centre.")
      .def_readonly("observations", &LocatedFeature::observations, "int: rays used.")
      .def_readonly("track_length", &LocatedFeature::track_length,
                    "int: positions in the track's history.")
      .def_readonly("first_frame", &LocatedFeature::first_frame,
                    "int: the frame of the track's first observation.")
      .def("__repr__", [](const LocatedFeature& f) {
        return "LocatedFeature(id=" + std::to_string(f.id) +
               ", point=" + convert::vector_text(f.point) + ", range=" + convert::number(f.range) +
               ")";
      });
}

void bind_localizer(py::module_& m) {
  const LocalizationOptions d;  // the defaults, from the C++ declaration
  py::class_<FeatureLocalizer>(m, "FeatureLocalizer",
                               R"doc(From tracks to 3D points, as the pipeline does it.

Keeps every observation of a track with the pose it was seen from, rejects a track whose newest
ray is off the epipolar plane (a correlation that jumped) or whose rays do not meet in one point
(a feature on an occluding edge), triangulates once the rays have parallax enough, and writes the
result to its FeatureMap. Give update() every frame the tracker saw, with its live tracks, and
drop the rejected ids from the tracker (Tracker has no such call in Python: use sightline.Pipeline
for the whole loop).

Options (keyword-only; the defaults are the library's, sightline/localization.hpp): min_parallax
(radians between a track's first and last ray), min_observations (>= 2), max_rays (>= 2),
two_ray (the paper's closest point of the first and last rays), pixel_sigma (pixels),
max_epipolar_error (radians), min_baseline (metres), max_reprojection_error (pixels, 0: off),
max_relative_sigma (0: off), min_range and max_range (metres), map_max_age (seconds).)doc")
      .def(py::init(&make_localizer), py::arg("camera"), py::arg("gimbal") = Gimbal{},
           py::kw_only(), py::arg("min_parallax") = d.min_parallax,
           py::arg("min_observations") = d.min_observations, py::arg("max_rays") = d.max_rays,
           py::arg("two_ray") = d.two_ray, py::arg("pixel_sigma") = d.pixel_sigma,
           py::arg("max_epipolar_error") = d.max_epipolar_error,
           py::arg("min_baseline") = d.min_baseline,
           py::arg("max_reprojection_error") = d.max_reprojection_error,
           py::arg("max_relative_sigma") = d.max_relative_sigma, py::arg("min_range") = d.min_range,
           py::arg("max_range") = d.max_range, py::arg("map_max_age") = d.map_max_age,
           "Creates a localizer with an empty map; every option is checked (ValueError names a bad "
           "one).")
      .def(
          "update",
          [](FeatureLocalizer& self, int frame, double time, const Pose& pose,
             const std::vector<Track>& tracks) {
            return convert::calling("FeatureLocalizer.update",
                                    [&] { return self.update(frame, time, pose, tracks); });
          },
          py::arg("frame"), py::arg("time"), py::arg("pose"), py::arg("tracks"),
          R"doc(update(frame, time, pose, tracks) -> list[sightline.LocatedFeature]

One frame: `pose` is the telemetry pose frame `frame` (the Tracker's frame index, consecutive from
the first) was taken from at `time` seconds; `tracks` the tracker's live tracks after that frame,
each ending in it. Returns the tracks localised this frame; the rejected ones are in .rejected.)doc")
      .def_property_readonly("located", &FeatureLocalizer::located,
                             "list[sightline.LocatedFeature]: localised in the last update.")
      .def_property_readonly(
          "rejected", [](const FeatureLocalizer& self) { return ints_array(self.rejected()); },
          "numpy.ndarray: ids the last update rejected (epipolar or ray check).")
      .def_property_readonly(
          "counts", [](const FeatureLocalizer& self) { return counts_dict(self.counts()); },
          "dict: the last update's verdicts (located, waiting, epipolar_rejected, "
          "reprojection_rejected, failed).")
      .def_property_readonly(
          "totals", [](const FeatureLocalizer& self) { return counts_dict(self.totals()); },
          "dict: the verdicts since construction, as counts.")
      .def_property_readonly("map", &FeatureLocalizer::map,
                             py::return_value_policy::reference_internal,
                             "sightline.FeatureMap: the map (a view: it changes with update()).")
      .def("pose", &FeatureLocalizer::pose, py::arg("frame"),
           "The pose recorded for a frame still in the window.")
      .def("reset", &FeatureLocalizer::reset, "Forgets every observation and point.")
      .def("__repr__", [](const FeatureLocalizer& self) {
        return "FeatureLocalizer(" + std::to_string(self.map().size()) + " map points)";
      });
}

void bind_frame(py::module_& m) {
  py::class_<PipelineFrame>(m, "PipelineFrame",
                            R"doc(One frame's result of sightline.Pipeline.process() (copies).)doc")
      .def_readonly("frame", &PipelineFrame::frame, "int: the frame's index, from 0.")
      .def_readonly("time", &PipelineFrame::time, "float: seconds, as given.")
      .def_readonly("tracks", &PipelineFrame::tracks,
                    "list[sightline.Track]: the live tracks after localisation.")
      .def_readonly("lost", &PipelineFrame::lost,
                    "list[sightline.LostTrack]: the tracks the tracker ended, with why.")
      .def_property_readonly(
          "started",
          [](const PipelineFrame& f) {
            py::array_t<double> a({static_cast<py::ssize_t>(f.started.size()), py::ssize_t{3}});
            auto v = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < f.started.size(); ++i) {
              const auto r = static_cast<py::ssize_t>(i);
              v(r, 0) = f.started[i].id;
              v(r, 1) = f.started[i].pixel.x;
              v(r, 2) = f.started[i].pixel.y;
            }
            return convert::read_only(a);
          },
          "numpy.ndarray: (N, 3) id, x, y of the tracks that began this frame.")
      .def_readonly("located", &PipelineFrame::located,
                    "list[sightline.LocatedFeature]: localised this frame.")
      .def_property_readonly(
          "rejected", [](const PipelineFrame& f) { return ints_array(f.rejected); },
          "numpy.ndarray: track ids the epipolar or ray checks rejected (dropped from the "
          "tracker).")
      .def_property_readonly(
          "counts", [](const PipelineFrame& f) { return counts_dict(f.counts); },
          "dict: this frame's localisation verdicts.")
      .def_readonly("points", &PipelineFrame::points,
                    "list[sightline.MapPoint]: the whole map, by id.")
      .def_property_readonly(
          "positions", [](const PipelineFrame& f) { return positions_array(f.points); },
          "numpy.ndarray: (N, 3) the map's positions, NED metres, in the order of .points.")
      .def_property_readonly(
          "labels", [](const PipelineFrame& f) { return ints_array(f.labels); },
          "numpy.ndarray: each map point's cluster (-1: in no cluster kept).")
      .def_readonly("cylinders", &PipelineFrame::cylinders,
                    "list[sightline.Cylinder]: one per cluster kept.")
      .def_readonly("command", &PipelineFrame::command,
                    "sightline.VehicleCommand | None: with waypoints.")
      .def_readonly("avoidance", &PipelineFrame::avoidance,
                    "sightline.AvoidanceStatus | None: with waypoints.")
      .def_readonly("avoided_label", &PipelineFrame::avoided_label,
                    "int | None: the cylinder being flown around.")
      .def_property_readonly(
          "times_ms",
          [](const PipelineFrame& f) {
            py::dict d;
            d["harris"] = f.times.harris;
            d["select"] = f.times.select;
            d["track"] = f.times.track;
            d["locate"] = f.times.locate;
            d["cluster"] = f.times.cluster;
            d["guidance"] = f.times.guidance;
            return d;
          },
          "dict: wall-clock milliseconds of each stage this frame (for reports only).")
      .def("__repr__", [](const PipelineFrame& f) {
        return "PipelineFrame(frame=" + std::to_string(f.frame) +
               ", tracks=" + std::to_string(f.tracks.size()) +
               ", map=" + std::to_string(f.points.size()) +
               ", cylinders=" + std::to_string(f.cylinders.size()) + ")";
      });
}

}  // namespace

void bind_pipeline(py::module_& m) {
  bind_located_feature(m);
  bind_localizer(m);
  bind_frame(m);
  py::class_<PyPipeline>(m, "_Pipeline",
                         "The compiled pipeline behind sightline.Pipeline (use that).")
      .def(py::init(&make_pipeline), py::arg("yaml_text"), py::arg("source"), py::arg("overrides"),
           py::arg("base_dir"), py::arg("camera"), py::arg("gimbal"), py::arg("waypoints"),
           py::arg("terrain"), py::arg("backend"))
      .def("process", &PyPipeline::process, py::arg("frame"), py::arg("time"), py::arg("pose"),
           py::arg("state"))
      .def_property_readonly("backend",
                             [](PyPipeline& p) {
                               return std::string(backend_name(
                                   p.locked([](FramePipeline& f) { return f.backend(); })));
                             })
      .def_property_readonly(
          "guided",
          [](PyPipeline& p) { return p.locked([](FramePipeline& f) { return f.guided(); }); })
      .def_property_readonly("camera",
                             [](PyPipeline& p) {
                               return p.locked([](FramePipeline& f) { return f.config().camera; });
                             })
      .def_property_readonly("gimbal",
                             [](PyPipeline& p) {
                               return p.locked([](FramePipeline& f) { return f.config().gimbal; });
                             })
      .def_property_readonly("waypoints", [](PyPipeline& p) {
        return p.locked([](FramePipeline& f) { return f.config().waypoints; });
      });
}

}  // namespace sightline::python
