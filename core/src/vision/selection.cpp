// Feature selection: argument checks, the candidate pass on the chosen backend
// (fallback/selection.hpp), then the shared finish every backend goes through: thresholds, epipole
// weighting, partial sort, greedy suppression.
#include "sightline/features.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <span>
#include <string>
#include <type_traits>
#include <utility>

#include "fallback/selection.hpp"
#include "kernels/simd/selection_simd.hpp"
#include "parallel.hpp"
#include "sightline/backend.hpp"
#include "sightline/stopwatch.hpp"
#include "vision/harris.hpp"
#include "vision/selection.hpp"
#ifdef SIGHTLINE_HAVE_OPENCL
#include "opencl/runtime.hpp"
#include "vision/selection_opencl.hpp"
#endif

namespace sightline {
namespace {

namespace kernel = selection_kernel;

const std::string kWho = "select_features: ";

// The checks of the options alone; `who` ends in ": ".
void check_values(const FeatureOptions& o, const std::string& who) {
  if (o.max_features < 0)
    throw Error(who + "max_features must be >= 0, got " + std::to_string(o.max_features));
  if (o.min_distance < 1)
    throw Error(who + "min_distance must be >= 1, got " + std::to_string(o.min_distance));
  if (o.margin < 0) throw Error(who + "margin must be >= 0, got " + std::to_string(o.margin));
  if (!std::isfinite(o.min_strength))
    throw Error(who + "min_strength must be finite, got " + std::to_string(o.min_strength));
  if (!(o.min_relative_strength >= 0 && o.min_relative_strength <= 1))
    throw Error(who + "min_relative_strength must be in [0, 1], got " +
                std::to_string(o.min_relative_strength));
  if (!(o.epipole_weight >= 0 && o.epipole_weight <= 1))
    throw Error(who + "epipole_weight must be in [0, 1], got " + std::to_string(o.epipole_weight));
  if (o.epipole && !(std::isfinite(o.epipole->x) && std::isfinite(o.epipole->y)))
    throw Error(who + "epipole must be finite, got (" + std::to_string(o.epipole->x) + ", " +
                std::to_string(o.epipole->y) + ")");
}

void check_options(const FeatureOptions& o, int type, int cols, int rows) {
  const std::string& who = kWho;
  if (cols <= 0 || rows <= 0) throw Error(who + "response is empty");
  if (type != CV_32FC1)
    throw Error(who + "response must be CV_32FC1, got " + cv::typeToString(type));
  check_values(o, who);
  if (o.roi && (o.roi->empty() || o.roi->x < 0 || o.roi->y < 0 || o.roi->x > cols - o.roi->width ||
                o.roi->y > rows - o.roi->height)) {
    throw Error(who + "roi (x=" + std::to_string(o.roi->x) + ", y=" + std::to_string(o.roi->y) +
                ", width=" + std::to_string(o.roi->width) +
                ", height=" + std::to_string(o.roi->height) + ") is empty or not inside the " +
                std::to_string(cols) + "x" + std::to_string(rows) + " response");
  }
}

// The region where features may be chosen: the ROI (or the image) less the margin; empty when none.
Rect selection_area(const FeatureOptions& o, int cols, int rows) {
  const Rect area = o.roi.value_or(Rect{0, 0, cols, rows});
  const int x0 = std::max(area.x, o.margin), y0 = std::max(area.y, o.margin);
  const int x1 = std::min(area.x + area.width, cols - o.margin);
  const int y1 = std::min(area.y + area.height, rows - o.margin);
  if (o.max_features == 0 || x0 >= x1 || y0 >= y1) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

// The first non-finite value in row-major order, for the error message.
[[noreturn]] void throw_non_finite(const cv::Mat& response) {
  for (int y = 0; y < response.rows; ++y) {
    const float* row = response.ptr<float>(y);
    for (int x = 0; x < response.cols; ++x) {
      if (!std::isfinite(row[x])) {
        throw Error(kWho + "response contains NaN or infinite values (" + std::to_string(row[x]) +
                    " at x=" + std::to_string(x) + ", y=" + std::to_string(y) + ")");
      }
    }
  }
  throw Error(kWho + "response contains NaN or infinite values");
}

// Candidates (unweighted values) as arrays with a common stride in 4-byte elements: 1 for a
// kernel's buffer, 3 for a vector of Feature.
struct CandidateSpan {
  const std::int32_t* x = nullptr;
  const std::int32_t* y = nullptr;
  const float* value = nullptr;
  std::size_t count = 0;
  std::size_t stride = 1;
};

static_assert(sizeof(Feature) == 3 * sizeof(std::int32_t) && std::is_standard_layout_v<Feature>);

CandidateSpan span_of(const std::vector<Feature>& list) {
  if (list.empty()) return {};
  return {&list[0].x, &list[0].y, &list[0].strength, list.size(), 3};
}

// The pass's outcome over the whole response: candidates in row-major order, as spans to be read
// one after the other (into the kernel's own buffer with one strip, else copies in `owned`). Kept
// per calling thread and refilled by each call: its vectors only grow, so that selection frame
// after frame allocates nothing.
struct Pass {
  std::vector<CandidateSpan> spans;
  std::vector<std::vector<Feature>> owned;   // with strips: slot k's candidates, of rows rows_of[k]
  std::vector<std::pair<int, int>> rows_of;  // [first, last) of the rows each slot's strip passed
  std::vector<kernel::StripResult> result_of;
  std::vector<int> order;
  std::size_t bound = 0;  // the most candidates the pass could have found (its buffers' size)
  double peak = 0;
  bool finite = true;
  void clear() {
    spans.clear();
    peak = 0;
    finite = true;
  }
};

kernel::FloatView view_of(const cv::Mat& m) {
  return {m.ptr<float>(), static_cast<std::ptrdiff_t>(m.step), m.cols, m.rows};
}

// A strip's candidate arrays (the kernel's three, each of `capacity` elements) at `base`, which
// holds candidate_bytes(capacity) bytes, aligned to 64.
std::size_t candidate_stride(std::size_t capacity) { return (capacity + 15) / 16 * 16; }
std::size_t candidate_bytes(std::size_t capacity) {
  return 3 * candidate_stride(capacity) * sizeof(std::int32_t);
}
kernel::CandidateBuffer candidate_arrays(void* base, std::size_t capacity) {
  const std::size_t stride = candidate_stride(capacity);
  kernel::CandidateBuffer buffer;
  buffer.x = static_cast<std::int32_t*>(base);
  buffer.y = buffer.x + stride;
  buffer.value = reinterpret_cast<float*>(buffer.y + stride);
  return buffer;
}

// The candidate arrays a strip of rows [begin, end) needs, its kernel's slack included.
std::size_t strip_capacity(Rect area, int begin, int end) {
  const int area_rows = std::max(0, std::min(end, area.y + area.height) - std::max(begin, area.y));
  return kernel::max_candidates(area.width, area_rows) + kernel::kBufferSlack;
}

// A strip's candidate arrays in the calling thread's scratch (reused by its next strip, so the
// candidates are copied out).
struct StripBuffers {
  kernel::CandidateBuffer buffer;
  explicit StripBuffers(std::size_t capacity)
      : buffer(candidate_arrays(detail::thread_scratch(candidate_bytes(capacity)), capacity)) {}
};

// Rows per strip at least: a strip's cost is a few microseconds per 32 rows of 640 pixels.
constexpr int kMinStripRows = 32;

// The pass over one strip on the calling thread, its candidates left in the thread's scratch.
void single_strip(Pass& pass, const kernel::StripResult& r, const kernel::CandidateBuffer& b) {
  pass.spans.push_back({b.x, b.y, b.value, r.count, 1});
  pass.peak = r.peak;
  pass.finite = r.finite;
}

// The strips of a pass that several threads run: each strip's candidates, which its thread's
// scratch holds only until that thread's next strip, are copied into the next of the pass's lists,
// and the lists then read in row order. `lists` of them are used at most, each holding at most
// `room` candidates: the lists then keep their memory from call to call and never grow again.
class StripLists {
 public:
  StripLists(Pass& pass, std::size_t lists, std::size_t room) : pass_(pass), room_(room) {
    pass.clear();
    if (pass.owned.size() < lists) pass.owned.resize(lists);
    pass.rows_of.resize(lists);
    pass.result_of.resize(lists);
  }
  // The pass over rows [begin, end) (any thread).
  void keep(int begin, int end, const kernel::StripResult& r, const kernel::CandidateBuffer& b) {
    std::size_t slot = 0;
    {
      const std::lock_guard lock(mutex_);
      slot = used_++;
    }
    std::vector<Feature>& list = pass_.owned[slot];
    list.reserve(room_);
    list.resize(r.count);
    for (std::size_t i = 0; i < r.count; ++i) list[i] = {b.x[i], b.y[i], b.value[i]};
    pass_.rows_of[slot] = {begin, end};
    pass_.result_of[slot] = r;
  }
  // The rows of the strips kept so far, in row order (once every running strip is kept).
  std::span<const int> in_row_order() {
    pass_.order.resize(used_);
    for (std::size_t k = 0; k < used_; ++k) pass_.order[k] = static_cast<int>(k);
    std::sort(pass_.order.begin(), pass_.order.end(),
              [&](int a, int b) { return pass_.rows_of[a].first < pass_.rows_of[b].first; });
    return pass_.order;
  }
  std::pair<int, int> rows(int k) const { return pass_.rows_of[static_cast<std::size_t>(k)]; }
  // After every strip: the pass's spans in row order, its peak and finiteness.
  void merge() {
    float peak = 0;
    for (const int k : in_row_order()) {
      pass_.finite = pass_.finite && pass_.result_of[k].finite;
      peak = std::max(peak, pass_.result_of[k].peak);
      pass_.spans.push_back(span_of(pass_.owned[k]));
    }
    pass_.peak = peak;
  }

 private:
  Pass& pass_;
  std::size_t room_;
  std::mutex mutex_;
  std::size_t used_ = 0;
};

void cpu_pass(Backend backend, const cv::Mat& response, Rect area,
              const kernel::Thresholds& thresholds, Pass& pass) {
  const kernel::FloatView view = view_of(response);
  const auto run = [&](int begin, int end, const kernel::CandidateBuffer& buffer) {
    return backend == Backend::Scalar
               ? kernel::candidates_reference(view, area, begin, end, thresholds, buffer)
               : kernel::simd::candidates(view, area, begin, end, thresholds, buffer);
  };
  pass.clear();
  pass.bound = strip_capacity(area, 0, response.rows);
  // The scalar reference is the plain specification: one strip on the calling thread, as is any
  // pass on one thread; its candidates stay in the calling thread's scratch.
  if (backend == Backend::Scalar || num_threads() == 1) {
    const StripBuffers b(pass.bound);
    single_strip(pass, run(0, response.rows, b.buffer), b.buffer);
    return;
  }
  const int strips = detail::strip_count(response.rows, kMinStripRows);
  // Room for any strip of this partition, whichever list takes it.
  StripLists lists(pass, static_cast<std::size_t>(strips),
                   strip_capacity(area, 0, (response.rows + strips - 1) / strips));
  detail::parallel_strips_of(response.rows, strips, [&](int begin, int end) {
    const StripBuffers b(strip_capacity(area, begin, end));
    lists.keep(begin, end, run(begin, end, b.buffer), b.buffer);
  });
  lists.merge();
}

// The candidate pass of one Harris strip of rows [begin, end), fused with it: Harris reports each
// row it writes, and the rows whose neighbours the strip writes itself (all but its first and last
// row, except at the image's top and bottom: rows [first, last)) are passed in runs of kFusedRows,
// each while its rows are still in the caches. The runs make one strip of the pass: the peak so
// far, as an absolute threshold, gives each run the floor that a single strip would have at its
// rows (max(m, r p) = max(max(m, r p'), r p'') for the peaks p' before the run and p'' in it, p =
// max of both: products by r >= 0 round monotonically), so the list is a single strip's over
// [first, last).
constexpr int kFusedRows = 16;

class FusedStrip {
 public:
  FusedStrip(kernel::FloatView response, Rect area, const kernel::Thresholds& thresholds, int begin,
             int end, kernel::CandidateBuffer buffer)
      : response_(response),
        area_(area),
        thresholds_(thresholds),
        buffer_(buffer),
        first_(begin == 0 ? 0 : begin + 1),
        last_(end == response.height ? end : std::max(end - 1, first_)),
        next_(first_) {}

  harris_kernel::simd::RowsWritten listener() { return {&FusedStrip::written, this}; }
  int first() const { return first_; }
  int last() const { return last_; }
  const kernel::StripResult& result() const { return result_; }

 private:
  static void written(void* self, int done) noexcept {
    static_cast<FusedStrip*>(self)->rows_written(done);
  }
  void rows_written(int done) noexcept {
    // Row y can be passed once row y + 1 is written (or y is the image's last row).
    const int ready = std::min(done == response_.height ? done : done - 1, last_);
    if (ready - next_ >= kFusedRows || (ready == last_ && ready > next_)) pass_to(ready);
  }
  void pass_to(int y) noexcept {
    const kernel::Thresholds raised{
        std::max(thresholds_.min_strength,
                 thresholds_.relative * static_cast<double>(result_.peak)),
        thresholds_.relative};
    const kernel::CandidateBuffer at{buffer_.x + result_.count, buffer_.y + result_.count,
                                     buffer_.value + result_.count};
    const kernel::StripResult r = kernel::simd::candidates(response_, area_, next_, y, raised, at);
    result_.count += r.count;
    result_.peak = std::max(result_.peak, r.peak);
    result_.finite = result_.finite && r.finite;
    next_ = y;
  }

  kernel::FloatView response_;
  Rect area_;
  kernel::Thresholds thresholds_;
  kernel::CandidateBuffer buffer_;
  int first_, last_, next_;
  kernel::StripResult result_;
};

// Harris's strips (`job`, which writes `response`) with the candidate pass fused into them: the
// same pass as cpu_pass over the response (a pass of other strips: the same picks,
// fallback/selection.hpp). The rows beside another strip's are passed after all strips, in strips
// of their own.
void fused_pass(const harris_kernel::simd::Job& job, const cv::Mat& response, Rect area,
                const kernel::Thresholds& thresholds, Pass& pass) {
  const kernel::FloatView view = view_of(response);
  const std::size_t harris_bytes = (harris_kernel::simd::workspace_bytes(job) + 63) / 64 * 64;
  // One fused strip: its pass's result and candidates (in the thread's scratch).
  const auto strip = [&](int begin, int end) {
    const std::size_t capacity = strip_capacity(area, begin, end);
    char* scratch =
        static_cast<char*>(detail::thread_scratch(harris_bytes + candidate_bytes(capacity)));
    const kernel::CandidateBuffer buffer = candidate_arrays(scratch + harris_bytes, capacity);
    FusedStrip fused(view, area, thresholds, begin, end, buffer);
    harris_kernel::simd::response_rows(job, begin, end, scratch, fused.listener());
    return std::pair{fused, buffer};
  };
  pass.clear();
  pass.bound = strip_capacity(area, 0, response.rows);
  const int rows = response.rows;
  // A strip of Harris recomputes block_size - 1 rows of warm-up (as harris() splits them).
  const int strips = detail::strip_count(rows, kMinStripRows);
  if (strips == 1) {
    const auto [fused, buffer] = strip(0, rows);
    single_strip(pass, fused.result(), buffer);
    return;
  }
  // The strips' lists and, between each two strips, the two rows on their boundary.
  StripLists lists(pass, 2 * static_cast<std::size_t>(strips) - 1,
                   strip_capacity(area, 0, (rows + strips - 1) / strips));
  detail::parallel_strips_of(rows, strips, [&](int begin, int end) {
    const auto [fused, buffer] = strip(begin, end);
    lists.keep(fused.first(), fused.last(), fused.result(), buffer);
  });
  int next = 0;  // every row before it has been passed
  const auto pass_rows = [&](int begin, int end) {
    if (begin >= end) return;
    const StripBuffers b(strip_capacity(area, begin, end));
    lists.keep(begin, end, kernel::simd::candidates(view, area, begin, end, thresholds, b.buffer),
               b.buffer);
  };
  for (const int k :
       lists.in_row_order()) {  // keep() appends lists; the order is refreshed by merge()
    pass_rows(next, lists.rows(k).first);
    next = std::max(next, lists.rows(k).second);
  }
  pass_rows(next, rows);
  lists.merge();
}

// Strongest first, then row-major: the key of a candidate with float strength s >= 0 at list index
// i (row-major) is (~bits(s) << 32) | i, so that keys sort ascending in the order of the picks.
std::uint64_t pick_key(float strength, std::size_t index) {
  return (static_cast<std::uint64_t>(~std::bit_cast<std::uint32_t>(strength)) << 32) | index;
}

// Greedy picks with a grid of cells at least min_distance wide: a pick can only conflict with picks
// in the 3 x 3 cells around it. Cells hold linked lists of picks (head per cell, next per pick).
class Suppression {
 public:
  // Starts over, in the memory of earlier calls. candidates: how many will be offered at most (the
  // picks cannot outnumber them).
  void reset(int cols, int rows, int min_distance, int max_features, std::size_t candidates) {
    distance_ = min_distance;
    picked_.clear();
    next_.clear();
    // Cells need be no smaller than min_distance, and no larger than the image (a spacing wider
    // than the image admits one pick whatever the cell); bigger cells keep the grid small
    // (min_distance 1). 64-bit sizes: min_distance may be up to INT_MAX.
    const long long side = std::max(cols, rows);
    long long cell = std::min<long long>(min_distance, side);
    const long long limit = std::max<long long>(16384, 16LL * max_features);
    const auto cells = [&](long long c) { return ((cols + c - 1) / c) * ((rows + c - 1) / c); };
    while (cell < side && cells(cell) > limit) cell = std::min(2 * cell, side);
    cell_ = static_cast<int>(cell);
    grid_w_ = static_cast<int>((cols + cell - 1) / cell);
    grid_h_ = static_cast<int>((rows + cell - 1) / cell);
    head_.assign(static_cast<std::size_t>(grid_w_) * grid_h_, -1);
    // candidates is the pass's bound, not its count: the memory does not grow with the frame's
    // content.
    const std::size_t most = std::min(static_cast<std::size_t>(max_features), candidates);
    picked_.reserve(most);
    next_.reserve(most);
  }

  // Picks c unless it lies within min_distance of an earlier pick.
  bool offer(const Feature& c) {
    const int gx = c.x / cell_, gy = c.y / cell_;
    for (int ny = std::max(0, gy - 1); ny <= std::min(grid_h_ - 1, gy + 1); ++ny)
      for (int nx = std::max(0, gx - 1); nx <= std::min(grid_w_ - 1, gx + 1); ++nx)
        for (int i = head_[static_cast<std::size_t>(ny) * grid_w_ + nx]; i >= 0;
             i = next_[static_cast<std::size_t>(i)]) {
          const Feature& p = picked_[static_cast<std::size_t>(i)];
          if (std::max(std::abs(p.x - c.x), std::abs(p.y - c.y)) <= distance_) return false;
        }
    int& head = head_[static_cast<std::size_t>(gy) * grid_w_ + gx];
    next_.push_back(head);
    head = static_cast<int>(picked_.size());
    picked_.push_back(c);
    return true;
  }

  std::size_t size() const { return picked_.size(); }
  const std::vector<Feature>& picked() const { return picked_; }

 private:
  int distance_ = 1, cell_ = 1, grid_w_ = 0, grid_h_ = 0;
  std::vector<int> head_, next_;
  std::vector<Feature> picked_;
};

// The shared finish: relative threshold, epipole weighting, then the greedy picks in key order,
// sorting only as far as the picks reach (partial selection of chunks that double in size).
void finish(const Pass& pass, const FeatureOptions& o, int cols, int rows,
            std::vector<Feature>& out) {
  const double d_max = [&] {
    if (!o.epipole) return 1.0;
    double m = 0;
    for (double cx : {0.0, cols - 1.0})
      for (double cy : {0.0, rows - 1.0})
        m = std::max(m, std::hypot(cx - o.epipole->x, cy - o.epipole->y));
    return std::max(m, 1.0);
  }();
  const bool weighted_by_epipole = o.epipole && o.epipole_weight != 0;
  const auto weight = [&](int x, int y) {
    const double d = std::hypot(x - o.epipole->x, y - o.epipole->y);
    return (1.0 - o.epipole_weight) + o.epipole_weight * d / d_max;
  };
  // The threshold applies to the weighted strength; the relative one to the frame's unweighted
  // peak.
  const double threshold = std::max({o.min_strength, o.min_relative_strength * pass.peak, 0.0});

  // Reused per calling thread: a textured frame has some ten thousand candidates, and fresh
  // vectors of that size cost page faults on every call.
  // (References taken once: every access of a thread_local in a shared library is a call.)
  thread_local std::vector<Feature> kept_storage;
  thread_local std::vector<std::uint64_t> keys_storage;
  std::vector<Feature>& kept = kept_storage;
  std::vector<std::uint64_t>& keys = keys_storage;
  std::size_t total = 0;
  for (const CandidateSpan& span : pass.spans) total += span.count;
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(kWho + "more than 2^32 candidates (" + std::to_string(total) + ")");
  }
  // Room for the most candidates the pass could find, once: a busier frame then needs no more.
  if (kept.capacity() < pass.bound) {
    kept.reserve(pass.bound);
    keys.reserve(pass.bound);
  }
  kept.resize(total);
  keys.resize(total);
  std::size_t n = 0;
  // Without weighting a candidate (v > 0) is kept iff (double)v >= threshold, i.e. v >= the least
  // float not below it: written whole and kept by advancing n, without a branch.
  const float floor = kernel::candidate_floor(threshold);
  for (const CandidateSpan& span : pass.spans) {
    for (std::size_t i = 0, k = 0; i < span.count; ++i, k += span.stride) {
      const float v = span.value[k];
      const int x = span.x[k], y = span.y[k];
      if (!weighted_by_epipole) {
        kept[n] = {x, y, v};
        keys[n] = pick_key(v, n);
        n += v >= floor;
        continue;
      }
      if (v < threshold) continue;
      const double weighted = v * weight(x, y);
      if (weighted < threshold || !(weighted > 0)) continue;
      kept[n] = {x, y, static_cast<float>(weighted)};
      keys[n] = pick_key(kept[n].strength, n);
      ++n;
    }
  }
  kept.resize(n);
  keys.resize(n);

  thread_local Suppression picks_storage;
  Suppression& picks = picks_storage;
  picks.reset(cols, rows, o.min_distance, o.max_features, std::max(pass.bound, kept.size()));
  const std::size_t wanted = static_cast<std::size_t>(o.max_features);
  // The suppression skips some candidates (a quarter or so of the strongest, on natural frames);
  // more chunks, each twice the last, follow when the picks are not complete.
  std::size_t chunk = wanted + wanted / 2 + 32;
  std::size_t sorted = 0;
  for (std::size_t i = 0; i < keys.size() && picks.size() < wanted; ++i) {
    if (i == sorted) {
      const auto first = keys.begin() + static_cast<std::ptrdiff_t>(sorted);
      if (keys.size() - sorted <= chunk + chunk / 2) {
        std::sort(first, keys.end());
        sorted = keys.size();
      } else {
        const auto last = first + static_cast<std::ptrdiff_t>(chunk);
        std::nth_element(first, last, keys.end());
        std::sort(first, last);
        sorted += chunk;
        chunk *= 2;
      }
    }
    picks.offer(kept[static_cast<std::size_t>(keys[i] & 0xffffffffu)]);
  }
  out.assign(picks.picked().begin(), picks.picked().end());
}

// The hint for the next frame: a margin below this selection's weakest pick, when its picks
// completed. The margin trades the first pass's candidates against the frames whose picks do not
// complete at the hint and are selected again (the picks are the same either way). In the default
// flight
// (`sightline fly`, 1721 top-ups; counted once with a temporary counter): 0.5 lists 671 candidates
// a top-up and completes 99.4% of them, 0.8 lists 381 and completes 99.2%, 0.9 lists 325 and
// completes 98.5%.
constexpr double kHintMargin = 0.8;
void update_hint(detail::SelectionHint& hint, const std::vector<Feature>& picks,
                 const FeatureOptions& o) {
  const bool complete =
      o.max_features > 0 && picks.size() == static_cast<std::size_t>(o.max_features);
  // Picks come strongest first: the last is the weakest.
  hint.strength = complete ? kHintMargin * picks.back().strength : 0.0;
}

// The Harris job whose strips run the first candidate pass of a selection (fused_pass), and how
// long that took.
struct FusedHarris {
  const harris_kernel::simd::Job& job;
  double ms = 0;
};

// fused: the first pass runs fused with Harris, which writes the response then; later passes read
// it.
void select_cpu(Backend backend, const cv::Mat& response, const FeatureOptions& o,
                std::vector<Feature>& out, detail::SelectionHint* hint,
                FusedHarris* fused = nullptr) {
  const Rect area = selection_area(o, response.cols, response.rows);
  thread_local Pass pass_storage;
  Pass& pass = pass_storage;
  const auto select = [&](const FeatureOptions& with) {
    out.clear();
    const kernel::Thresholds thresholds{with.min_strength, with.min_relative_strength};
    if (fused) {
      const Stopwatch watch;
      fused_pass(fused->job, response, area, thresholds, pass);
      fused->ms = watch.ms();
      fused = nullptr;
    } else {
      cpu_pass(backend, response, area, thresholds, pass);
    }
    if (!pass.finite) throw_non_finite(response);
    if (!area.empty()) finish(pass, with, response.cols, response.rows, out);
  };
  if (hint) hint->completed = false;
  // The hint as an absolute threshold, from the first row on: the pass's floor then starts there
  // instead of rising with the peak seen so far.
  if (hint && hint->strength > std::max(o.min_strength, 0.0) && o.max_features > 0 &&
      !area.empty()) {
    FeatureOptions raised = o;
    raised.min_strength = hint->strength;
    select(raised);
    hint->completed = out.size() == static_cast<std::size_t>(o.max_features);
    if (hint->completed) {
      update_hint(*hint, out, o);
      return;
    }
  }
  select(o);
  if (hint) update_hint(*hint, out, o);
}

#ifdef SIGHTLINE_HAVE_OPENCL
void select_opencl(const cv::UMat& response, const FeatureOptions& o, std::vector<Feature>& out) {
  const Rect area = selection_area(o, response.cols, response.rows);
  out.clear();
  Pass pass;
  pass.owned.emplace_back();
  const kernel::StripResult r = opencl::selection_candidates(
      response, area, kernel::candidate_floor(o.min_strength), pass.owned.back());
  pass.spans.push_back(span_of(pass.owned.back()));
  if (!r.finite) throw_non_finite(response.getMat(cv::ACCESS_READ));
  if (area.empty()) return;
  pass.peak = r.peak;
  finish(pass, o, response.cols, response.rows, out);
}

// A UMat on our device (uploading a Mat, or a UMat made before our context existed).
cv::UMat on_device(cv::InputArray response) {
  cv::UMat u;
  if (response.isUMat()) u = response.getUMat();
  if (u.empty() || u.handle(cv::ACCESS_READ) == nullptr) {
    u.release();
    response.copyTo(u);
  }
  return u;
}
#endif

}  // namespace

void detail::check_feature_options(const FeatureOptions& o, const char* caller) {
  check_values(o, std::string(caller) + ": ");
  if (o.roi && o.roi->empty()) throw Error(std::string(caller) + ": roi is empty");
}

namespace {

// Both overloads: the OpenCL backend takes the response to (or keeps it on) the device; a CPU
// backend reads it as a Mat (a UMat is mapped to the host, a Mat is used as it is).
void select_any(cv::InputArray response, const FeatureOptions& o, std::vector<Feature>& out,
                detail::SelectionHint* hint = nullptr) {
  check_options(o, response.type(), response.empty() ? 0 : response.cols(), response.rows());
  const Backend backend = resolve_backend(o.backend);
  try {
#ifdef SIGHTLINE_HAVE_OPENCL
    if (backend == Backend::OpenCL) {
      const opencl::Activation active;
      select_opencl(on_device(response), o, out);
      if (hint) *hint = {};  // the device lists every candidate: no hint
      return;
    }
#endif
    if (response.isUMat()) {
      const cv::Mat host = response.getUMat().getMat(cv::ACCESS_READ);
      select_cpu(backend, host, o, out, hint);
      return;
    }
    select_cpu(backend, response.getMat(), o, out, hint);
  } catch (const cv::Exception& e) {
    throw Error(kWho + "OpenCV error: " + e.what());
  }
}

}  // namespace

std::vector<Feature> select_features(const cv::Mat& response, const FeatureOptions& o) {
  std::vector<Feature> picks;
  select_any(response, o, picks);
  return picks;
}
std::vector<Feature> select_features(const cv::UMat& response, const FeatureOptions& o) {
  std::vector<Feature> picks;
  select_any(response, o, picks);
  return picks;
}
void detail::select_features_into(const cv::Mat& response, const FeatureOptions& o,
                                  std::vector<Feature>& picks, SelectionHint* hint) {
  select_any(response, o, picks, hint);
}

void detail::harris_and_select_into(const cv::Mat& frame, const HarrisOptions& harris,
                                    const FeatureOptions& features, cv::Mat& response,
                                    std::vector<Feature>& picks, SelectionHint* hint,
                                    double* harris_ms) {
  const Stopwatch watch;
  const auto unfused = [&] {
    detail::harris_for_selection(frame, response, harris);
    if (harris_ms) *harris_ms = watch.ms();
    select_any(response, features, picks, hint);
  };
  if (resolve_backend(features.backend) != Backend::Simd) return unfused();
  const std::optional<harris_kernel::simd::Job> job =
      detail::harris_selection_job(frame, response, harris);
  if (!job) return unfused();
  check_options(features, response.type(), response.cols, response.rows);
  FusedHarris fused{*job};
  try {
    select_cpu(Backend::Simd, response, features, picks, hint, &fused);
  } catch (const cv::Exception& e) {
    throw Error(kWho + "OpenCV error: " + e.what());
  }
  if (harris_ms) *harris_ms = fused.ms;
}

}  // namespace sightline
