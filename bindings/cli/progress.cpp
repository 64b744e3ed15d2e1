#include "progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace sightline::cli {

Progress::Progress(bool quiet) : quiet_(quiet), terminal_(isatty(fileno(stderr)) != 0) {}

void Progress::operator()(const sim::FlightProgress& p) {
  if (quiet_) return;
  const double now = clock_.ms() / 1000;
  const double fps = p.frame > 0 && now > 0 ? p.frame / now : 0;
  char line[512];
  std::snprintf(line, sizeof line, "frame %5d  t %6.2f s  %5.1f fps  %s", p.frame, p.time, fps,
                p.message.c_str());
  if (terminal_) {
    if (p.event || now - last_ > 0.1) {
      std::fprintf(stderr, "\r\033[K%s", line);
      if (p.event) std::fprintf(stderr, "\n");
      last_ = now;
    }
  } else if (p.event || p.frame == 0 || p.time >= next_time_) {
    std::fprintf(stderr, "%s\n", line);
    if (p.time >= next_time_) next_time_ = std::floor(p.time / 5 + 1) * 5;
  }
}

void Progress::finish() const {
  if (!quiet_ && terminal_) std::fprintf(stderr, "\n");
}

}  // namespace sightline::cli
