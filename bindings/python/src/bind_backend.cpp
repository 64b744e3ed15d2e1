// The backend registry: which backends and SIMD targets exist, which one runs, with how many
// threads.
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "sightline/backend.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {

void bind_backend(py::module_& m) {
  m.def(
      "backends",
      [] {
        std::vector<std::string> names;
        for (Backend b : available_backends()) names.emplace_back(backend_name(b));
        return names;
      },
      R"doc(backends() -> list[str]

The concrete backends that work on this machine, in the order "scalar", "simd", "opencl".
"scalar" (the reference) and "simd" are always there; "opencl" only when OpenCV finds a usable
OpenCL device (see opencl_device()). "auto" is not listed: it resolves to "opencl" on a GPU, else
"simd".)doc");

  m.def("simd_targets", &simd_targets,
        R"doc(simd_targets() -> list[str]

The SIMD targets compiled into the library and supported by this CPU, best first
(e.g. ["avx3", "avx2", "sse4", "ssse3", "emu128"]). Every one gives the same bits.)doc");

  m.def("simd_target", &simd_target,
        R"doc(simd_target() -> str

The SIMD target the "simd" backend runs now (the best one unless forced by set_simd_target() or
the environment variable SIGHTLINE_SIMD_TARGET).)doc");

  m.def(
      "set_simd_target", [](const std::string& name) { set_simd_target(name); }, py::arg("name"),
      R"doc(set_simd_target(name: str) -> None

Forces the "simd" backend onto one of simd_targets() for the whole process; "auto" or "" restores
the best one. An unknown or unsupported name raises ValueError (sightline.Error) listing the
supported targets.)doc");

  m.def(
      "opencl_device",
      [] {
        if (!backend_available(Backend::OpenCL)) {
          throw BackendUnavailable("opencl_device: OpenCL backend unavailable: " +
                                   opencl_unavailable_reason());
        }
        return opencl_device();
      },
      R"doc(opencl_device() -> str

The OpenCL device the "opencl" backend runs on, as "<name> (<vendor>, <type>, OpenCL x.y)".
OpenCV chooses it; the environment variable OPENCV_OPENCL_DEVICE (e.g. ":CPU:" for PoCL) selects
one. Raises sightline.BackendUnavailableError (a RuntimeError) saying why when there is none.)doc");

  m.def("opencl_unavailable_reason", &opencl_unavailable_reason,
        R"doc(opencl_unavailable_reason() -> str

Why the "opencl" backend is unavailable, or "" when it is available.)doc");

  m.def(
      "set_num_threads", [](int n) { set_num_threads(n); }, py::arg("n"),
      R"doc(set_num_threads(n: int) -> None

Sets how many threads the CPU backends split their work over (row strips); 0 or a negative value
restores the default (all hardware threads). Results do not depend on it, bit for bit.)doc");

  m.def("num_threads", &num_threads,
        R"doc(num_threads() -> int

The number of threads the CPU backends use now.)doc");
}

}  // namespace sightline::python
