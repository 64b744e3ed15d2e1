// The OpenCL device the OpenCL backend runs on, and the cache of built kernels (through cv::ocl).
#pragma once

#include <cstddef>
#include <string>

#include <opencv2/core/ocl.hpp>

namespace sightline::opencl {

// The device is chosen once: OpenCV's default context when it has a device (OPENCV_OPENCL_DEVICE is
// honoured, GPUs first), else the first device of any type (PoCL's CPU device on a machine without
// a GPU), whose context is then bound as OpenCV's current one on each thread that uses the backend,
// so that UMats allocated there live on it. A device without float64 support cannot run the
// kernels.
bool available();
std::string unavailable_reason();  // "" when available
std::string device_description();  // throws sightline::Error when unavailable
bool device_is_gpu();
const cv::ocl::Device& device();  // throws sightline::Error when unavailable

// While alive, our context is OpenCV's current one on this thread and OpenCV's OpenCL use is on;
// the caller's use-OpenCL setting comes back afterwards. Throws sightline::Error when the backend
// is unavailable.
class Activation {
 public:
  Activation();
  ~Activation();
  Activation(const Activation&) = delete;
  Activation& operator=(const Activation&) = delete;

 private:
  bool previous_use_ = false;
};

// The kernel `name` of the embedded program `program` (an OpenCL C source) built with `options`
// (always with FP_CONTRACT OFF in the source and no relaxed-math options). Programs are built once
// per option string and cached; a build failure is a sightline::Error carrying the build log.
cv::ocl::Kernel kernel(const char* program, const char* source, const char* name,
                       const std::string& options);

// Runs a 2-D kernel over width x height items (rounded up to the work-group), waits for it, and
// turns a failed launch into a sightline::Error naming the kernel.
void run_2d(cv::ocl::Kernel& kernel, const char* name, int width, int height);

// Runs a kernel over `global` items in groups of `local` ones (global a multiple of local in each
// of the `dims` dimensions), waits for it, and turns a failed launch into a sightline::Error. On
// PoCL before 7.0 one launch runs at a time, process-wide (its cache of loaded kernels races
// otherwise).
void run(cv::ocl::Kernel& kernel, const char* name, int dims, const std::size_t* global,
         const std::size_t* local);

}  // namespace sightline::opencl
