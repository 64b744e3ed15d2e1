// Feature selection (reference paper, II.C): the strongest corners of a Harris response, spread
// out.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/backend.hpp"
#include "sightline/types.hpp"

namespace sightline {

struct FeatureOptions {
  int max_features = 200;
  // A chosen pixel suppresses every other within this Chebyshev distance, so picks are more than
  // min_distance apart in x or y (the paper zeroes the
  // square neighbourhood of each pick, so one corner is not chosen twice). >= 1.
  int min_distance = 8;
  double min_strength = 0.0;            // absolute, on the (weighted) response
  double min_relative_strength = 0.01;  // fraction of the frame's largest response, in [0, 1]
  // Pixels closer than this to the image's edge are never chosen, so that the correlation template
  // and search area fit; the default (13) fits an 11 x 11 template searched within radius 8.
  int margin = 13;
  std::optional<Rect> roi;  // choose only inside (the paper processes the image centre)
  // Linear weighting away from the epipole (the pixel with no parallax): strength is multiplied by
  // (1 - epipole_weight) + epipole_weight * d / d_max, where d is the distance to the epipole and
  // d_max the largest such distance over the image's corners. epipole_weight in [0, 1].
  std::optional<cv::Point2d> epipole;
  double epipole_weight = 0.0;
  // Where the candidate pass runs (sightline/backend.hpp); every backend gives the same features.
  Backend backend = Backend::Auto;
};

struct Feature {
  int x = 0, y = 0;
  float strength = 0;  // the response at (x, y), weighted when an epipole is given
};

// The strongest local maxima (3 x 3) of response, strongest first, ties broken by position (row,
// then column), each more than min_distance (Chebyshev) from every stronger pick. Only the
// candidates are sorted, never the whole image; the result depends on nothing but the response and
// the options. response: CV_32FC1, non-empty; a non-finite value anywhere in it is an Error.
//
// The work: one pass over the response (in row strips over the library's threads, on the chosen
// backend; fallback/selection.hpp) checks every value, finds the area's peak and lists the 3 x 3
// local maxima above min_strength; the relative threshold and the epipole weighting then filter
// that list, and only as many of the strongest as the greedy picks need are sorted.
std::vector<Feature> select_features(const cv::Mat& response, const FeatureOptions& options = {});
// The same on a device response: with the OpenCL backend only the candidates leave the device; a
// CPU backend maps the UMat to the host.
std::vector<Feature> select_features(const cv::UMat& response, const FeatureOptions& options = {});

}  // namespace sightline
