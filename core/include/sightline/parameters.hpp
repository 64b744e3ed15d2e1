// Every parameter of the pipeline's stages, declared once: its name (the struct field's, the key
// in scenario files, the Python keyword), its unit, the range it must lie in and a line of doc.
// Its default is the struct's own initialiser (tracking.hpp, harris.hpp, features.hpp,
// localization.hpp, pipeline.hpp, guidance.hpp). The scenario reader and its JSON writer walk
// these tables, so a field added here is read, range-checked, written back and known (an unknown
// key is an error) without another line of code; scenarios/README.md's key tables are held to the
// reader by tests/python/test_scenario_docs.py. The FeatureLocalizer and the AvoidanceManager check
// their options against the same tables (check_parameters); the Tracker, track() and
// select_features() still check theirs with ranges of their own, wider than the files' (counts up
// to INT_MAX, min_score only finite), which their API users rely on.
//
// Angles are radians in the structs and degrees in files: a parameter whose unit is "deg" is read
// from and written to the key "<name>_deg", and its range is in degrees.
#pragma once

#include <array>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "sightline/geometry/localization.hpp"
#include "sightline/guidance/avoidance_manager.hpp"
#include "sightline/mapping/clustering.hpp"
#include "sightline/vision/harris.hpp"
#include "sightline/vision/selection.hpp"
#include "sightline/vision/tracker.hpp"

namespace sightline {

struct PipelineSpec;  // pipeline.hpp

// The interval a parameter must lie in, in the units of files (degrees for an angle). Integers
// also take `odd`.
struct ParameterRange {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool low_open = false, high_open = false;
  bool odd = false;
  constexpr bool contains(double v) const noexcept {
    return (low_open ? v > low : v >= low) && (high_open ? v < high : v <= high);
  }
};

namespace ranges {
inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();
inline constexpr ParameterRange any{};
inline constexpr ParameterRange positive{0, kUnbounded, true, false};
inline constexpr ParameterRange non_negative{0, kUnbounded};
inline constexpr ParameterRange unit{0, 1};
// Integers low..high (files refuse counts beyond high: no run needs them).
constexpr ParameterRange integers(double low, double high = 1e5) { return {low, high}; }
constexpr ParameterRange odd(double low, double high) { return {low, high, false, false, true}; }
}  // namespace ranges

struct Parameter {
  std::string_view name;  // the field; files say name + "_deg" for an angle
  std::string_view unit;  // "px", "m", "s", "deg", ...; "" for a pure number
  ParameterRange range;
  std::string_view doc;
  std::span<const std::string_view> choices = {};  // an enum's names, in the order of its values

  bool angle() const noexcept { return unit == "deg"; }
  std::string key() const { return angle() ? std::string(name) + "_deg" : std::string(name); }
};

// The enums' names, in the order of their values.
inline constexpr std::array<std::string_view, 2> kSubpixelNames = {"biquadratic", "refined"};
inline constexpr std::array<std::string_view, 3> kBorderNames = {"reflect101", "replicate",
                                                                 "reflect"};
inline constexpr std::array<std::string_view, 3> kLinkageNames = {"single", "complete", "average"};
inline constexpr std::array<std::string_view, 2> kObstacleModelNames = {"cylinder", "grown"};

// The tables: visit(parameter, field) for every field, in file order. Options may be const.
// `tracking` (TrackOptions and the Tracker's own two).
template <class Options, class Visit>
requires std::is_same_v<std::remove_const_t<Options>, TrackerOptions>
void visit_tracking_parameters(Options& t, Visit&& visit) {
  auto& o = t.tracking;
  visit(Parameter{"template_size", "px", ranges::odd(3, 31), "correlation window w"},
        o.template_size);
  visit(Parameter{"search_radius", "px", ranges::integers(1, 32),
                  "search radius s around the prediction"},
        o.search_radius);
  visit(Parameter{"min_score", "", ranges::unit, "least correlation score (eq. 3)"}, o.min_score);
  visit(Parameter{"max_residual", "score^2", ranges::non_negative,
                  "residual variance of the 3 x 3 quadric fit"},
        o.max_residual);
  visit(Parameter{"subpixel",
                  "",
                  {},
                  "the paper's fit, or then translation-only Lucas-Kanade",
                  kSubpixelNames},
        o.subpixel);
  visit(Parameter{"max_ambiguity", "", ranges::unit,
                  "ambiguous when (1 - best) / (1 - second peak) exceeds it; 0: off"},
        o.max_ambiguity);
  visit(Parameter{"max_forward_backward", "px", ranges::non_negative,
                  "tracked back, the match must return within this; 0: off"},
        o.max_forward_backward);
  visit(Parameter{"target_count", "", ranges::integers(0),
                  "new features top the tracks up to this count"},
        t.target_count);
  visit(Parameter{"max_history", "frames", ranges::integers(1), "positions kept per track"},
        t.max_history);
  visit(Parameter{"max_key_correction",
                  "px",
                  {0, 2},
                  "the key template's match may move a track this far, else it is re-keyed"},
        t.max_key_correction);
}

// `harris` (eqs. 1-2).
template <class Options, class Visit>
requires std::is_same_v<std::remove_const_t<Options>, HarrisOptions>
void visit_harris_parameters(Options& h, Visit&& visit) {
  visit(Parameter{"block_size", "px", ranges::odd(3, 15), "window of the structure tensor sums"},
        h.block_size);
  visit(Parameter{"k", "", ranges::any, "R = det M - k (trace M)^2"}, h.k);
  visit(Parameter{"border", "", {}, "image border extension", kBorderNames}, h.border);
}

// `features` (II.C), but for `roi` (a rectangle, read on its own).
template <class Options, class Visit>
requires std::is_same_v<std::remove_const_t<Options>, FeatureOptions>
void visit_feature_parameters(Options& f, Visit&& visit) {
  visit(Parameter{"min_distance", "px", ranges::integers(1), "picks are more than this apart"},
        f.min_distance);
  visit(Parameter{"min_strength", "", ranges::any, "absolute response threshold"}, f.min_strength);
  visit(Parameter{"min_relative_strength", "", ranges::unit,
                  "fraction of the frame's largest response"},
        f.min_relative_strength);
  visit(Parameter{"margin", "px", ranges::integers(0), "no features this close to the image edge"},
        f.margin);
}
// After `roi` in files.
template <class Options, class Visit>
requires std::is_same_v<std::remove_const_t<Options>, FeatureOptions>
void visit_feature_weight_parameters(Options& f, Visit&& visit) {
  visit(Parameter{"epipole_weight", "", ranges::unit,
                  "weights strength away from the epipole, where there is no parallax"},
        f.epipole_weight);
}

// `localization` (II.E and beyond).
template <class Options, class Visit>
requires std::is_same_v<std::remove_const_t<Options>, LocalizationOptions>
void visit_localization_parameters(Options& o, Visit&& visit) {
  visit(Parameter{"min_parallax",
                  "deg",
                  {0, 179},
                  "angle between a track's first and last ray before it is localised"},
        o.min_parallax);
  visit(Parameter{"min_observations", "", ranges::integers(2),
                  "positions in a track before it is localised"},
        o.min_observations);
  visit(Parameter{"max_rays", "", ranges::integers(2),
                  "rays per triangulation, spread over the history"},
        o.max_rays);
  visit(Parameter{"two_ray", "", {}, "the paper's closest point of the first and last rays"},
        o.two_ray);
  visit(Parameter{"pixel_sigma", "px", ranges::positive, "tracking noise for the N-ray weights"},
        o.pixel_sigma);
  visit(Parameter{"max_epipolar_error", "deg", ranges::non_negative,
                  "the newest ray must lie this close to the epipolar plane"},
        o.max_epipolar_error);
  visit(Parameter{"min_baseline", "m", ranges::non_negative,
                  "the epipolar check runs above this baseline"},
        o.min_baseline);
  visit(Parameter{"max_reprojection_error", "px", ranges::non_negative,
                  "RMS distance of a track's rays from its point; 0: off"},
        o.max_reprojection_error);
  visit(Parameter{"max_relative_sigma", "", ranges::non_negative,
                  "map a point only when its worst-axis sigma is at most this fraction of range"},
        o.max_relative_sigma);
  visit(Parameter{"min_range", "m", ranges::non_negative, "located points nearer are dropped"},
        o.min_range);
  visit(Parameter{"max_range", "m", ranges::positive, "located points farther are dropped"},
        o.max_range);
  visit(
      Parameter{"map_max_age", "s", ranges::positive, "map points unseen this long are forgotten"},
      o.map_max_age);
}

// `mapping` (III): PipelineSpec's clustering and cylinders.
template <class Spec, class Visit>
requires std::is_same_v<std::remove_const_t<Spec>, PipelineSpec>
void visit_mapping_parameters(Spec& p, Visit&& visit) {
  visit(Parameter{"cluster_threshold", "m", ranges::non_negative, "agglomerative clustering cut"},
        p.cluster_threshold);
  visit(Parameter{"linkage", "", {}, "single is the paper's", kLinkageNames}, p.linkage);
  visit(Parameter{"min_cluster_size", "", ranges::integers(1, 1e6), "smaller clusters are noise"},
        p.min_cluster_size);
  visit(Parameter{"terrain_floors", "", {}, "cylinders stand on the known terrain (else open)"},
        p.terrain_floors);
}

// `avoidance` (IV), its `orbit` and its `path`.
template <class Params, class Visit>
requires std::is_same_v<std::remove_const_t<Params>, AvoidanceParams>
void visit_avoidance_parameters(Params& a, Visit&& visit) {
  visit(Parameter{"safety_margin", "m", ranges::non_negative, "added to the cylinder's radius"},
        a.safety_margin);
  visit(Parameter{"association_distance", "m", ranges::positive,
                  "an updated cylinder this close to the avoided one is the same obstacle"},
        a.association_distance);
  visit(Parameter{"model",
                  "",
                  {},
                  "cylinder: the paper's, the map's latest; grown: all of it seen so far",
                  kObstacleModelNames},
        a.model);
  visit(Parameter{"horizon", "m", ranges::non_negative,
                  "only a crossing this close ahead starts an avoidance; 0: any"},
        a.horizon);
  visit(Parameter{"route_lookahead", "m", ranges::non_negative,
                  "the route is checked this far past the waypoint flown to"},
        a.route_lookahead);
  visit(Parameter{"terrain_clearance",
                  "m",
                  {0, 1e4},
                  "kept above the known terrain ahead (climbing); a track that cannot keep half of "
                  "it turns away"},
        a.terrain.clearance);
  visit(Parameter{"max_altitude", "m", {-1e4, 1e5}, "the ceiling a climb over terrain may reach"},
        a.terrain.max_altitude);
  visit(Parameter{"terrain_lookahead",
                  "s",
                  {0, 600},
                  "how far ahead commands are flown against the terrain; 0: a full turn's time "
                  "and 5 s"},
        a.terrain.lookahead);
}
template <class Params, class Visit>
requires std::is_same_v<std::remove_const_t<Params>, OrbitParams>
void visit_orbit_parameters(Params& o, Visit&& visit) {
  visit(Parameter{"k", "1/m", ranges::positive, "convergence of the orbit vector field"}, o.k);
  visit(Parameter{"kappa", "rad/s", ranges::positive, "reaction to course error"}, o.kappa);
  visit(Parameter{"epsilon", "rad", ranges::positive, "width of the sliding band"}, o.epsilon);
}
template <class Params, class Visit>
requires std::is_same_v<std::remove_const_t<Params>, PathParams>
void visit_path_parameters(Params& p, Visit&& visit) {
  visit(Parameter{"chi_inf", "deg", {0, 90, true, false}, "approach angle far from the path"},
        p.chi_inf);
  visit(Parameter{"k_path", "1/m", ranges::positive, "straight-line following gain"}, p.k_path);
}

// The declaration of `name` in the tracking table (an Error when there is none).
Parameter tracking_parameter(std::string_view name);

// Checks a value against its declaration: an Error "<who>: <name> must be <range>, got <value>"
// otherwise. An angle's value is in radians, as in the structs (its range, in degrees, is
// converted the way files are read, so a bound given in a file is in range). For the core's
// classes, whose options come from code as well as from files.
void check_parameter(const Parameter& parameter, double value, std::string_view who);

// check_parameter on every number of a table (bools and enums have no range), e.g.
// check_parameters([&](auto&& v) { visit_localization_parameters(options, v); },
// "FeatureLocalizer").
template <class Table>
void check_parameters(Table&& table, std::string_view who) {
  table([who](const Parameter& p, const auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>)
      check_parameter(p, static_cast<double>(value), who);
  });
}

}  // namespace sightline
