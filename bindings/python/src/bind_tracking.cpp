// sightline.select_features, correlation_surface(s), track and Tracker: numpy in, numpy out.
//
// Arguments are converted by convert.hpp: frames and responses are viewed in place (a cv::Mat
// header over the numpy buffer) where a (pointer, row stride) view describes them, else copied
// once; points come as (N, 2), (N, 1, 2) or (N, 3). The GIL is released while the library computes.
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sightline/backend.hpp"
#include "sightline/features.hpp"
#include "sightline/harris.hpp"
#include "sightline/parameters.hpp"
#include "sightline/tracking.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

using convert::Image;

Image frame_of(const py::object& obj, const std::string& who, const char* what) {
  return convert::image_of(obj, CV_8UC1, who, what);
}

SubpixelMethod parse_subpixel(const std::string& name, const std::string& who) {
  if (name == "refined") return SubpixelMethod::Refined;
  if (name == "biquadratic") return SubpixelMethod::Biquadratic;
  throw Error(who + ": subpixel must be \"refined\" or \"biquadratic\", got \"" + name + "\"");
}

// Results.

// A numpy array over a library-owned cv::Mat (continuous, CV_32FC1), which it keeps alive.
py::array float_array_owning(cv::Mat mat, std::vector<py::ssize_t> shape) {
  if (mat.empty()) return py::array_t<float>(shape);
  if (!mat.isContinuous() || mat.type() != CV_32FC1) {
    throw std::logic_error("sightline: the library returned a non-continuous surface matrix");
  }
  auto owner = std::make_unique<cv::Mat>(std::move(mat));
  float* data = owner->ptr<float>();
  const py::capsule base(owner.get(), [](void* p) { delete static_cast<cv::Mat*>(p); });
  owner.release();  // the capsule owns it now
  return py::array_t<float>(shape, data, base);
}

// track()'s results as arrays; built with the GIL held, from the library's vector.
struct TrackResults {
  py::array points, ok, status, score, residual;

  explicit TrackResults(const std::vector<TrackResult>& results) {
    const auto n = static_cast<py::ssize_t>(results.size());
    py::array_t<double> p({n, py::ssize_t{2}});
    py::array_t<bool> k(n);
    py::array_t<std::uint8_t> s(n);
    py::array_t<float> c(n);
    py::array_t<double> r(n);
    double* pp = p.mutable_data();
    bool* kp = k.mutable_data();
    std::uint8_t* sp = s.mutable_data();
    float* cp = c.mutable_data();
    double* rp = r.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      const TrackResult& t = results[static_cast<std::size_t>(i)];
      pp[2 * i] = t.point.x;
      pp[2 * i + 1] = t.point.y;
      kp[i] = t.ok();
      sp[i] = static_cast<std::uint8_t>(t.status);
      cp[i] = t.score;
      rp[i] = t.residual;
    }
    points = std::move(p);
    ok = std::move(k);
    status = std::move(s);
    score = std::move(c);
    residual = std::move(r);
  }

  std::vector<std::string> status_names() const {
    const auto codes = py::array_t<std::uint8_t>::ensure(status);
    std::vector<std::string> names;
    names.reserve(static_cast<std::size_t>(codes.size()));
    for (py::ssize_t i = 0; i < codes.size(); ++i) {
      names.emplace_back(status_name(static_cast<TrackStatus>(codes.data()[i])));
    }
    return names;
  }
};

py::array history_of(const Track& t) {
  py::array_t<double> h({static_cast<py::ssize_t>(t.history.size()), py::ssize_t{2}});
  double* p = h.mutable_data();
  for (std::size_t i = 0; i < t.history.size(); ++i) {
    p[2 * i] = t.history[i].x;
    p[2 * i + 1] = t.history[i].y;
  }
  return convert::read_only(h);
}

py::object window_of(const Track& t) {
  if (t.window.empty()) return py::none();
  py::array_t<std::uint8_t> w(
      {static_cast<py::ssize_t>(t.window.rows), static_cast<py::ssize_t>(t.window.cols)});
  for (int y = 0; y < t.window.rows; ++y) {
    std::memcpy(w.mutable_data(y, 0), t.window.ptr<std::uint8_t>(y),
                static_cast<std::size_t>(t.window.cols));
  }
  return convert::read_only(w);
}

std::string track_repr(const Track& t) {
  return "Track(id=" + std::to_string(t.id) + ", position=" +
         py::repr(py::make_tuple(t.position().x, t.position().y)).cast<std::string>() +
         ", age=" + std::to_string(t.age) +
         ", score=" + py::repr(py::float_(t.score)).cast<std::string>() + ")";
}

// The functions.

py::array select_features_py(const py::object& response, int max_features, int min_distance,
                             double min_strength, double min_relative_strength,
                             const py::object& roi, const py::object& epipole,
                             double epipole_weight, std::optional<int> margin,
                             const std::string& backend) {
  const std::string who = "select_features";
  const Image image = convert::image_of(response, CV_32FC1, who, "response");
  FeatureOptions o;
  o.max_features = max_features;
  o.min_distance = min_distance;
  o.min_strength = min_strength;
  o.min_relative_strength = min_relative_strength;
  o.roi = convert::roi_of(roi, who);
  if (!epipole.is_none()) o.epipole = convert::real_pair_of(epipole, who + ": epipole");
  o.epipole_weight = epipole_weight;
  if (margin) o.margin = *margin;
  o.backend = convert::backend_of(backend, who);
  std::vector<Feature> features;
  {
    py::gil_scoped_release release;
    features = select_features(image.mat, o);
  }
  py::array_t<double> out({static_cast<py::ssize_t>(features.size()), py::ssize_t{3}});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < features.size(); ++i) {
    p[3 * i] = features[i].x;
    p[3 * i + 1] = features[i].y;
    p[3 * i + 2] = features[i].strength;
  }
  return out;
}

CorrelationOptions correlation_options(int template_size, int search_radius,
                                       const std::string& backend, const std::string& who) {
  CorrelationOptions o;
  o.template_size = template_size;
  o.search_radius = search_radius;
  o.backend = convert::backend_of(backend, who);
  return o;
}

// The batch on the library's backend; the result is the library's own matrix, viewed, not copied.

py::array correlation_surfaces_py(const py::object& prev, const py::object& curr,
                                  const py::object& templates, const py::object& searches,
                                  int template_size, int search_radius,
                                  const std::string& backend) {
  const std::string who = "correlation_surfaces";
  const Image f1 = frame_of(prev, who, "prev"), f2 = frame_of(curr, who, "curr");
  const std::vector<cv::Point> t = convert::pixels_of(templates, who + ": templates");
  const std::vector<cv::Point> s = convert::pixels_of(searches, who + ": searches");
  const CorrelationOptions o = correlation_options(template_size, search_radius, backend, who);
  cv::Mat rows;
  {
    py::gil_scoped_release release;
    correlation_surfaces(f1.mat, f2.mat, t, s, rows, o);
  }
  const py::ssize_t side = 2 * o.search_radius + 1;
  return float_array_owning(std::move(rows), {static_cast<py::ssize_t>(t.size()), side, side});
}

py::array correlation_surface_py(const py::object& prev, const py::object& curr,
                                 const py::object& x, const py::object& y, int template_size,
                                 int search_radius, const std::string& backend,
                                 const py::object& predicted) {
  const std::string who = "correlation_surface";
  const Image f1 = frame_of(prev, who, "prev"), f2 = frame_of(curr, who, "curr");
  const cv::Point at(convert::int_of(x, who + ": x", "an int"),
                     convert::int_of(y, who + ": y", "an int"));
  const cv::Point search =
      predicted.is_none() ? at : convert::int_pair_of(predicted, who + ": predicted");
  const CorrelationOptions o = correlation_options(template_size, search_radius, backend, who);
  cv::Mat surface;
  {
    py::gil_scoped_release release;
    surface = correlation_surface(f1.mat, f2.mat, at, search, o);
  }
  const py::ssize_t side = 2 * o.search_radius + 1;
  return float_array_owning(std::move(surface), {side, side});
}

TrackOptions track_options(int template_size, int search_radius, double min_score,
                           double max_residual, const std::string& subpixel,
                           const std::string& backend, double max_ambiguity,
                           double max_forward_backward, const std::string& who) {
  TrackOptions o;
  o.template_size = template_size;
  o.search_radius = search_radius;
  o.min_score = min_score;
  o.max_residual = max_residual;
  o.max_ambiguity = max_ambiguity;
  o.max_forward_backward = max_forward_backward;
  o.subpixel = parse_subpixel(subpixel, who);
  o.backend = convert::backend_of(backend, who);
  return o;
}

TrackResults track_py(const py::object& prev, const py::object& curr, const py::object& points,
                      int template_size, int search_radius, const py::object& predicted,
                      double min_score, double max_residual, const std::string& subpixel,
                      const std::string& backend, double max_ambiguity,
                      double max_forward_backward) {
  const std::string who = "track";
  const Image f1 = frame_of(prev, who, "prev"), f2 = frame_of(curr, who, "curr");
  const std::vector<cv::Point2d> p = convert::points_of(points, who + ": points");
  const std::vector<cv::Point2d> q = predicted.is_none()
                                         ? std::vector<cv::Point2d>{}
                                         : convert::points_of(predicted, who + ": predicted");
  if (!predicted.is_none() && q.size() != p.size()) {
    throw Error(who + ": predicted must be None or as long as points (" + std::to_string(q.size()) +
                " and " + std::to_string(p.size()) + ")");
  }
  const TrackOptions o = track_options(template_size, search_radius, min_score, max_residual,
                                       subpixel, backend, max_ambiguity, max_forward_backward, who);
  std::vector<TrackResult> results;
  {
    py::gil_scoped_release release;
    results = track(f1.mat, f2.mat, p, q, o);
  }
  return TrackResults(results);
}

// Tracker.

// A Tracker that several Python threads may share: every call releases the GIL, then takes the
// lock, and hands back copies (Track copies share their window's pixels, which the tracker never
// overwrites while anything else holds them: it then gives the track a new window).
class PyTracker {
 public:
  explicit PyTracker(TrackerOptions options) : tracker_(options) {}

  template <class F>
  auto locked(F&& f) {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    return f(tracker_);
  }

 private:
  std::mutex mutex_;
  Tracker tracker_;
};

std::unique_ptr<PyTracker> make_tracker(int template_size, int search_radius, int target_count,
                                        int max_history, double min_score, double max_residual,
                                        double max_ambiguity, double max_forward_backward,
                                        const std::string& subpixel, const std::string& backend,
                                        int min_distance, double min_strength,
                                        double min_relative_strength, std::optional<int> margin,
                                        const py::object& roi, const py::object& epipole,
                                        double epipole_weight, int block_size, double k,
                                        const std::string& border) {
  const std::string who = "Tracker";
  TrackerOptions o;
  o.tracking = track_options(template_size, search_radius, min_score, max_residual, subpixel,
                             backend, max_ambiguity, max_forward_backward, who);
  o.target_count = target_count;
  o.max_history = max_history;
  o.features.min_distance = min_distance;
  o.features.min_strength = min_strength;
  o.features.min_relative_strength = min_relative_strength;
  // New features must leave room for the template and the search area at the next frame.
  o.features.margin = margin.value_or(template_size / 2 + search_radius);
  o.features.roi = convert::roi_of(roi, who);
  if (!epipole.is_none()) o.features.epipole = convert::real_pair_of(epipole, who + ": epipole");
  o.features.epipole_weight = epipole_weight;
  o.harris.block_size = block_size;
  o.harris.k = k;
  o.harris.border = convert::border_of(border, who);
  // The core Tracker checks every option where it is made, naming it ("Tracker: k ...").
  return convert::calling(who, [&] { return std::make_unique<PyTracker>(o); });
}

std::vector<Track> update_py(PyTracker& self, const py::object& frame, const py::object& homography,
                             const py::object& predicted) {
  const std::string who = "Tracker.update";
  const Image f = frame_of(frame, who, "frame");
  if (!homography.is_none() && !predicted.is_none()) {
    throw Error(who + ": give homography or predicted, not both");
  }
  std::optional<cv::Matx33d> h;
  if (!homography.is_none()) {
    const Eigen::Matrix3d m = convert::matrix3_of(homography, who + ": homography");
    h = cv::Matx33d(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1),
                    m(2, 2));
  }
  std::optional<std::vector<cv::Point2d>> q;
  if (!predicted.is_none()) q = convert::points_of(predicted, who + ": predicted");
  return convert::calling(who, [&] {
    return self.locked([&](Tracker& t) {
      return q ? t.update(f.mat, std::span<const cv::Point2d>(*q)) : t.update(f.mat, h);
    });
  });
}

}  // namespace

// The keyword defaults, read off the library's own declarations (sightline/parameters.hpp names
// the enums' values): no default is written here.
const TrackOptions kTrack{};
const TrackerOptions kTracker{};
const FeatureOptions kFeatures{};
const HarrisOptions kHarris{};

namespace {

void bind_track_types(py::module_& m) {
  // The classes first, so that the functions' signatures name them.

  // An enum.IntEnum rather than a pybind11 enum: its members are ints, so that they compare equal
  // to the uint8 codes of TrackResults.status (numpy arrays included). Names from status_name().
  py::list members;
  for (int code = 0; code <= static_cast<int>(TrackStatus::Inconsistent); ++code) {
    members.append(py::make_tuple(std::string(status_name(static_cast<TrackStatus>(code))), code));
  }
  py::object status_enum = py::module_::import("enum").attr("IntEnum")(
      "TrackStatus", members, py::arg("module") = "sightline");
  status_enum.attr("__doc__") =
      R"doc(What became of a tracked point: the codes of TrackResults.status (uint8), an enum.IntEnum.

tracked         found: every check passed
out_of_image    the template or search area does not fit in its frame
peak_on_border  the best score lies on the edge of the search area (the true peak may be beyond)
low_score       the best score is under min_score
not_a_maximum   the fitted quadric is not negative definite (a saddle or a ridge)
subpixel_jump   the sub-pixel peak lies more than a pixel from the integer peak
bad_fit         the residual variance of the fit exceeds max_residual
invalid_input   a non-finite position or prediction
ambiguous       a second peak (outside the best's 5x5 neighbourhood) scores nearly as well:
                (1 - best) / (1 - second) > max_ambiguity (a repetitive texture)
inconsistent    tracked back from curr into prev, the match does not return within
                max_forward_backward pixels of where it started

Members are ints (TrackStatus.tracked == 0); .name is the library's stable name.)doc";
  m.attr("TrackStatus") = status_enum;
  // Kept for the process's lifetime (the module holds it too), so no destructor runs after Python.
  const py::handle status_type = status_enum.release();

  py::class_<TrackResults>(
      m, "TrackResults",
      R"doc(The results of sightline.track(), one entry per point, as numpy arrays.

points    (N, 2) float64: new positions in curr (the old ones where not tracked)
ok        (N,) bool: status == TrackStatus.tracked
status    (N,) uint8: TrackStatus codes
score     (N,) float32: best correlation score (0 where no surface was computed)
residual  (N,) float64: residual variance of the 3x3 quadric fit)doc")
      .def_readonly("points", &TrackResults::points,
                    "(N, 2) float64: the new (x, y) positions in curr.")
      .def_readonly("ok", &TrackResults::ok, "(N,) bool: whether each point was tracked.")
      .def_readonly("status", &TrackResults::status, "(N,) uint8: sightline.TrackStatus codes.")
      .def_readonly("score", &TrackResults::score, "(N,) float32: the best correlation score.")
      .def_readonly("residual", &TrackResults::residual,
                    "(N,) float64: residual variance of the quadric fit.")
      .def_property_readonly(
          "status_names", &TrackResults::status_names,
          "list[str]: the status of each point by name (\"tracked\", \"low_score\", ...).")
      .def(
          "__len__", [](const TrackResults& r) { return r.status.size(); }, "The number of points.")
      .def(
          "__repr__",
          [](const TrackResults& r) {
            const auto ok = py::array_t<bool>::ensure(r.ok);
            py::ssize_t tracked = 0;
            for (py::ssize_t i = 0; i < ok.size(); ++i) tracked += ok.data()[i] ? 1 : 0;
            return "TrackResults(" + std::to_string(ok.size()) + " points, " +
                   std::to_string(tracked) + " tracked)";
          },
          "TrackResults(N points, M tracked).");

  py::class_<Track>(m, "Track",
                    R"doc(One feature followed across frames by a sightline.Tracker (a snapshot).

id        unique within its Tracker, increasing
history   (K, 2) float64: positions, oldest first (at most max_history)
window    (w, w) uint8: the template searched for in the next frame, or None when it does not fit
age       frames it has been tracked through (0 when just found)
score     correlation score of the last match (0 when just found)
position  (2,) float64 (x, y): the newest position (history[-1])

Arrays read from a Track are read-only: it is a snapshot.)doc")
      .def_readonly("id", &Track::id, "int: unique within its Tracker, increasing.")
      .def_property_readonly("history", &history_of,
                             "(K, 2) float64 array: positions, oldest first.")
      .def_property_readonly(
          "window", &window_of,
          "(w, w) uint8 array: the template searched for in the next frame; None "
          "when it does not fit in the frame.")
      .def_readonly("age", &Track::age, "int: frames tracked through (0 when just found).")
      .def_readonly("score", &Track::score,
                    "float: correlation score of the last match (0 when just found).")
      .def_property_readonly(
          "position",
          [](const Track& t) {
            return convert::vector_array<2>(Eigen::Vector2d(t.position().x, t.position().y), false);
          },
          "(2,) float64 read-only array (x, y): the newest position, history[-1].")
      .def("__repr__", &track_repr, "Track(id=..., position=(x, y), age=..., score=...).");

  py::class_<LostTrack>(m, "LostTrack",
                        R"doc(A track that ended in the last Tracker.update(), and why.

track        the sightline.Track as it was before the frame that lost it
status       the sightline.TrackStatus that ended it
status_name  its name ("out_of_image", "low_score", ...))doc")
      .def_readonly("track", &LostTrack::track,
                    "sightline.Track: the track as it was before it was lost.")
      .def_property_readonly(
          "status",
          [status_type](const LostTrack& l) { return status_type(static_cast<int>(l.status)); },
          "sightline.TrackStatus: why it was lost.")
      .def_property_readonly(
          "status_name", [](const LostTrack& l) { return std::string(status_name(l.status)); },
          "str: the status's name.")
      .def(
          "__repr__",
          [](const LostTrack& l) {
            return "LostTrack(" + track_repr(l.track) +
                   ", status=" + std::string(status_name(l.status)) + ")";
          },
          "LostTrack(Track(...), status=...).");
}

void bind_tracker(py::module_& m) {
  py::class_<PyTracker>(
      m, "Tracker",
      R"doc(Tracker(*, template_size=11, search_radius=8, target_count=150, max_history=64, min_score=0.8, max_residual=1e-3, max_ambiguity=0.4, max_forward_backward=1.0, subpixel="refined", backend="auto", min_distance=8, min_strength=0.0, min_relative_strength=0.01, margin=None, roi=None, epipole=None, epipole_weight=0.0, block_size=3, k=0.04, border="reflect101")

Follows features frame to frame: each update() tracks the live set into the new frame (as
sightline.track()), drops the lost ones with their status, and tops the set up with new Harris
features (as sightline.select_features() on sightline.harris()) away from existing tracks when
fewer than target_count remain.

Tracking: template_size, search_radius, min_score, max_residual, max_ambiguity,
max_forward_backward, subpixel and backend as in track(). New features: min_distance, min_strength, min_relative_strength, roi, epipole and
epipole_weight as in select_features(); margin None: template_size // 2 + search_radius, so that
new features can be searched for at the next frame; block_size, k and border as in harris().
target_count (>= 0) live tracks are aimed for; max_history (>= 1) positions are kept per track.

Every option is checked here: ValueError (sightline.Error) names a bad one;
sightline.BackendUnavailableError when the backend does not work here. One Tracker may be shared
by Python threads (calls are serialised); the GIL is released while it computes.)doc")
      .def(py::init(&make_tracker), py::kw_only(), py::arg("template_size") = kTrack.template_size,
           py::arg("search_radius") = kTrack.search_radius,
           py::arg("target_count") = kTracker.target_count,
           py::arg("max_history") = kTracker.max_history, py::arg("min_score") = kTrack.min_score,
           py::arg("max_residual") = kTrack.max_residual,
           py::arg("max_ambiguity") = kTrack.max_ambiguity,
           py::arg("max_forward_backward") = kTrack.max_forward_backward,
           py::arg("subpixel") =
               std::string(kSubpixelNames[static_cast<std::size_t>(kTrack.subpixel)]),
           py::arg("backend") = "auto", py::arg("min_distance") = kFeatures.min_distance,
           py::arg("min_strength") = kFeatures.min_strength,
           py::arg("min_relative_strength") = kFeatures.min_relative_strength,
           py::arg("margin") = py::none(), py::arg("roi") = py::none(),
           py::arg("epipole") = py::none(), py::arg("epipole_weight") = kFeatures.epipole_weight,
           py::arg("block_size") = kHarris.block_size, py::arg("k") = kHarris.k,
           py::arg("border") = std::string(kBorderNames[static_cast<std::size_t>(kHarris.border)]),
           "Creates a Tracker with no tracks; every option is keyword-only (see the class).")
      .def("update", &update_py, py::arg("frame"), py::arg("homography") = py::none(),
           py::arg("predicted") = py::none(),
           R"doc(update(frame, homography=None, predicted=None) -> list[sightline.Track]

Tracks the live tracks into the next frame, then tops them up with new features. Returns the
live tracks (as .tracks); those lost in this frame are in .lost.

frame       2-D uint8 array, the shape of the first frame; viewed in place (the tracker keeps its
            own copy as the next template source).
homography  None, or a 3x3 array-like mapping previous-frame pixels to this frame's (e.g. the
            rotation-only K R K^-1 while the vehicle banks): it predicts each track's position.
predicted   None, or points ((N, 2), (N, 1, 2) or (N, 3)): the predicted position of each live track, in the order
            of .tracks. Give homography or predicted, not both; with neither, each track is
            searched for around its last position.

Raises TypeError for a frame that is not a 2-D uint8 array; ValueError (sightline.Error) for a frame
of another shape than the first, a homography not 3x3 or not finite, or predicted of the wrong
length.)doc")
      .def_property_readonly(
          "tracks",
          [](PyTracker& self) { return self.locked([](Tracker& t) { return t.tracks(); }); },
          "list[sightline.Track]: the live tracks (snapshots), oldest first.")
      .def_property_readonly(
          "lost", [](PyTracker& self) { return self.locked([](Tracker& t) { return t.lost(); }); },
          "list[sightline.LostTrack]: the tracks lost in the last update, with their status.")
      .def(
          "reset", [](PyTracker& self) { self.locked([](Tracker& t) { t.reset(); }); },
          "Forgets every track and the previous frame (ids keep increasing); the next update() "
          "starts "
          "afresh, with a frame of any shape.")
      .def(
          "__len__",
          [](PyTracker& self) { return self.locked([](Tracker& t) { return t.tracks().size(); }); },
          "The number of live tracks.")
      .def(
          "__repr__",
          [](PyTracker& self) {
            const auto [live, lost] = self.locked(
                [](Tracker& t) { return std::pair(t.tracks().size(), t.lost().size()); });
            return "Tracker(" + std::to_string(live) + " tracks, " + std::to_string(lost) +
                   " lost in the last update)";
          },
          "Tracker(N tracks, M lost in the last update).");
}

void bind_tracking_functions(py::module_& m) {
  m.def(
      "select_features", &select_features_py, py::arg("response"),
      py::arg("max_features") = kFeatures.max_features,
      py::arg("min_distance") = kFeatures.min_distance,
      py::arg("min_strength") = kFeatures.min_strength,
      py::arg("min_relative_strength") = kFeatures.min_relative_strength,
      py::arg("roi") = py::none(), py::arg("epipole") = py::none(),
      py::arg("epipole_weight") = kFeatures.epipole_weight, py::arg("margin") = py::none(),
      py::arg("backend") = "auto",
      R"doc(select_features(response, max_features=200, min_distance=8, min_strength=0.0, min_relative_strength=0.01, roi=None, epipole=None, epipole_weight=0.0, margin=None, backend="auto") -> numpy.ndarray

The strongest corners of a Harris response, spread out (reference paper, II.C): the 3x3 local
maxima, strongest first (ties by row, then column), each more than min_distance pixels (Chebyshev)
from every stronger pick.

response               2-D float32 array (H, W), e.g. sightline.harris(img); any positive row
                       stride with unit column stride is viewed in place. Non-finite values are a
                       ValueError.
max_features           at most this many (>= 0).
min_distance           suppression distance in pixels (>= 1): picks differ by more than this in x
                       or y.
min_strength           absolute threshold on the (weighted) response.
min_relative_strength  threshold as a fraction of the largest response in the searched area, in
                       [0, 1].
roi                    None, or (x, y, width, height): choose only there.
epipole                None, or (x, y): the pixel without parallax; strengths are weighted by
                       (1 - epipole_weight) + epipole_weight * d / d_max, d the distance to it and
                       d_max the largest over the image's corners.
epipole_weight         in [0, 1]; 0 disables the weighting.
margin                 pixels next to the image's edges never chosen (>= 0); None: 13, which fits
                       an 11x11 template searched within radius 8.
backend                "auto", "scalar", "simd" or "opencl": where the pass over the response runs
                       (checks, peak, local maxima); every backend returns the same features.

Returns a float64 array (N, 3) of x, y (integer pixels) and strength (the response, weighted when
an epipole is given): pass it as it is to track(), pixel_to_ray() or correlation_surfaces() (the
third column is ignored there). The GIL is released while it computes.

Raises TypeError when response is not a 2-D float32 array; ValueError (sightline.Error) for an
empty or non-finite response, an unusable layout, an option out of range or an unknown backend
name, naming it; sightline.BackendUnavailableError when the backend does not work here.)doc");

  m.def(
      "correlation_surface", &correlation_surface_py, py::arg("prev"), py::arg("curr"),
      py::arg("x"), py::arg("y"), py::arg("template_size") = kTrack.template_size,
      py::arg("search_radius") = kTrack.search_radius, py::arg("backend") = "auto",
      py::arg("predicted") = py::none(),
      R"doc(correlation_surface(prev, curr, x, y, template_size=11, search_radius=8, backend="auto", predicted=None) -> numpy.ndarray

The correlation scores of one feature (reference paper, eq. 3): the w x w template of prev centred
at (x, y) against the window of curr centred at (px + dx, py + dy) for every |dx|, |dy| <= s, by

    score = 2 sum(T W) / (sum(T^2) + sum(W^2))     (0 when both windows are black),

the sums exact integers, the division in float64, rounded to float32: the same bits on every
backend and SIMD target.

prev, curr     2-D uint8 arrays of the same shape, viewed in place (other layouts copied once).
x, y           the template's centre in prev (ints, or floats with integral values).
template_size  w: odd, 3..31.
search_radius  s: 1..32.
backend        "auto", "scalar", "simd" or "opencl".
predicted      None, or (px, py) ints: the centre of the search in curr; None: (x, y).

Returns a float32 array (2s+1, 2s+1); element [dy + s, dx + s] is the score at offset (dx, dy).
The template and the whole search area must lie inside their frames (ValueError otherwise; track()
gives such features a status instead). The GIL is released while it computes.

Raises TypeError for frames that are not 2-D uint8 arrays; ValueError (sightline.Error) for frames
of different shapes, bad sizes, positions outside the frames or an unusable layout;
sightline.BackendUnavailableError when the backend does not work here.)doc");

  m.def(
      "correlation_surfaces", &correlation_surfaces_py, py::arg("prev"), py::arg("curr"),
      py::arg("templates"), py::arg("searches"), py::arg("template_size") = kTrack.template_size,
      py::arg("search_radius") = kTrack.search_radius, py::arg("backend") = "auto",
      R"doc(correlation_surfaces(prev, curr, templates, searches, template_size=11, search_radius=8, backend="auto") -> numpy.ndarray

The correlation surfaces of a batch of features in one call (one OpenCL launch): surface i scores
the template of prev centred at templates[i] against curr around searches[i], exactly as
correlation_surface().

templates, searches  (N, 2) array-likes of (x, y) integer pixel positions (integral floats too, and
                     (N, 1, 2) or (N, 3) rows such as select_features()'), of the same length.

Returns a float32 array (N, 2s+1, 2s+1); [i, dy + s, dx + s] is feature i's score at offset
(dx, dy). Every template and search area must lie inside its frame: a ValueError names the first
feature that does not. Other arguments and errors as correlation_surface(); TypeError also for
templates or searches that are not integer arrays.)doc");

  m.def(
      "track", &track_py, py::arg("prev"), py::arg("curr"), py::arg("points"),
      py::arg("template_size") = kTrack.template_size,
      py::arg("search_radius") = kTrack.search_radius, py::arg("predicted") = py::none(),
      py::arg("min_score") = kTrack.min_score, py::arg("max_residual") = kTrack.max_residual,
      py::arg("subpixel") = std::string(kSubpixelNames[static_cast<std::size_t>(kTrack.subpixel)]),
      py::arg("backend") = "auto", py::arg("max_ambiguity") = kTrack.max_ambiguity,
      py::arg("max_forward_backward") = kTrack.max_forward_backward,
      R"doc(track(prev, curr, points, template_size=11, search_radius=8, predicted=None, min_score=0.8, max_residual=1e-3, subpixel="refined", backend="auto", max_ambiguity=0.4, max_forward_backward=1.0) -> sightline.TrackResults

Tracks points of prev into curr by correlation (reference paper, II.D): the w x w template at each
point's nearest pixel is searched for within search_radius of its prediction, the best score's 3x3
neighbourhood fitted by a quadric for the sub-pixel peak (eqs. 4-6), with the paper's checks,
then two checks against wrong correlations (beyond the paper; 0 turns one off).

prev, curr     2-D uint8 arrays of the same shape, viewed in place (other layouts copied once).
points         (N, 2) array-like of (x, y) positions in prev (sub-pixel positions carry over);
               OpenCV's (N, 1, 2) and select_features()' (N, 3) rows are taken as they are.
template_size  w: odd, 3..31.
search_radius  s: 1..32.
predicted      None, or points as above: where to centre each search in curr; None: the points.
min_score      a peak under this score is "low_score".
max_residual   a fit whose residual variance exceeds this is "bad_fit" (>= 0).
subpixel       "refined" (the quadric's peak refined by Lucas-Kanade on the template; the more
               accurate) or "biquadratic" (the paper's quadric alone).
backend        "auto", "scalar", "simd" or "opencl" for the surfaces; results are the same bits
               on every one.
max_ambiguity  "ambiguous" when the best score outside the peak's 5x5 neighbourhood ("second")
               gives (1 - best) / (1 - second) above this (>= 0; 0: off).
max_forward_backward
               "inconsistent" when the match, searched for again from curr back into prev, does
               not return within this many pixels of the point (>= 0; 0: off). It about doubles
               the cost.

Returns a sightline.TrackResults of N entries: points (N, 2) float64 (the new positions; the old
ones where not tracked), ok (N,) bool, status (N,) uint8 (sightline.TrackStatus codes), score (N,)
float32, residual (N,) float64. Points whose template or search does not fit are "out_of_image",
non-finite ones "invalid_input": a status, not an exception. The GIL is released while it computes.

Raises TypeError for frames that are not 2-D uint8 arrays or points that are not numbers;
ValueError (sightline.Error) for frames of different shapes, bad sizes, options out of range,
points not of shape (N, 2), an unknown subpixel or backend name; sightline.BackendUnavailableError
when the backend does not work here.)doc");
}

}  // namespace

void bind_tracking(py::module_& m) {
  bind_track_types(m);
  bind_tracker(m);
  bind_tracking_functions(m);
}

}  // namespace sightline::python
