// The progress line `fly` and `replay` print: rewritten in place on a terminal, plain lines (at
// events and every 5 seconds of flight time) otherwise.
#pragma once

#include "common.hpp"
#include "sightline/sim/flight.hpp"

namespace sightline::cli {

class Progress {
 public:
  explicit Progress(bool quiet);
  void operator()(const sim::FlightProgress& p);
  void finish() const;

 private:
  double seconds() const;
  bool quiet_, terminal_;
  Clock::time_point start_ = Clock::now();
  double last_ = -1, next_time_ = 0;
};

}  // namespace sightline::cli
