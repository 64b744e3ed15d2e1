#include "opencl/runtime.hpp"

#include <charconv>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string_view>
#include <tuple>
#include <vector>

#include "sightline/types.hpp"

namespace sightline::opencl {
namespace {

struct State {
  bool ok = false;
  std::string reason;
  bool owns_context = false;     // true when OpenCV had no default device and we made the context
  bool serial_launches = false;  // see launches_must_be_serial
  cv::ocl::Context context;
  cv::ocl::Device device;
};

// PoCL before 7.0 (Debian 12 ships 3.1) keeps the loaded work-group function of each kernel, local
// size and grid width in a cache, and when a kernel completes it releases the first entry with that
// kernel and local size, whichever grid width it was loaded for. So when one thread's kernel
// completes while another thread loads a wider variant of the same kernel, the new entry is
// released in its place and PoCL aborts the process (common.c: "found->ref_count > 0"). PoCL 7.0
// fixed it (commit c9ac4c0, "fix dlhandle cache"). With only one of our kernels in flight at a time
// the entry released is always the one just fetched. Nothing is lost on PoCL's CPU device, which
// already runs each kernel on every core.
bool launches_must_be_serial(const cv::ocl::Device& device) {
  if (device.version().find("PoCL") == std::string::npos) return false;
  const std::string driver = device.driverVersion();  // "3.1+debian"
  int major = 0;
  std::from_chars(driver.data(), driver.data() + driver.size(), major);  // unparsable: 0, serial
  return major < 7;
}

std::string type_name(int type) {
  if (type & cv::ocl::Device::TYPE_GPU) return "GPU";
  if (type & cv::ocl::Device::TYPE_CPU) return "CPU";
  if (type & cv::ocl::Device::TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

// Whether any platform lists a device of this type (asking without creating contexts, so that
// OpenCV logs no "device not found" errors for types the machine lacks).
bool has_device_of_type(int type) {
  std::vector<cv::ocl::PlatformInfo> platforms;
  cv::ocl::getPlatfomsInfo(platforms);
  for (const cv::ocl::PlatformInfo& platform : platforms) {
    for (int i = 0; i < platform.deviceNumber(); ++i) {
      cv::ocl::Device device;
      platform.getDevice(device, i);
      if (device.type() & type) return true;
    }
  }
  return false;
}

State initialise() {
  State s;
  try {
    if (!cv::ocl::haveOpenCL()) {
      s.reason = "no OpenCL runtime or platform found (install an ICD such as pocl-opencl-icd)";
      return s;
    }
    const char* configured = std::getenv("OPENCV_OPENCL_DEVICE");
    if (configured != nullptr && std::string_view(configured) == "disabled") {
      s.reason = "OpenCL is disabled by OPENCV_OPENCL_DEVICE=disabled";
      return s;
    }
    // OpenCV's default context honours OPENCV_OPENCL_DEVICE and otherwise looks for a GPU only (and
    // logs an error when there is none), so ask it only when it can succeed. Reading OpenCV's
    // use-OpenCL flag makes that default context, so it is read (and restored) only then too.
    const bool ask_default = (configured != nullptr && *configured != '\0') ||
                             has_device_of_type(cv::ocl::Device::TYPE_GPU);
    struct Restore {
      bool active = false, use = false;
      ~Restore() {
        if (active) cv::ocl::setUseOpenCL(use);
      }
    } restore;
    if (ask_default) {
      restore.use = cv::ocl::useOpenCL();
      restore.active = true;
      cv::ocl::setUseOpenCL(true);
    }
    if (ask_default && cv::ocl::useOpenCL() && !cv::ocl::Context::getDefault().empty() &&
        cv::ocl::Context::getDefault().ndevices() > 0) {
      s.context = cv::ocl::Context::getDefault();
      s.device = cv::ocl::Device::getDefault();
    } else {
      // OpenCV's default context looks only for GPUs (and found none): take the first CPU or
      // accelerator device that a platform lists, PoCL's CPU device included.
      for (const char* config : {":CPU:", ":ACCELERATOR:"}) {
        if (!has_device_of_type(config[1] == 'C' ? cv::ocl::Device::TYPE_CPU
                                                 : cv::ocl::Device::TYPE_ACCELERATOR)) {
          continue;
        }
        cv::ocl::Context c = cv::ocl::Context::create(config);
        if (!c.empty() && c.ndevices() > 0) {
          s.context = c;
          s.device = c.device(0);
          s.owns_context = true;
          break;
        }
      }
      if (s.context.empty()) {
        s.reason = "OpenCL platforms exist but OpenCV could not create a context on any device";
        return s;
      }
    }
    if (s.device.doubleFPConfig() == 0) {
      s.reason = "OpenCL device '" + s.device.name() + "' has no float64 support (cl_khr_fp64)";
      return s;
    }
    s.serial_launches = launches_must_be_serial(s.device);
    s.ok = true;
  } catch (const cv::Exception& e) {
    s.reason = std::string("OpenCV failed to initialise OpenCL: ") + e.what();
  }
  return s;
}

const State& state() {
  static const State s = initialise();
  return s;
}

}  // namespace

bool available() { return state().ok; }

std::string unavailable_reason() { return state().ok ? std::string() : state().reason; }

std::string device_description() {
  const State& s = state();
  if (!s.ok) throw Error("OpenCL backend unavailable: " + s.reason);
  return s.device.name() + " (" + s.device.vendorName() + ", " + type_name(s.device.type()) + ", " +
         s.device.version() + ")";
}

bool device_is_gpu() { return state().ok && (state().device.type() & cv::ocl::Device::TYPE_GPU); }

const cv::ocl::Device& device() {
  const State& s = state();
  if (!s.ok) throw Error("OpenCL backend unavailable: " + s.reason);
  return s.device;
}

namespace {
thread_local int activation_depth = 0;  // nested activations leave the outermost one in charge
}

Activation::Activation() {
  const State& s = state();
  if (!s.ok) throw Error("OpenCL backend unavailable: " + s.reason);
  if (activation_depth++ > 0) return;
  // Without a default device of OpenCV's own the flag reads false, and reading it would make OpenCV
  // try (and log) its GPU search again: take it as false.
  previous_use_ = s.owns_context ? false : cv::ocl::useOpenCL();
  cv::ocl::setUseOpenCL(true);
  // Every thread gets its own execution context (our context and device, a queue of its own) the
  // first time it runs a kernel, bound here rather than by OpenCV's lazy per-thread initialisation:
  // threads calling at once must not race to set up the default one. A thread already bound to
  // our context (OpenCV's default, when it is ours) keeps its binding.
  cv::ocl::OpenCLExecutionContext& current = cv::ocl::OpenCLExecutionContext::getCurrentRef();
  if (current.empty() || current.getContext().ptr() != s.context.ptr()) {
    cv::ocl::OpenCLExecutionContext::create(s.context, s.device).bind();
  }
}

Activation::~Activation() {
  if (--activation_depth == 0) cv::ocl::setUseOpenCL(previous_use_);
}

cv::ocl::Kernel kernel(const char* program, const char* source, const char* name,
                       const std::string& options) {
  const Activation active;
  static std::mutex mutex;
  static std::map<std::tuple<std::string, std::string, std::string>, cv::ocl::Program> programs;
  std::lock_guard lock(mutex);
  auto key = std::make_tuple(std::string(program), std::string(name), options);
  auto it = programs.find(key);
  if (it == programs.end()) {
    const cv::ocl::ProgramSource src("sightline", program, source, "");
    cv::String log;
    cv::ocl::Context context = state().context;
    cv::ocl::Program prog = context.getProg(src, options, log);
    if (prog.ptr() == nullptr) {
      throw Error(std::string("OpenCL build of kernels/opencl/") + program + ".cl failed on '" +
                  state().device.name() + "' with options '" + options + "': " + log);
    }
    it = programs.emplace(std::move(key), prog).first;
  }
  cv::ocl::Kernel k(name, it->second);
  if (k.empty()) {
    throw Error(std::string("OpenCL kernel '") + name + "' not found in kernels/opencl/" + program +
                ".cl");
  }
  return k;
}

void run_2d(cv::ocl::Kernel& k, const char* name, int width, int height) {
  if (width <= 0 || height <= 0) return;
  const bool gpu = device_is_gpu();
  std::size_t local[2] = {gpu ? 16u : 64u, gpu ? 16u : 4u};
  std::size_t global[2] = {(static_cast<std::size_t>(width) + local[0] - 1) / local[0] * local[0],
                           (static_cast<std::size_t>(height) + local[1] - 1) / local[1] * local[1]};
  run(k, name, 2, global, local);
}

void run(cv::ocl::Kernel& k, const char* name, int dims, const std::size_t* global,
         const std::size_t* local) {
  static std::mutex launch;
  std::unique_lock<std::mutex> serial;
  if (state().serial_launches) serial = std::unique_lock(launch);
  // cv::ocl::Kernel::run takes non-const arrays that it only reads.
  if (!k.run(dims, const_cast<std::size_t*>(global), const_cast<std::size_t*>(local), true)) {
    throw Error(std::string("OpenCL kernel '") + name + "' failed to run on '" +
                state().device.name() + "'");
  }
}

}  // namespace sightline::opencl
