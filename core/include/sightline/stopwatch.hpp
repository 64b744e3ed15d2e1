// Wall-clock time of a stage, for reports only: no result may depend on it (a run is a pure
// function of its inputs; only timing figures read the clock).
#pragma once

#include <chrono>

namespace sightline {

class Stopwatch {
 public:
  using Clock = std::chrono::steady_clock;

  Stopwatch() noexcept : start_(Clock::now()) {}
  // Milliseconds since construction or the last lap().
  double ms() const noexcept {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }
  // ms(), then starts again from now.
  double lap() noexcept {
    const Clock::time_point now = Clock::now();
    const double elapsed = std::chrono::duration<double, std::milli>(now - start_).count();
    start_ = now;
    return elapsed;
  }

 private:
  Clock::time_point start_;
};

}  // namespace sightline
