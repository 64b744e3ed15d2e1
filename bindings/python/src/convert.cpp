// The bindings' argument conversion (convert.hpp): the one place where Python objects become
// library types and where messages get their "who: argument" prefix.
#include "convert.hpp"

#include <climits>
#include <cmath>
#include <cstring>

#include "bindings.hpp"

namespace sightline::python::convert {

// ---- Words for messages.

std::string type_name(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

std::string describe_array(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>() + " with shape " +
         py::str(a.attr("shape")).cast<std::string>();
}

std::string describe(const py::handle& obj) {
  if (py::isinstance<py::array>(obj)) return describe_array(py::reinterpret_borrow<py::array>(obj));
  return type_name(obj);
}

std::string repr_of(const py::handle& obj) { return py::repr(obj).cast<std::string>(); }

std::string number(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

// ---- The caller's name.

Error with_caller(const Error& e, std::string_view who) {
  const std::string_view message = e.what();
  const std::string prefix = std::string(who) + ": ";
  if (message.substr(0, prefix.size()) == prefix) return e;
  return Error(prefix + std::string(message));
}

// ---- Scalars and names.

void require_finite(double v, const std::string& name) {
  if (!std::isfinite(v)) throw Error(name + " must be finite, got " + number(v));
}

void require_positive(double v, const std::string& name) {
  if (!(v > 0) || !std::isfinite(v))
    throw Error(name + " must be positive and finite, got " + number(v));
}

namespace {

bool is_text(const py::handle& obj) {
  return py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj);
}

// A sequence (not a string) of `count` items, else a TypeError saying what was wanted.
py::sequence sequence_of(const py::object& obj, std::size_t count, const std::string& name,
                         const std::string& wanted) {
  if (!py::isinstance<py::sequence>(obj) || is_text(obj) || py::len(obj) != count)
    throw py::type_error(name + " must be " + wanted + ", got " + repr_of(obj));
  return obj.cast<py::sequence>();
}

}  // namespace

int int_of(const py::handle& obj, const std::string& name, const std::string& wanted) {
  long long value = 0;
  if (PyObject* index = PyNumber_Index(obj.ptr())) {
    value = PyLong_AsLongLong(index);
    Py_DECREF(index);
    if (value == -1 && PyErr_Occurred()) {
      PyErr_Clear();
      throw Error(name + " must fit in an int, got " + repr_of(obj));
    }
  } else {
    PyErr_Clear();
    // A float with an integral value (OpenCV hands out float pixels): 2.0 is a pixel, 2.5 is not.
    const bool real = PyFloat_Check(obj.ptr()) ||
                      py::isinstance(obj, py::module_::import("numpy").attr("floating"));
    if (!real) {
      throw py::type_error(name + " must be " + wanted + ", got " + repr_of(obj));
    }
    const double v = PyFloat_AsDouble(obj.ptr());
    if (!std::isfinite(v) || v != std::floor(v))
      throw Error(name + " must be an integer, got " + repr_of(obj));
    if (v < INT_MIN || v > INT_MAX) throw Error(name + " must fit in an int, got " + repr_of(obj));
    value = static_cast<long long>(v);
  }
  if (value < INT_MIN || value > INT_MAX)
    throw Error(name + " must fit in an int, got " + repr_of(obj));
  return static_cast<int>(value);
}

std::vector<int> ints_of(const py::object& obj, std::size_t count, const std::string& name,
                         const std::string& wanted) {
  const py::sequence seq = sequence_of(obj, count, name, wanted);
  std::vector<int> v(count);
  for (std::size_t i = 0; i < count; ++i) {
    const py::object item = seq[i];
    try {
      v[i] = int_of(item, name, wanted);
    } catch (const py::type_error&) {
      throw py::type_error(name + " must be " + wanted + ", got " + repr_of(obj));
    } catch (const Error&) {
      throw Error(name + " values must be integers that fit in an int, got " + repr_of(obj));
    }
  }
  return v;
}

std::optional<Rect> roi_of(const py::object& obj, const std::string& who) {
  if (obj.is_none()) return std::nullopt;
  const std::vector<int> v =
      ints_of(obj, 4, who + ": roi", "None or a sequence (x, y, width, height) of 4 ints");
  return Rect{v[0], v[1], v[2], v[3]};
}

cv::Point int_pair_of(const py::object& obj, const std::string& name) {
  const std::vector<int> v = ints_of(obj, 2, name, "None or a pair (x, y) of ints");
  return {v[0], v[1]};
}

cv::Point2d real_pair_of(const py::object& obj, const std::string& name) {
  const std::string wanted = "None or a pair (x, y) of numbers";
  const py::sequence seq = sequence_of(obj, 2, name, wanted);
  double v[2];
  for (int i = 0; i < 2; ++i) {
    const py::object item = seq[i];
    v[i] = is_text(item) ? -1.0 : PyFloat_AsDouble(item.ptr());
    if (is_text(item) || (v[i] == -1.0 && PyErr_Occurred())) {
      PyErr_Clear();
      throw py::type_error(name + " must be " + wanted + ", got " + repr_of(obj));
    }
  }
  return {v[0], v[1]};
}

Backend backend_of(const std::string& name, const std::string& who) {
  const Backend requested = calling(who, [&] { return parse_backend(name); });
  try {
    return resolve_backend(requested);
  } catch (const Error& e) {
    throw BackendUnavailable(with_caller(e, who).what());
  }
}

Border border_of(const std::string& name, const std::string& who) {
  return calling(who, [&] { return parse_border(name); });
}

// ---- Numbers, vectors and rows.

namespace {

// obj as a numpy array of an integer or float dtype; TypeError otherwise.
py::array numeric_array(const py::object& obj, const std::string& name, const std::string& wanted) {
  py::object a;
  if (py::isinstance<py::array>(obj)) {
    a = obj;
  } else if (!obj.is_none() && !is_text(obj)) {
    a = py::array::ensure(obj);  // a null handle when numpy cannot read it (ragged lists)
  }
  if (!a) throw py::type_error(name + " must be " + wanted + ", got " + type_name(obj));
  const auto array = py::reinterpret_borrow<py::array>(a);
  const char kind = array.dtype().kind();
  // Float arrays pass here: integers_of() refuses them, pixels_of() takes integral values.
  if (kind != 'i' && kind != 'u' && kind != 'f') {
    throw py::type_error(name + " must be " + wanted + ", got " + describe(obj) +
                         (py::isinstance<py::array>(obj) ? "" : " of " + describe_array(array)));
  }
  return array;
}

}  // namespace

py::array_t<double> reals_of(const py::object& obj, const std::string& name,
                             const std::string& wanted) {
  const py::array array = numeric_array(obj, name, wanted);
  auto copy = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!copy) throw py::error_already_set();
  return copy;
}

py::array_t<long long> integers_of(const py::object& obj, const std::string& name,
                                   const std::string& wanted) {
  // numpy reads [] as float64; an empty list is no integers whatever its dtype.
  if (py::isinstance<py::list>(obj) && py::len(obj) == 0) return py::array_t<long long>(0);
  const py::array array = numeric_array(obj, name, wanted);
  if (array.dtype().kind() == 'f') {
    throw py::type_error(name + " must be " + wanted + ", got " + describe(obj) +
                         (py::isinstance<py::array>(obj) ? "" : " of " + describe_array(array)));
  }
  auto copy = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!copy) throw py::error_already_set();
  return copy;
}

Eigen::Matrix3d matrix3_of(const py::object& obj, const std::string& name) {
  const auto a = reals_of(obj, name, "a 3x3 array-like of numbers");
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw Error(name + " must have shape (3, 3), got " + describe_array(a));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = a.data()[3 * r + c];
  if (!m.allFinite()) throw Error(name + " must be finite: it has a non-finite element");
  return m;
}

py::array_t<double> row_array_of(const py::object& obj, int d, const std::string& name,
                                 bool* single) {
  const std::string ds = std::to_string(d);
  const std::string wanted = single ? "an (N, " + ds + ") or (" + ds + ",) array-like of numbers"
                                    : "an (N, " + ds + ") array-like of numbers";
  const auto a = reals_of(obj, name, wanted);
  if (single) *single = false;
  if (a.size() == 0) return py::array_t<double>(std::vector<py::ssize_t>{0, d});
  if (single && a.ndim() == 1 && a.shape(0) == d) {
    *single = true;
  } else if (a.ndim() != 2 || a.shape(1) != d) {
    throw Error(name + " must have shape (N, " + ds + ")" + (single ? " or (" + ds + ",)" : "") +
                ", got " + describe_array(a));
  }
  return a;
}

void require_finite_rows(const double* p, py::ssize_t n, int d, const std::string& name,
                         bool one_vector) {
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k) {
      if (std::isfinite(p[d * i + k])) continue;
      std::string row = "(";
      for (int j = 0; j < d; ++j) {
        if (j) row += ", ";
        row += number(p[d * i + j]);
      }
      throw Error(name + (one_vector ? "" : " row " + std::to_string(i)) + " must be finite, got " +
                  row + ")");
    }
  }
}

namespace {

// The (N, 2) x, y columns of a point array of shape (N, 2), (N, 1, 2) or (N, 3) (or, with
// `single`, (2,) or (3,)), as a flat list of pairs; `values` is the array already converted.
template <class Array>
py::ssize_t point_rows(const Array& a, const std::string& name, bool* single, py::ssize_t* step) {
  if (single) *single = false;
  if (a.size() == 0) return 0;
  const bool one = single && a.ndim() == 1 && (a.shape(0) == 2 || a.shape(0) == 3);
  const bool rows = a.ndim() == 2 && (a.shape(1) == 2 || a.shape(1) == 3);
  const bool opencv = a.ndim() == 3 && a.shape(1) == 1 && a.shape(2) == 2;
  if (!one && !rows && !opencv) {
    throw Error(name + " must have shape (N, 2), (N, 1, 2) or (N, 3) (x, y[, ignored])" +
                std::string(single ? " or be one (x, y)" : "") + ", got " + describe_array(a));
  }
  if (one) {
    *single = true;
    *step = a.shape(0);
    return 1;
  }
  *step = opencv ? 2 : a.shape(1);
  return a.shape(0);
}

}  // namespace

std::vector<cv::Point2d> points_of(const py::object& obj, const std::string& name, bool* single,
                                   bool finite) {
  const std::string wanted = "an (N, 2) array-like of numbers (x, y)";
  const auto a = reals_of(obj, name, wanted);
  py::ssize_t step = 2;
  const py::ssize_t n = point_rows(a, name, single, &step);
  std::vector<cv::Point2d> points(static_cast<std::size_t>(n));
  const double* p = a.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    points[static_cast<std::size_t>(i)] = {p[step * i], p[step * i + 1]};
    if (finite && !(std::isfinite(p[step * i]) && std::isfinite(p[step * i + 1]))) {
      throw Error(name + ((single && *single) ? "" : " row " + std::to_string(i)) +
                  " must be finite, got (" + number(p[step * i]) + ", " + number(p[step * i + 1]) +
                  ")");
    }
  }
  return points;
}

std::vector<cv::Point> pixels_of(const py::object& obj, const std::string& name) {
  const std::string wanted = "an (N, 2) array-like of ints (x, y)";
  // numpy reads [] as float64; an empty list is no positions whatever its dtype.
  if (py::isinstance<py::list>(obj) && py::len(obj) == 0) return {};
  const py::array raw = numeric_array(obj, name, wanted);
  py::ssize_t step = 2;
  const py::ssize_t n = point_rows(raw, name, nullptr, &step);
  std::vector<cv::Point> pixels(static_cast<std::size_t>(n));
  // Only the x, y columns must be integers: (N, 3) rows carry a strength.
  const auto pixel = [&](double v, py::ssize_t row) {
    if (!std::isfinite(v) || v != std::floor(v))
      throw Error(name + " must be integers, got " + number(v) + " in row " + std::to_string(row));
    if (v < INT_MIN || v > INT_MAX)
      throw Error(name + " values must fit in an int, got " + number(v) + " in row " +
                  std::to_string(row));
    return static_cast<int>(v);
  };
  if (raw.dtype().kind() == 'f') {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
    if (!a) throw py::error_already_set();
    for (py::ssize_t i = 0; i < n; ++i)
      pixels[static_cast<std::size_t>(i)] = {pixel(a.data()[step * i], i),
                                             pixel(a.data()[step * i + 1], i)};
    return pixels;
  }
  const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(raw);
  if (!a) throw py::error_already_set();
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      const long long v = a.data()[step * i + k];
      if (v < INT_MIN || v > INT_MAX) {
        throw Error(name + " values must fit in an int, got " + std::to_string(v) + " in row " +
                    std::to_string(i));
      }
    }
    pixels[static_cast<std::size_t>(i)] = {static_cast<int>(a.data()[step * i]),
                                           static_cast<int>(a.data()[step * i + 1])};
  }
  return pixels;
}

std::vector<Cylinder> cylinders_of(const py::object& obj, const std::string& name) {
  if (!py::isinstance<py::sequence>(obj) || is_text(obj))
    throw py::type_error(name + " must be a sequence of sightline.Cylinder, got " + type_name(obj));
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

// ---- Frames.

GrayView Image::gray() const {
  return {mat.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(mat.step[0]), mat.cols, mat.rows};
}

namespace {

const char* dtype_name(int cv_type) { return cv_type == CV_8UC1 ? "uint8" : "float32"; }

bool dtype_matches(const py::array& a, int cv_type) {
  return cv_type == CV_8UC1 ? py::isinstance<py::array_t<std::uint8_t>>(a)
                            : py::isinstance<py::array_t<float>>(a);
}

// The row step in bytes when (pointer, row step) with unit column stride describes `a`, aligned
// to its elements; none otherwise.
std::optional<py::ssize_t> row_step(const py::array& a) {
  const auto item = a.itemsize();
  const py::ssize_t rows = a.shape(0), cols = a.shape(1);
  if (cols > 1 && a.strides(1) != item) return std::nullopt;
  if (rows > 1 && a.strides(0) < cols * item) return std::nullopt;
  // A single row's stride is irrelevant (numpy may report anything there).
  const py::ssize_t step = rows > 1 ? a.strides(0) : cols * item;
  if (reinterpret_cast<std::uintptr_t>(a.data()) % static_cast<std::uintptr_t>(item) != 0 ||
      step % item != 0)
    return std::nullopt;
  return step;
}

py::array checked_2d(const py::object& obj, int cv_type, const std::string& name) {
  const std::string wanted = std::string("a 2-D ") + dtype_name(cv_type) + " numpy array";
  if (!py::isinstance<py::array>(obj))
    throw py::type_error(name + " must be " + wanted + ", got " + type_name(obj));
  const auto a = py::reinterpret_borrow<py::array>(obj);
  if (a.ndim() != 2 || !dtype_matches(a, cv_type))
    throw py::type_error(name + " must be " + wanted + ", got " + describe_array(a));
  if (a.shape(0) > INT_MAX || a.shape(1) > INT_MAX)
    throw Error(name + " is too large, got " + describe_array(a));
  return a;
}

cv::Mat header(const py::array& a, int cv_type, py::ssize_t step) {
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), cv_type,
                 const_cast<void*>(a.data()), static_cast<std::size_t>(step));
}

}  // namespace

Image image_of(const py::object& obj, int cv_type, const std::string& who, const char* what) {
  const std::string name = who + ": " + what;
  Image image{checked_2d(obj, cv_type, name), {}};
  if (image.array.size() == 0) throw Error(name + " is empty, got " + describe_array(image.array));
  std::optional<py::ssize_t> step = row_step(image.array);
  if (!step) {
    // No view describes it (Fortran order, strided or reversed columns, reversed or overlapping
    // rows): one C-order copy, rather than an error.
    image.array = py::array::ensure(image.array, py::array::c_style);
    if (!image.array) throw py::error_already_set();
    step = row_step(image.array);
  }
  image.mat = header(image.array, cv_type, *step);
  return image;
}

Image output_of(const py::object& obj, int cv_type, int rows, int cols, const std::string& who,
                const char* what) {
  const std::string name = who + ": " + what;
  Image image{checked_2d(obj, cv_type, name), {}};
  if (image.array.shape(0) != rows || image.array.shape(1) != cols) {
    throw Error(name + " must have shape (" + std::to_string(rows) + ", " + std::to_string(cols) +
                "), got " + describe_array(image.array));
  }
  if (!image.array.writeable()) throw Error(name + " is read-only");
  const std::optional<py::ssize_t> step = row_step(image.array);
  if (!step) {
    throw Error(name + " must have unit column stride and positive, non-overlapping rows to be " +
                "written in place, got strides " +
                py::str(image.array.attr("strides")).cast<std::string>());
  }
  image.mat = header(image.array, cv_type, *step);
  return image;
}

bool overlaps(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return false;
  const auto begin_a = reinterpret_cast<std::uintptr_t>(a.data);
  const auto begin_b = reinterpret_cast<std::uintptr_t>(b.data);
  const auto end_a = begin_a + (a.rows - 1) * a.step[0] + a.cols * a.elemSize();
  const auto end_b = begin_b + (b.rows - 1) * b.step[0] + b.cols * b.elemSize();
  return begin_a < end_b && begin_b < end_a;
}

// ---- Results.

py::array read_only(py::array a) {
  a.attr("flags").attr("writeable") = false;
  return a;
}

py::array matrix_array(const Eigen::Matrix3d& m, bool writeable) {
  py::array_t<double> out({py::ssize_t{3}, py::ssize_t{3}});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.mutable_data()[3 * r + c] = m(r, c);
  return writeable ? py::array(out) : read_only(out);
}

py::array matx_array(const cv::Matx33d& m) {
  py::array_t<double> out({py::ssize_t{3}, py::ssize_t{3}});
  std::memcpy(out.mutable_data(), m.val, sizeof m.val);
  return out;
}

}  // namespace sightline::python::convert
