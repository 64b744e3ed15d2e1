// The closed-loop simulator (sightline/sim/flight.hpp, scenario.hpp) behind sightline.simulate and
// sightline.scenario (sightline/simulate.py turns the Python forms into YAML text and overrides).
//
// A flight runs for seconds to minutes, so the GIL is released while it flies and taken back only
// to report progress, about every half second and at mode changes; that is also when Ctrl-C is
// noticed. ScenarioError is a sightline::Error, which module.cpp already turns into ValueError.
#include <chrono>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sightline/backend.hpp"
#include "sightline/sim/flight.hpp"
#include "sightline/sim/scenario.hpp"
#include "sightline/types.hpp"

namespace py = pybind11;

namespace sightline::python {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::milliseconds kProgressInterval{500};

// Thrown through sim::fly to stop the flight when the callback raised or Ctrl-C was pressed; the
// Python error itself waits in Reporter::error until the GIL is held again.
struct FlightStopped {};

// Calls the Python callback (when there is one) and checks for signals, each at most every
// kProgressInterval of wall time and at every mode change. Runs on the flying thread, GIL released.
class Reporter {
 public:
  explicit Reporter(py::object callback) : callback_(std::move(callback)) {}

  void operator()(const sim::FlightProgress& p) {
    const Clock::time_point now = Clock::now();
    if (!p.event && p.frame != 0 && now - last_ < kProgressInterval) return;
    last_ = now;
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!callback_.is_none()) {
        py::dict d;
        d["frame"] = p.frame;
        d["time"] = p.time;
        const double wall_s = std::chrono::duration<double>(now - start_).count();
        d["fps"] = p.fps > 0 ? p.fps : wall_s > 0 ? p.frame / wall_s : 0.0;
        d["avoiding"] = p.avoiding;
        d["message"] = p.message;
        d["event"] = p.event;
        callback_(d);
      }
    } catch (py::error_already_set&) {
      error_ = std::current_exception();
      throw FlightStopped{};
    }
  }

  [[noreturn]] void rethrow() const { std::rethrow_exception(error_); }

 private:
  py::object callback_;
  Clock::time_point start_ = Clock::now(), last_{};
  std::exception_ptr error_;
};

sim::Scenario parsed(const std::string& yaml_text, const std::string& source,
                     const std::vector<std::string>& overrides, const std::string& base_dir) {
  return sim::parse_scenario(yaml_text, source, overrides, base_dir);
}

std::string simulate(const std::string& yaml_text, const std::string& source,
                     const std::vector<std::string>& overrides, const std::string& base_dir,
                     const std::optional<std::string>& out_dir, const std::string& backend,
                     int threads, bool video, const py::object& progress) {
  if (threads < 0) throw Error("simulate: threads must be >= 0, got " + std::to_string(threads));
  const sim::Scenario scenario = parsed(yaml_text, source, overrides, base_dir);
  Reporter reporter(progress);
  sim::FlightOptions options;
  options.backend = convert::backend_of(backend, "simulate");
  options.threads = threads;
  if (out_dir) options.out_dir = *out_dir;
  options.video = video;
  options.progress = [&reporter](const sim::FlightProgress& p) { reporter(p); };
  try {
    py::gil_scoped_release release;
    return sim::fly(scenario, options).json;
  } catch (const FlightStopped&) {
    reporter.rethrow();  // the GIL is held again here
  }
}

}  // namespace

void bind_sim(py::module_& m) {
  m.def(
      "_simulate", &simulate, py::arg("yaml_text"), py::arg("source"), py::arg("overrides"),
      py::arg("base_dir"), py::arg("out_dir"), py::arg("backend"), py::arg("threads"),
      py::arg("video"), py::arg("progress"),
      R"doc(_simulate(yaml_text: str, source: str, overrides: list[str], base_dir: str, out_dir: str | None, backend: str, threads: int, video: bool, progress: Callable[[dict], None] | None) -> str

Flies the scenario given as YAML text (named `source` in errors; relative paths against base_dir)
with "key.path=value" overrides and returns summary.json's text; with out_dir it writes the run's
files there. The GIL is released while flying; progress (a dict: frame, time, fps, avoiding,
message, event) is called about every 0.5 s and at mode changes. Use sightline.simulate().)doc");

  m.def(
      "_scenario_json",
      [](const std::string& yaml_text, const std::string& source,
         const std::vector<std::string>& overrides, const std::string& base_dir) {
        return sim::scenario_to_json(parsed(yaml_text, source, overrides, base_dir));
      },
      py::arg("yaml_text"), py::arg("source"), py::arg("overrides"), py::arg("base_dir"),
      R"doc(_scenario_json(yaml_text: str, source: str, overrides: list[str], base_dir: str) -> str

The scenario as JSON (every key, in the file's units) after the overrides. Use sightline.scenario().)doc");
}

}  // namespace sightline::python
