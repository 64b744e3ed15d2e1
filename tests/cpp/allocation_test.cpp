// The frame call's steady state allocates nothing (issue 9): after its first frames, a Tracker's
// update() on the SIMD backend makes no heap allocation, through lost, dropped and new tracks alike
// (the scalar reference's Harris keeps whole-image intermediates per call, by design). The
// allocations are counted by interposing malloc and its kin in this executable
// (bench/allocation_counter.cpp), on every thread; the test is not built beside a sanitizer, which
// interposes them itself.
#include <cstdint>
#include <optional>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "allocation_counter.hpp"
#include "sightline/backend.hpp"
#include "sightline/parallel.hpp"
#include "sightline/tracking.hpp"
#include "test_images.hpp"

namespace sightline {
namespace {

// A textured scene panning left at 3.3 px a frame (Lanczos-interpolated, so the motion is sub-pixel
// and the refinement works), made before anything is counted.
std::vector<cv::Mat> panning_frames(int count, std::uint32_t seed) {
  const cv::Mat scene = test::make_mat(640 + 4 * count + 16, 480, test::Texture::Smooth, seed);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < count; ++i) {
    const cv::Matx23d shift(1, 0, -3.3 * i, 0, 1, 0);
    cv::Mat f;
    cv::warpAffine(scene, f, shift, cv::Size(640, 480), cv::INTER_LANCZOS4, cv::BORDER_REFLECT_101);
    frames.push_back(f);
  }
  return frames;
}

struct Counted {
  std::uint64_t allocations = 0;
  int lost = 0, dropped = 0, new_tracks = 0, live = 0;
};

// Runs the frames; counts what the last `counted` updates (and drops) allocate. Every fifth frame
// two tracks are dropped, as a later stage rejecting them would.
Counted run(const std::vector<cv::Mat>& frames, int counted, Backend backend,
            bool next_frame_buffer, std::vector<std::vector<cv::Point2d>>* positions = nullptr) {
  TrackerOptions options;
  options.tracking.backend = backend;
  Tracker tracker(options);
  Counted c;
  std::set<int> seen;
  const int first_counted = static_cast<int>(frames.size()) - counted;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    const bool counting = i >= first_counted;
    std::optional<bench::AllocationScope> scope;
    if (counting) scope.emplace();
    if (next_frame_buffer && i > 0) {
      cv::Mat& buffer = tracker.next_frame();
      frames[i].copyTo(buffer);  // the size of the frames so far: no allocation
      tracker.update(buffer);
    } else {
      tracker.update(frames[i]);
    }
    if (i % 5 == 4 && tracker.tracks().size() > 2) {
      const int ids[2] = {tracker.tracks()[0].id, tracker.tracks()[1].id};
      tracker.drop(ids);
      if (counting) c.dropped += 2;
    }
    if (counting) {
      c.allocations += scope->count();
      scope.reset();
      c.lost += static_cast<int>(tracker.lost().size());
      for (const Track& t : tracker.tracks()) c.new_tracks += seen.count(t.id) == 0 ? 1 : 0;
    }
    // Outside the counted scope: the test's own bookkeeping.
    for (const Track& t : tracker.tracks()) seen.insert(t.id);
    if (positions) {
      positions->emplace_back();
      for (const Track& t : tracker.tracks()) positions->back().push_back(t.position());
    }
    c.live = static_cast<int>(tracker.tracks().size());
  }
  return c;
}

class SteadyState : public ::testing::TestWithParam<std::tuple<Backend, int>> {};

TEST_P(SteadyState, UpdatesAllocateNothing) {
  const auto [backend, threads] = GetParam();
  const std::uint32_t seed = test::test_seed();
  SCOPED_TRACE("SIGHTLINE_TEST_SEED=" + std::to_string(seed));
  // With two threads oneTBB's task pool grows (rarely) until the scheduler has seen enough splits:
  // a longer warm-up.
  const int warm_up = threads == 1 ? 20 : 150;
  const std::vector<cv::Mat> frames = panning_frames(warm_up + 40, seed);
  set_num_threads(threads);
  const Counted c = run(frames, 40, backend, /*next_frame_buffer=*/false);
  set_num_threads(0);
  // The counted frames did real work: tracks ended (at the left edge, and dropped) and new ones
  // took their place.
  EXPECT_GT(c.live, 100);
  EXPECT_GT(c.lost, 0);
  EXPECT_GT(c.new_tracks, c.dropped / 2);
  EXPECT_EQ(c.allocations, 0u) << "allocations in 40 steady-state updates (run with "
                                  "SIGHTLINE_ALLOCATION_TRACE=1 for their call stacks)";
}

INSTANTIATE_TEST_SUITE_P(CpuBackends, SteadyState,
                         ::testing::Combine(::testing::Values(Backend::Simd),
                                            ::testing::Values(1, 2)),
                         [](const auto& info) {
                           return std::string(backend_name(std::get<0>(info.param))) + "_threads" +
                                  std::to_string(std::get<1>(info.param));
                         });

// A frame written into next_frame() is kept without a copy, and tracks exactly as a frame passed
// in.
TEST(SteadyState, NextFrameBufferTracksLikeAFramePassedIn) {
  const std::vector<cv::Mat> frames = panning_frames(40, test::test_seed());
  std::vector<std::vector<cv::Point2d>> copied, in_place;
  set_num_threads(1);
  run(frames, 20, Backend::Simd, false, &copied);
  const Counted c = run(frames, 20, Backend::Simd, true, &in_place);
  set_num_threads(0);
  ASSERT_EQ(copied.size(), in_place.size());
  for (std::size_t i = 0; i < copied.size(); ++i) {
    ASSERT_EQ(copied[i].size(), in_place[i].size()) << "frame " << i;
    for (std::size_t k = 0; k < copied[i].size(); ++k) {
      EXPECT_EQ(copied[i][k].x, in_place[i][k].x) << "frame " << i;
      EXPECT_EQ(copied[i][k].y, in_place[i][k].y) << "frame " << i;
    }
  }
  EXPECT_EQ(c.allocations, 0u);
}

// The buffer the Tracker hands out is one it does not read: filling it never changes the previous
// frame, and a copy of a Track keeps its pixels while the Tracker reuses memory.
TEST(SteadyState, ReusedMemoryNeverChangesWhatACallerHolds) {
  const std::vector<cv::Mat> frames = panning_frames(12, test::test_seed());
  Tracker tracker;
  tracker.update(frames[0]);
  ASSERT_TRUE(tracker.next_frame().size() == frames[0].size());
  tracker.next_frame().setTo(0);  // not the previous frame: the next update still tracks
  tracker.update(frames[1]);
  EXPECT_GT(tracker.tracks().size(), 100u);
  std::vector<Track> held(tracker.tracks().begin(), tracker.tracks().end());
  std::vector<cv::Mat> pixels;
  for (const Track& t : held) pixels.push_back(t.window.clone());
  for (int i = 2; i < 12; ++i) tracker.update(frames[i]);
  for (std::size_t k = 0; k < held.size(); ++k)
    EXPECT_EQ(cv::norm(held[k].window, pixels[k], cv::NORM_INF), 0) << "track " << held[k].id;
}

}  // namespace
}  // namespace sightline
