// The progress line `fly` and `replay` print: rewritten in place on a terminal, plain lines (at
// events and every 5 seconds of flight time) otherwise.
#pragma once

#include "sightline/sim/flight.hpp"
#include "sightline/stopwatch.hpp"

namespace sightline::cli {

class Progress {
 public:
  explicit Progress(bool quiet);
  void operator()(const sim::FlightProgress& p);
  void finish() const;

 private:
  bool quiet_, terminal_;
  Stopwatch clock_;
  double last_ = -1, next_time_ = 0;
};

}  // namespace sightline::cli
