// Argument conversion shared by the geometry, mapping and guidance bindings: numbers, vectors and
// (N, D) arrays of float64 copied into Eigen types, and the results turned back into numpy arrays.
//
// Every message starts with the argument's full name ("project: points"): a TypeError when the
// value is not numbers at all (a string, a list of objects, a bool array), a ValueError
// (sightline.Error) when it has the wrong shape or, where asked, a NaN or infinite entry.
#pragma once

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/mapping.hpp"
#include "sightline/types.hpp"

namespace sightline::python::args {

namespace py = pybind11;

inline std::string type_name(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

inline std::string describe_array(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>() + " with shape " +
         py::str(a.attr("shape")).cast<std::string>();
}

// What an argument is, for a message: an array's dtype and shape, otherwise its type.
inline std::string describe(const py::handle& obj) {
  if (py::isinstance<py::array>(obj)) return describe_array(py::reinterpret_borrow<py::array>(obj));
  return type_name(obj);
}

// A float as Python writes it (shortest round trip: 0.1, 13.0, nan), for messages and __repr__.
inline std::string number(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

template <int D>
std::string vector_text(const Eigen::Matrix<double, D, 1>& v) {
  std::string s = "(";
  for (int i = 0; i < D; ++i) {
    if (i) s += ", ";
    s += number(v[i]);
  }
  return s + ")";
}

// A library Error with its caller's name ("WaypointFollower: ") replaced by `who`; a message
// without one ("linkage 'x' is not one of: ...") is prefixed.
inline Error renamed(const Error& e, std::string_view who) {
  std::string message = e.what();
  const std::size_t colon = message.find(": ");
  if (colon != std::string::npos && message.find(' ') > colon) message.erase(0, colon + 2);
  return Error(std::string(who) + ": " + message);
}

inline void require_finite(double v, const std::string& name) {
  if (!std::isfinite(v)) throw Error(name + " must be finite, got " + number(v));
}

inline void require_positive(double v, const std::string& name) {
  if (!(v > 0) || !std::isfinite(v))
    throw Error(name + " must be positive and finite, got " + number(v));
}

// An array-like of real numbers (numpy arrays of integer or float dtype, lists, tuples, scalars) as
// a C-contiguous float64 copy; anything else is a TypeError that says what was `wanted`.
inline py::array_t<double> reals_of(const py::object& obj, const std::string& name,
                                    const std::string& wanted) {
  py::object a;
  if (py::isinstance<py::array>(obj)) {
    a = obj;
  } else if (!obj.is_none() && !py::isinstance<py::str>(obj) && !py::isinstance<py::bytes>(obj)) {
    a = py::array::ensure(obj);  // a null handle when numpy cannot read it (ragged lists)
  }
  if (!a) throw py::type_error(name + " must be " + wanted + ", got " + type_name(obj));
  const auto array = py::reinterpret_borrow<py::array>(a);
  const char kind = array.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'f') {
    throw py::type_error(name + " must be " + wanted + ", got " + describe(obj) +
                         (py::isinstance<py::array>(obj) ? "" : " of " + describe_array(array)));
  }
  auto copy = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!copy) throw py::error_already_set();
  return copy;
}

// An array-like of integers (integer dtypes only: 2.5 is not an index) as an int64 copy.
inline py::array_t<long long> integers_of(const py::object& obj, const std::string& name,
                                          const std::string& wanted) {
  py::object a;
  // numpy reads [] as float64; an empty list is no integers whatever its dtype.
  if (py::isinstance<py::list>(obj) && py::len(obj) == 0) return py::array_t<long long>(0);
  if (py::isinstance<py::array>(obj)) {
    a = obj;
  } else if (!obj.is_none() && !py::isinstance<py::str>(obj) && !py::isinstance<py::bytes>(obj)) {
    a = py::array::ensure(obj);
  }
  if (!a) throw py::type_error(name + " must be " + wanted + ", got " + type_name(obj));
  const auto array = py::reinterpret_borrow<py::array>(a);
  const char kind = array.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::type_error(name + " must be " + wanted + ", got " + describe(obj) +
                         (py::isinstance<py::array>(obj) ? "" : " of " + describe_array(array)));
  }
  auto copy = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!copy) throw py::error_already_set();
  return copy;
}

// A vector of D numbers (shape (D,)); `finite`: NaN and infinity are a ValueError too.
template <int D>
Eigen::Matrix<double, D, 1> vector_of(const py::object& obj, const std::string& name,
                                      bool finite = true) {
  const std::string shape = "(" + std::to_string(D) + ",)";
  const auto a = reals_of(obj, name, "a sequence of " + std::to_string(D) + " numbers");
  if (a.ndim() != 1 || a.shape(0) != D)
    throw Error(name + " must have shape " + shape + ", got " + describe_array(a));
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

inline Eigen::Matrix3d matrix3_of(const py::object& obj, const std::string& name) {
  const auto a = reals_of(obj, name, "a 3x3 array-like of numbers");
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw Error(name + " must have shape (3, 3), got " + describe_array(a));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = a.data()[3 * r + c];
  if (!m.allFinite()) throw Error(name + " must be finite");
  return m;
}

// Rows of an (N, D) array-like. An empty array of any shape is N = 0. With `single` non-null, one
// vector of shape (D,) is accepted too (N = 1) and *single says which it was. `finite`: a NaN or
// infinite row is a ValueError that names it.
template <int D>
std::vector<Eigen::Matrix<double, D, 1>> rows_of(const py::object& obj, const std::string& name,
                                                 bool* single = nullptr, bool finite = true) {
  const std::string d = std::to_string(D);
  const std::string wanted = single ? "an (N, " + d + ") or (" + d + ",) array-like of numbers"
                                    : "an (N, " + d + ") array-like of numbers";
  const auto a = reals_of(obj, name, wanted);
  if (single) *single = false;
  std::vector<Eigen::Matrix<double, D, 1>> rows;
  if (a.size() == 0) return rows;
  if (single && a.ndim() == 1 && a.shape(0) == D) {
    *single = true;
  } else if (a.ndim() != 2 || a.shape(1) != D) {
    throw Error(name + " must have shape (N, " + d + ")" + (single ? " or (" + d + ",)" : "") +
                ", got " + describe_array(a));
  }
  const py::ssize_t n = a.ndim() == 1 ? 1 : a.shape(0);
  rows.resize(static_cast<std::size_t>(n));
  const double* p = a.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) rows[static_cast<std::size_t>(i)][k] = p[D * i + k];
    if (finite && !rows[static_cast<std::size_t>(i)].allFinite()) {
      throw Error(name + (a.ndim() == 1 ? "" : " row " + std::to_string(i)) +
                  " must be finite, got " + vector_text<D>(rows[static_cast<std::size_t>(i)]));
    }
  }
  return rows;
}

// Properties of value classes whose setters check what they store.

// A float field that must stay finite; `who` is the class ("Pose"), for the message.
template <class T>
void def_finite(py::class_<T>& cls, const char* name, double T::*field, const std::string& who,
                const char* doc) {
  cls.def_property(
      name, [field](const T& t) { return t.*field; },
      [field, full = who + ": " + name](T& t, double v) {
        require_finite(v, full);
        t.*field = v;
      },
      doc);
}

// A finite vector field of D numbers, read as a numpy copy (assign the whole vector to change it).
template <class T, int D>
void def_vector(py::class_<T>& cls, const char* name, Eigen::Matrix<double, D, 1> T::*field,
                const std::string& who, const char* doc) {
  cls.def_property(
      name, [field](const T& t) { return Eigen::Matrix<double, D, 1>(t.*field); },
      [field, full = who + ": " + name](T& t, const py::object& v) {
        t.*field = vector_of<D>(v, full);
      },
      doc);
}

// A sequence of sightline.Cylinder (copies).
inline std::vector<Cylinder> cylinders_of(const py::object& obj, const std::string& name) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj) ||
      py::isinstance<py::bytes>(obj)) {
    throw py::type_error(name + " must be a sequence of sightline.Cylinder, got " + type_name(obj));
  }
  const auto seq = obj.cast<py::sequence>();
  std::vector<Cylinder> out;
  out.reserve(seq.size());
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const py::object item = seq[i];
    if (!py::isinstance<Cylinder>(item)) {
      throw py::type_error(name + "[" + std::to_string(i) + "] must be a sightline.Cylinder, got " +
                           type_name(item));
    }
    out.push_back(item.cast<Cylinder>());
  }
  return out;
}

// Results: numpy copies.

template <int D>
py::object vector_array(const Eigen::Matrix<double, D, 1>& v) {
  return py::cast(Eigen::Matrix<double, D, 1>(v));
}

template <int D>
py::array_t<double> rows_array(const std::vector<Eigen::Matrix<double, D, 1>>& rows) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(D)});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < D; ++k) p[D * i + k] = rows[i][k];
  return out;
}

inline py::array_t<double> matx_array(const cv::Matx33d& m) {
  py::array_t<double> out({py::ssize_t{3}, py::ssize_t{3}});
  double* p = out.mutable_data();
  for (int i = 0; i < 9; ++i) p[i] = m.val[i];
  return out;
}

}  // namespace sightline::python::args
