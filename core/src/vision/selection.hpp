// Selection's internals (selection.cpp) for the Tracker: its option checks, the selection into a
// reused list with a strength hint, and the pass fused with Harris.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "sightline/features.hpp"
#include "sightline/harris.hpp"

namespace sightline::detail {

// The option checks of select_features() (those that need no frame), naming `caller`, so that the
// Tracker checks its options where it is made.
void check_feature_options(const FeatureOptions& o, const char* caller);

// A caller's expectation, from frame to frame, of how strong the weakest pick will be. With one, a
// CPU selection first lists only the candidates at least that strong (an absolute threshold, raised
// above min_strength); when max_features of them are picked, these are exactly the full selection's
// picks (the greedy picks, strongest first, never reached a weaker candidate, and every candidate
// at least that strong was listed), else it selects again from every candidate. Each call updates
// the hint from its own picks.
struct SelectionHint {
  double strength = 0;     // 0: no expectation (the first frame, or picks that never complete)
  bool completed = false;  // whether the last call's picks completed at its hint
};

// select_features() into `picks` (the same picks; its memory reused from call to call), first at
// `hint`'s strength when one is given (the same picks either way).
void select_features_into(const cv::Mat& response, const FeatureOptions& options,
                          std::vector<Feature>& picks, SelectionHint* hint = nullptr);

// harris_for_selection(frame, response, harris) then select_features_into(response, features,
// picks, hint): the same response bits and picks, with the SIMD backend's candidate pass fused into
// the Harris strips, each strip passing over its rows while they are still in the caches. Another
// backend, or an ROI for Harris, runs the two calls. harris_ms, when given: the milliseconds of
// Harris with the fused candidate pass (the finish, and a second pass where a hint fails, follow).
void harris_and_select_into(const cv::Mat& frame, const HarrisOptions& harris,
                            const FeatureOptions& features, cv::Mat& response,
                            std::vector<Feature>& picks, SelectionHint* hint = nullptr,
                            double* harris_ms = nullptr);

}  // namespace sightline::detail
