// sightline.harris: numpy in, numpy out. Arguments are converted by convert.hpp: the image is
// viewed in place where a (pointer, row stride) view describes it (else copied once), `out` is
// always written in place.
#include <stdexcept>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sightline/backend.hpp"
#include "sightline/harris.hpp"
#include "sightline/parameters.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

py::array harris_py(const py::object& img, int block_size, double k, const std::string& border,
                    const py::object& roi, const std::string& backend, const py::object& out) {
  const std::string who = "harris";
  const convert::Image src = convert::image_of(img, CV_8UC1, who, "img");
  HarrisOptions options;
  options.block_size = block_size;
  options.k = k;
  options.border = convert::border_of(border, who);
  options.roi = convert::roi_of(roi, who);
  options.backend = convert::backend_of(backend, who);

  // The output's shape, when the ROI lies inside the image; otherwise the library rejects the call
  // before it looks at dst, so nothing is allocated for a bogus ROI.
  const int width = src.mat.cols, height = src.mat.rows;
  const Rect r = options.roi.value_or(Rect{0, 0, width, height});
  const bool roi_inside =
      !r.empty() && r.x >= 0 && r.y >= 0 && r.x <= width - r.width && r.y <= height - r.height;
  py::array result;
  cv::Mat dst;
  if (roi_inside) {
    const py::object target =
        out.is_none() ? py::object(py::array_t<float>({static_cast<py::ssize_t>(r.height),
                                                       static_cast<py::ssize_t>(r.width)}))
                      : out;
    const convert::Image written =
        convert::output_of(target, CV_32FC1, r.height, r.width, who, "out");
    if (convert::overlaps(src.mat, written.mat))
      throw Error("harris: out must not share memory with img");
    result = written.array;
    dst = written.mat;
  }

  const GrayView src_view = src.gray();
  const FloatImageView dst_view{dst.ptr<float>(), static_cast<std::ptrdiff_t>(dst.step[0]),
                                dst.cols, dst.rows};
  {
    py::gil_scoped_release release;
    if (options.backend == Backend::OpenCL && roi_inside) {
      // The input goes to the device by Mat::copyTo(UMat), which reads exactly the view's pixels.
      // Not by handing the library the Mat: it calls Mat::getUMat, which in OpenCV 4.6 treats a
      // Mat over foreign memory as rows * stride bytes (past the end of a view like a[:, 3:40])
      // and, for an unaligned pointer, writes the buffer back on release (a crash on read-only
      // memory, heap corruption past a padded view's end). The result is downloaded into the
      // header over the numpy output.
      cv::UMat src_device;
      src.mat.copyTo(src_device);
      cv::Mat dst_mat = dst;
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
      "harris", &harris_py, py::arg("img"), py::arg("block_size") = HarrisOptions{}.block_size,
      py::arg("k") = HarrisOptions{}.k,
      py::arg("border") =
          std::string(kBorderNames[static_cast<std::size_t>(HarrisOptions{}.border)]),
      py::arg("roi") = py::none(), py::arg("backend") = "auto", py::kw_only(),
      py::arg("out") = py::none(),
      R"doc(harris(img, block_size=3, k=0.04, border="reflect101", roi=None, backend="auto", *, out=None) -> numpy.ndarray

The Harris corner response R = det M - k (trace M)^2 of an 8-bit grey image (reference paper,
eqs. 1-2), scaled like cv2.cornerHarris(img, block_size, 3, k, border), and bit-identical on every
backend and SIMD target.

img         2-D uint8 array (H, W). Any positive row stride with unit column stride is viewed in
            place (e.g. a[10:50, 5:70]); other layouts (Fortran order, a[:, ::2], a[::-1]) are
            copied once (C order) first.
block_size  odd window size, 3..15.
k           the Harris parameter; any finite value.
border      "reflect101" (cv2.BORDER_DEFAULT), "replicate" or "reflect".
roi         None, or (x, y, width, height): compute only there; equals the full response cropped
            (pixels outside the ROI still feed it, as in the full image).
backend     "auto" (OpenCL on a GPU, else SIMD), "scalar", "simd" or "opencl".
out         optional float32 (h, w) array with unit column stride to write the result into
            (never copied: another layout is a ValueError).

Returns a new float32 array (H, W), or (height, width) with a ROI (or `out`). The GIL is released
while it computes.

Raises TypeError when img or out is not a 2-D array of the right dtype; ValueError
(sightline.Error) for an empty image, a bad block size, a non-finite k, an unknown border or
backend name, a ROI outside the image or an `out` that cannot be written in place; sightline.BackendUnavailableError
(a RuntimeError) when the requested backend does not work on this machine.)doc");
}

}  // namespace sightline::python
