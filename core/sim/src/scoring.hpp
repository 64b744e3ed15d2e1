// Scoring a flight against the truth the renderer knows: clearance and collision, the error of
// every localised feature, the avoided cylinder against the one its features' true points give, and
// the counts of each rejection check. The pipeline never sees any of this.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sightline/localization.hpp"
#include "sightline/sim/flight.hpp"
#include "sightline/sim/renderer.hpp"

namespace sightline::sim::detail {

class JsonObject;

class Scorer {
 public:
  Scorer(const Scenario& scenario, const Terrain& terrain);

  void add_truth(int track_id, const Hit& hit);  // the true surface point behind a new track
  void count_lost(std::span<const LostTrack> lost);
  void count_localizer(const LocalizationCounts& counts) {
    rejections_.epipolar += counts.epipolar_rejected;
    rejections_.reprojection += counts.reprojection_rejected;
  }
  void located(const LocatedFeature& feature, int frame, const Eigen::Vector3d& camera_position);
  void avoidance_began(double time, const AvoidanceStatus& status);
  void avoidance_ended(double time);
  // Accumulates the avoided cylinder of this frame and the enclosing circle of its features' truth.
  void avoided_cylinder(const Cylinder& cylinder, std::span<const MapPoint> points,
                        std::span<const int> labels, double orbit_radius, int direction_changes);
  // The vehicle's clearances at one instant.
  struct Clearance {
    double obstacle = 0;           // horizontal, to the nearest obstacle it is below the top of
                                   // (+inf when none)
    std::optional<double> ground;  // the terrain's altitude straight below, if any
    double slant = 0;              // the distance to the terrain (see FlightSummary), +inf: none
  };
  // Records the minima and the first collision (inside a footprint below its top, or at or under
  // the ground).
  Clearance clearance(const VehicleState& truth, double time);
  bool collided() const noexcept { return collision_.has_value(); }
  // Counts a frame of dt seconds whose ground track (the course) lies outside the camera's
  // horizontal field of view (a crab angle in wind beyond the half field of view).
  void view(const VehicleState& truth, double dt);
  // Counts the terrain guard's interventions of one frame of dt seconds.
  void terrain_guard(const AvoidanceStatus& status, double dt);

  FlightSummary summary(int frames, double duration, bool reached_final_waypoint) const;
  std::string features_csv() const;
  std::string obstacles_csv() const;

 private:
  struct Located {
    LocatedFeature feature;
    int frame = 0;
    double true_range = 0;
  };
  struct CylinderSums {
    double n = 0, e = 0, radius = 0, top = 0, bottom = 0;
    int frames = 0;
  };
  const Scenario& scenario_;
  const Terrain& terrain_;
  std::vector<double> bases_, tops_;  // altitudes of each obstacle
  std::map<int, Hit> truth_;
  std::map<int, Located> latest_;
  FlightSummary::Rejections rejections_;
  std::vector<FlightSummary::Avoidance> avoidances_;
  std::vector<std::pair<CylinderSums, CylinderSums>> avoided_;  // each avoidance's: estimate, truth
  double min_clearance_ = std::numeric_limits<double>::infinity();
  double min_ground_ = std::numeric_limits<double>::infinity();
  double min_slant_ = std::numeric_limits<double>::infinity();
  std::optional<FlightSummary::Collision> collision_;
  double climb_s_ = 0, turn_s_ = 0, outside_view_s_ = 0;
  int escapes_ = 0;
  bool escaping_ = false;
};

// summary.json's text: the summary's fields, `run` (backend, threads, video), the scenario as run,
// the seed and the version.
std::string summary_json(const FlightSummary& summary, const Scenario& scenario,
                         const JsonObject& run, const std::string& version);

}  // namespace sightline::sim::detail
