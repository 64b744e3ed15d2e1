// Shared declarations of the Python bindings: one bind_* function per part of the library, and the
// exceptions they raise besides the library's own.
#pragma once

#include <stdexcept>

#include <pybind11/pybind11.h>

namespace sightline::python {

// A requested backend (or the OpenCL device) does not work on this machine, or the environment
// configures it wrongly. Raised in Python as sightline.BackendUnavailableError, a RuntimeError.
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void bind_backend(pybind11::module_& m);
void bind_harris(pybind11::module_& m);
void bind_tracking(pybind11::module_& m);
void bind_geometry(pybind11::module_& m);
void bind_mapping(pybind11::module_& m);
void bind_guidance(pybind11::module_& m);
void bind_sim(pybind11::module_& m);
void bind_replay(pybind11::module_& m);
void bind_pipeline(pybind11::module_& m);
void bind_cli(pybind11::module_& m);

}  // namespace sightline::python
