// The one argument-conversion layer of the Python bindings: every bind_*.cpp turns Python objects
// into library types here, and library results back into numpy.
//
// Naming. Every message starts with the Python call and the argument, one way everywhere:
// "harris: img ...", "Tracker.update: frame ...", "Pose: position ...". Conversions take the
// argument's full name ("track: points"); `calling(who, f)` runs library code and gives a library
// Error that does not already start with `who` that prefix (never cutting the library's words).
// A TypeError when the value is not of the right kind at all (a string, a bool array, a 3-D
// frame), a ValueError (sightline.Error) when it has the wrong shape or value.
//
// Conventions (README "Conventions"), applied here once for every function:
// - Pixel points: (N, 2) x, y; OpenCV's (N, 1, 2) and select_features' (N, 3) (x, y, strength:
//   the third column ignored) too; any real dtype. Integer pixels (templates, ROIs, pairs) take
//   integer dtypes or floats with integral values (2.0, not 2.5).
// - Frames (2-D uint8, float32 responses): viewed in place when a (pointer, row stride) view
//   describes them; other layouts (Fortran order, reversed or strided columns) are copied once,
//   since the alternative would be an error. An output array is never copied: a layout it cannot
//   be written through is an error.
// - Values read from an object (Pose.position, Track.position, ...) come back as read-only numpy
//   arrays, so that `pose.position[0] = 5` raises instead of changing a copy; assign the whole
//   attribute to change it. Value types validate themselves in the core (T::validate()).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/backend.hpp"
#include "sightline/mapping.hpp"
#include "sightline/types.hpp"

namespace sightline::python::convert {

namespace py = pybind11;

// ---- Words for messages.

std::string type_name(const py::handle& obj);
std::string describe_array(const py::array& a);  // "uint8 with shape (3, 4)"
std::string describe(const py::handle& obj);     // an array's dtype and shape, else its type
std::string repr_of(const py::handle& obj);
std::string number(double v);  // as Python writes it: 0.1, 13.0, nan

template <int D>
std::string vector_text(const Eigen::Matrix<double, D, 1>& v) {
  std::string s = "(";
  for (int i = 0; i < D; ++i) {
    if (i) s += ", ";
    s += number(v[i]);
  }
  return s + ")";
}

// ---- The caller's name on library errors.

// `e` as an Error whose message starts "who: " (prefixed unless it does already).
Error with_caller(const Error& e, std::string_view who);

// Runs f(); a sightline::Error it throws leaves naming `who` (see with_caller).
template <class F>
decltype(auto) calling(std::string_view who, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const Error& e) {
    throw with_caller(e, who);
  }
}

// ---- Scalars and names.

void require_finite(double v, const std::string& name);
void require_positive(double v, const std::string& name);  // > 0 and finite

// An int by __index__, or a float with an integral value; TypeError otherwise ("wanted" says
// what was), ValueError beyond the int range.
int int_of(const py::handle& obj, const std::string& name, const std::string& wanted);

// `count` ints (a sequence, not a string), e.g. a ROI or a pixel pair.
std::vector<int> ints_of(const py::object& obj, std::size_t count, const std::string& name,
                         const std::string& wanted);
// A ROI (x, y, width, height), or none for None.
std::optional<Rect> roi_of(const py::object& obj, const std::string& who);
// A pixel pair (x, y) of ints; a pair (x, y) of real numbers.
cv::Point int_pair_of(const py::object& obj, const std::string& name);
cv::Point2d real_pair_of(const py::object& obj, const std::string& name);

// The library's concrete backend for a name: an unknown name is an Error, one that does not work
// here a BackendUnavailable; both name `who`.
Backend backend_of(const std::string& name, const std::string& who);
Border border_of(const std::string& name, const std::string& who);

// ---- Numbers, vectors and rows (copied; small inputs).

// An array-like of real numbers as a C-contiguous float64 copy; TypeError for anything else.
py::array_t<double> reals_of(const py::object& obj, const std::string& name,
                             const std::string& wanted);
// An array-like of integers (integer dtypes only: labels, indices) as int64.
py::array_t<long long> integers_of(const py::object& obj, const std::string& name,
                                   const std::string& wanted);

// A vector of D numbers (shape (D,)); `finite`: NaN and infinity are a ValueError too.
template <int D>
Eigen::Matrix<double, D, 1> vector_of(const py::object& obj, const std::string& name,
                                      bool finite = true) {
  const auto a = reals_of(obj, name, "a sequence of " + std::to_string(D) + " numbers");
  if (a.ndim() != 1 || a.shape(0) != D) {
    throw Error(name + " must have shape (" + std::to_string(D) + ",), got " + describe_array(a));
  }
  Eigen::Matrix<double, D, 1> v;
  for (int i = 0; i < D; ++i) v[i] = a.data()[i];
  if (finite && !v.allFinite()) throw Error(name + " must be finite, got " + vector_text<D>(v));
  return v;
}

inline Eigen::Vector3d vector3_of(const py::object& obj, const std::string& name,
                                  bool finite = true) {
  return vector_of<3>(obj, name, finite);
}
inline Eigen::Vector2d vector2_of(const py::object& obj, const std::string& name,
                                  bool finite = true) {
  return vector_of<2>(obj, name, finite);
}
Eigen::Matrix3d matrix3_of(const py::object& obj, const std::string& name);

// The rows of an (N, D) array-like (float64, C order); an empty array of any shape is N = 0.
// With `single` non-null, one (D,) vector is accepted too and *single says so.
py::array_t<double> row_array_of(const py::object& obj, int d, const std::string& name,
                                 bool* single);
void require_finite_rows(const double* p, py::ssize_t n, int d, const std::string& name,
                         bool one_vector);

template <int D>
std::vector<Eigen::Matrix<double, D, 1>> rows_of(const py::object& obj, const std::string& name,
                                                 bool* single = nullptr, bool finite = true) {
  const auto a = row_array_of(obj, D, name, single);
  const py::ssize_t n = a.size() / D;
  if (finite) require_finite_rows(a.data(), n, D, name, single && *single);
  std::vector<Eigen::Matrix<double, D, 1>> rows(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) rows[static_cast<std::size_t>(i)][k] = a.data()[D * i + k];
  return rows;
}

// Pixel points (x, y): (N, 2), (N, 1, 2) or (N, 3) (the third column ignored), any real dtype;
// with `single` non-null, one (2,) or (3,) point too. Non-finite points are kept (track() gives
// them a status); `finite` makes them a ValueError.
std::vector<cv::Point2d> points_of(const py::object& obj, const std::string& name,
                                   bool* single = nullptr, bool finite = false);
// Integer pixels in the same shapes (integer dtypes or integral floats).
std::vector<cv::Point> pixels_of(const py::object& obj, const std::string& name);

// A sequence of sightline.Cylinder (copies).
std::vector<Cylinder> cylinders_of(const py::object& obj, const std::string& name);

// ---- Frames and output images (viewed, not copied, where a view describes them).

// A 2-D numpy image and the header over it; `array` keeps the pixels alive (a copy when the
// input's layout has no (pointer, row stride) view).
struct Image {
  py::array array;
  cv::Mat mat;
  GrayView gray() const;  // for CV_8UC1
};

// A 2-D array of `cv_type` (CV_8UC1: uint8, CV_32FC1: float32); TypeError for another dtype or
// dimension, ValueError for an empty one. `what` is the argument as a user writes it ("img").
Image image_of(const py::object& obj, int cv_type, const std::string& who, const char* what);
// A writable 2-D output array of `cv_type` with the given shape, viewed in place (never copied).
Image output_of(const py::object& obj, int cv_type, int rows, int cols, const std::string& who,
                const char* what);
// Whether two images share bytes.
bool overlaps(const cv::Mat& a, const cv::Mat& b);

// ---- Results.

// `a` made read-only (for values read from an object: a copy that must not look mutable).
py::array read_only(py::array a);

template <int D>
py::array vector_array(const Eigen::Matrix<double, D, 1>& v, bool writeable = true) {
  py::array_t<double> out(static_cast<py::ssize_t>(D));
  for (int i = 0; i < D; ++i) out.mutable_data()[i] = v[i];
  return writeable ? py::array(out) : read_only(out);
}

template <int D>
py::array rows_array(const std::vector<Eigen::Matrix<double, D, 1>>& rows, bool writeable = true) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(D)});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < D; ++k) p[D * i + k] = rows[i][k];
  return writeable ? py::array(out) : read_only(out);
}

py::array matrix_array(const Eigen::Matrix3d& m, bool writeable = true);
py::array matx_array(const cv::Matx33d& m);

// ---- Properties of value classes: the setter changes a copy, which validates itself
// (T::validate(), in the core) before it replaces the object, so an object is never left invalid.

template <class T, class V>
void assign_validated(T& t, V T::*field, V value) {
  T changed = t;
  changed.*field = std::move(value);
  changed.validate();
  t = std::move(changed);
}

// A float field.
template <class T>
void def_number(py::class_<T>& cls, const char* name, double T::*field, const char* doc) {
  cls.def_property(
      name, [field](const T& t) { return t.*field; },
      [field](T& t, double v) { assign_validated(t, field, v); }, doc);
}

// A vector field of D numbers, read as a read-only float64 array (assign the whole vector).
template <class T, int D>
void def_vector(py::class_<T>& cls, const char* name, Eigen::Matrix<double, D, 1> T::*field,
                const std::string& who, const char* doc) {
  cls.def_property(
      name, [field](const T& t) { return vector_array<D>(t.*field, false); },
      [field, full = who + ": " + name](T& t, const py::object& v) {
        assign_validated(t, field, vector_of<D>(v, full, false));
      },
      doc);
}

}  // namespace sightline::python::convert
