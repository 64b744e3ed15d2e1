// OpenCL C sources embedded at build time (cmake/embed_opencl.cmake), one string per
// kernels/opencl/*.cl.
#pragma once

namespace sightline::opencl::sources {
extern const char* const harris;
extern const char* const correlation;
extern const char* const selection;
}  // namespace sightline::opencl::sources
