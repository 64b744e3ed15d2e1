// sightline.harris: numpy in, numpy out, without copying the input.
//
// The input is viewed in place (a GrayView, or a cv::Mat header for OpenCL), so any row stride
// works; layouts that no view can describe (non-unit column stride, negative or overlapping rows)
// are a ValueError rather than a silent copy of the frame.
#include <climits>
#include <cstdint>
#include <optional>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "sightline/backend.hpp"
#include "sightline/harris.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

std::string describe_array(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>() + " with shape " +
         py::str(a.attr("shape")).cast<std::string>();
}

std::string type_name(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

std::string strides_text(const py::array& a) {
  return py::str(a.attr("strides")).cast<std::string>();
}

// A 2-D array's layout in bytes, checked so that a plain (pointer, row stride) view describes it.
struct Plane {
  void* data = nullptr;
  std::ptrdiff_t stride = 0;  // bytes between rows, >= width * item size
  int width = 0, height = 0;
};

// `what` names the argument ("img", "out"); `item` is the element size in bytes.
Plane plane_of(const py::array& a, const char* what, std::size_t item) {
  const std::string name = std::string("harris: ") + what;
  if (a.shape(0) > INT_MAX || a.shape(1) > INT_MAX) {
    throw Error(name + " is too large, got shape " + py::str(a.attr("shape")).cast<std::string>());
  }
  Plane p;
  p.height = static_cast<int>(a.shape(0));
  p.width = static_cast<int>(a.shape(1));
  p.data = const_cast<void*>(a.data());
  const std::ptrdiff_t row_bytes = static_cast<std::ptrdiff_t>(p.width * item);
  if (p.width > 1 && a.strides(1) != static_cast<py::ssize_t>(item)) {
    throw Error(name + " must have unit column stride (strides[1] == itemsize == " +
                std::to_string(item) + "), got strides " + strides_text(a) +
                "; pass numpy.ascontiguousarray(" + what + ") to copy it");
  }
  if (p.height > 1 && a.strides(0) < row_bytes) {
    throw Error(name + " rows must have a positive stride of at least " +
                std::to_string(row_bytes) +
                " bytes (no reversed or overlapping rows), got strides " + strides_text(a) +
                "; pass numpy.ascontiguousarray(" + what + ") to copy it");
  }
  // A single row's stride is irrelevant (numpy may report anything there).
  p.stride = p.height > 1 ? a.strides(0) : row_bytes;
  return p;
}

bool overlaps(const Plane& a, std::size_t a_item, const Plane& b, std::size_t b_item) {
  if (a.width == 0 || a.height == 0 || b.width == 0 || b.height == 0) return false;
  const auto begin_a = reinterpret_cast<std::uintptr_t>(a.data);
  const auto begin_b = reinterpret_cast<std::uintptr_t>(b.data);
  const auto end_a =
      begin_a + static_cast<std::uintptr_t>((a.height - 1) * a.stride) + a.width * a_item;
  const auto end_b =
      begin_b + static_cast<std::uintptr_t>((b.height - 1) * b.stride) + b.width * b_item;
  return begin_a < end_b && begin_b < end_a;
}

std::optional<Rect> parse_roi(const py::object& roi) {
  if (roi.is_none()) return std::nullopt;
  const std::string wanted =
      "harris: roi must be None or a sequence (x, y, width, height) of 4 ints, got ";
  if (!py::isinstance<py::sequence>(roi) || py::isinstance<py::str>(roi) || py::len(roi) != 4) {
    throw py::type_error(wanted + py::repr(roi).cast<std::string>());
  }
  int v[4];
  const py::sequence seq = roi.cast<py::sequence>();
  for (int i = 0; i < 4; ++i) {
    const py::object item = seq[i];
    // __index__ only: 2.5 is not a pixel coordinate.
    PyObject* index = PyNumber_Index(item.ptr());
    if (index == nullptr) {
      PyErr_Clear();
      throw py::type_error(wanted + py::repr(roi).cast<std::string>());
    }
    const long long value = PyLong_AsLongLong(index);
    Py_DECREF(index);
    if (value == -1 && PyErr_Occurred()) {
      PyErr_Clear();
      throw Error("harris: roi values must fit in an int, got " +
                  py::repr(roi).cast<std::string>());
    }
    if (value < INT_MIN || value > INT_MAX) {
      throw Error("harris: roi values must fit in an int, got " +
                  py::repr(roi).cast<std::string>());
    }
    v[i] = static_cast<int>(value);
  }
  return Rect{v[0], v[1], v[2], v[3]};
}

// The library's concrete backend for `name`; an unavailable one is a BackendUnavailable.
Backend resolved_backend(const std::string& name) {
  const Backend requested = parse_backend(name);  // an unknown name: sightline.Error (ValueError)
  try {
    return resolve_backend(requested);
  } catch (const Error& e) {
    throw BackendUnavailable(std::string("harris: ") + e.what());
  }
}

py::array harris_py(const py::object& img, int block_size, double k, const std::string& border,
                    const py::object& roi, const std::string& backend, const py::object& out) {
  if (!py::isinstance<py::array>(img)) {
    throw py::type_error("harris: img must be a 2-D uint8 numpy array, got " + type_name(img));
  }
  const py::array src_array = py::reinterpret_borrow<py::array>(img);
  if (src_array.ndim() != 2 || !py::isinstance<py::array_t<std::uint8_t>>(src_array)) {
    throw py::type_error("harris: img must be a 2-D uint8 array, got " + describe_array(src_array));
  }
  HarrisOptions options;
  options.block_size = block_size;
  options.k = k;
  options.border = parse_border(border);
  options.roi = parse_roi(roi);

  if (src_array.size() == 0) {
    throw Error("harris: img is empty, got " + describe_array(src_array));
  }
  const Plane src = plane_of(src_array, "img", 1);
  options.backend = resolved_backend(backend);

  // The output's shape, when the ROI lies inside the image; otherwise the library rejects the call
  // before it looks at dst, so nothing is allocated for a bogus ROI.
  const Rect r = options.roi.value_or(Rect{0, 0, src.width, src.height});
  const bool roi_inside = !r.empty() && r.x >= 0 && r.y >= 0 && r.x <= src.width - r.width &&
                          r.y <= src.height - r.height;
  py::array result;
  Plane dst;
  if (roi_inside) {
    if (out.is_none()) {
      result = py::array_t<float>(
          {static_cast<py::ssize_t>(r.height), static_cast<py::ssize_t>(r.width)});
    } else {
      if (!py::isinstance<py::array>(out)) {
        throw py::type_error("harris: out must be None or a 2-D float32 numpy array, got " +
                             type_name(out));
      }
      result = py::reinterpret_borrow<py::array>(out);
      if (result.ndim() != 2 || !py::isinstance<py::array_t<float>>(result)) {
        throw py::type_error("harris: out must be a 2-D float32 array, got " +
                             describe_array(result));
      }
      if (result.shape(0) != r.height || result.shape(1) != r.width) {
        throw Error("harris: out must have shape (" + std::to_string(r.height) + ", " +
                    std::to_string(r.width) + "), got " + describe_array(result));
      }
      if (!result.writeable()) throw Error("harris: out is read-only");
    }
    dst = plane_of(result, "out", sizeof(float));
    if (overlaps(src, 1, dst, sizeof(float))) {
      throw Error("harris: out must not share memory with img");
    }
  }

  const GrayView src_view{static_cast<const std::uint8_t*>(src.data), src.stride, src.width,
                          src.height};
  const FloatImageView dst_view{static_cast<float*>(dst.data), dst.stride, dst.width, dst.height};
  {
    py::gil_scoped_release release;
    if (options.backend == Backend::OpenCL && roi_inside) {
      // The input goes to the device by Mat::copyTo(UMat), which reads exactly the view's pixels.
      // Not by handing the library the Mat: it calls Mat::getUMat, which in OpenCV 4.6 treats a
      // Mat over foreign memory as rows * stride bytes (past the end of a view like a[:, 3:40])
      // and, for an unaligned pointer, writes the buffer back on release (a crash on read-only
      // memory, heap corruption past a padded view's end). The result is downloaded into a header
      // over the numpy output.
      const cv::Mat src_mat(src.height, src.width, CV_8UC1, src.data,
                            static_cast<std::size_t>(src.stride));
      cv::Mat dst_mat(dst.height, dst.width, CV_32FC1, dst.data,
                      static_cast<std::size_t>(dst.stride));
      cv::UMat src_device;
      src_mat.copyTo(src_device);
      harris(cv::InputArray(src_device), cv::OutputArray(dst_mat), options);
      if (dst_mat.data != dst.data) {
        throw std::logic_error("harris: the OpenCL result was not written into the output array");
      }
    } else {
      // Also the path for a bad ROI, whatever the backend: the library reports it before using dst.
      harris(src_view, dst_view, options);
    }
  }
  return result;
}

}  // namespace

void bind_harris(py::module_& m) {
  m.def(
      "harris", &harris_py, py::arg("img"), py::arg("block_size") = 3, py::arg("k") = 0.04,
      py::arg("border") = "reflect101", py::arg("roi") = py::none(), py::arg("backend") = "auto",
      py::kw_only(), py::arg("out") = py::none(),
      R"doc(harris(img, block_size=3, k=0.04, border="reflect101", roi=None, backend="auto", *, out=None) -> numpy.ndarray

The Harris corner response R = det M - k (trace M)^2 of an 8-bit grey image (reference paper,
eqs. 1-2), scaled like cv2.cornerHarris(img, block_size, 3, k, border), and bit-identical on every
backend and SIMD target.

img         2-D uint8 array (H, W). Any positive row stride with unit column stride is viewed in
            place (e.g. a[10:50, 5:70]); other layouts (a[:, ::2], a[::-1]) raise ValueError rather
            than being copied silently.
block_size  odd window size, 3..15.
k           the Harris parameter; any finite value.
border      "reflect101" (cv2.BORDER_DEFAULT), "replicate" or "reflect".
roi         None, or (x, y, width, height): compute only there; equals the full response cropped
            (pixels outside the ROI still feed it, as in the full image).
backend     "auto" (OpenCL on a GPU, else SIMD), "scalar", "simd" or "opencl".
out         optional float32 (h, w) array with unit column stride to write the result into.

Returns a new float32 array (H, W), or (height, width) with a ROI (or `out`). The GIL is released
while it computes.

Raises TypeError when img or out is not a 2-D array of the right dtype; ValueError
(sightline.Error) for an empty image, a bad block size, a non-finite k, an unknown border or
backend name, a ROI outside the image or an unusable layout; sightline.BackendUnavailableError
(a RuntimeError) when the requested backend does not work on this machine.)doc");
}

}  // namespace sightline::python
