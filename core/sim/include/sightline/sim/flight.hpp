// The closed loop (the main job): at the camera's frame rate, render the frame at the vehicle's
// true pose, track it with the rotation homography from the telemetry's attitude change, localise
// the tracks, cluster the map into cylinders over the known terrain, let the avoidance manager
// command the vehicle, and integrate the vehicle model to the next frame. The pipeline sees only
// the image and the (noisy) telemetry; the renderer's truth is used only to score.
//
// A run is a pure function of the scenario and its seed: the same scenario gives the same output
// files byte for byte on every backend and at every thread count (only summary.json's timing
// figures, `fps` and `stages_ms`, read the clock).
//
// Output files (each written whole or not at all):
//   summary.json     the results (see FlightSummary), the scenario as run, the seed and the version
//   trajectory.csv frame,time,north,east,altitude,course,heading,roll,pitch,airspeed,ground_speed,
//                    reported_north,reported_east,reported_altitude,reported_yaw,reported_pitch,
//                    reported_roll,command_course,command_altitude,command_airspeed,mode,clearance,
//                    ground_altitude,terrain_clearance (angles in degrees; mode is "following",
//                    "avoiding", "climbing" over the terrain ahead or "turning" away from it;
//                    clearance in metres, empty when above every obstacle; ground_altitude the
//                    terrain straight below and terrain_clearance the slant distance to it, empty
//                    where there is none)
//   features.csv     id,north,east,down,true_north,true_east,true_down,true_object,error,range,
//                    track_length,observations,frame: each localised track's latest estimate
//   cylinders.csv    frame,time,label,count,center_n,center_e,radius,top,bottom,avoided
//                    (top and bottom as altitudes, up positive; bottom empty when open)
//   decisions.csv frame,time,mode,command_course,command_altitude,command_airspeed,target_waypoint,
//                    obstacle_label,obstacle_n,obstacle_e,obstacle_radius,direction,orbit_radius,
//                    cannot_avoid: the avoidance manager's decision each frame (course in degrees;
//                    the obstacle columns empty while following)
//   obstacles.csv    index,shape,north,east,size_north,size_east,radius,yaw_deg,base,top: the truth
//   overlay.mp4      the camera's frames with tracks (crosses), located features and the avoided
//                    cylinder drawn in (unless video is off)
//
// With a record folder the flight is also written as a recorded flight that `replay` reads (see
// sightline/sim/replay.hpp and docs/telemetry.md): video.mkv (the rendered frames, FFV1, lossless),
// telemetry.csv (the noisy telemetry the pipeline saw, every number exact), calibration.yaml
// (OpenCV's format), mount.yaml, waypoints.csv and settings.json (the scenario, for the pipeline's
// parameters).
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sightline/backend.hpp"
#include "sightline/sim/scenario.hpp"

namespace sightline::sim {

struct FlightProgress {
  int frame = 0;
  double time = 0;  // simulated seconds
  double fps = 0;   // frames per wall-clock second so far
  bool avoiding = false;
  std::string message;  // what the vehicle is doing ("following", "avoiding the cylinder at ...")
  bool event = false;   // the mode changed this frame
};

struct RangeBin {
  double from = 0, to = 0;  // metres
  int count = 0;
  double median_error = 0;  // metres
};

struct FlightSummary {
  bool collided = false;
  bool reached_final_waypoint = false;
  double min_clearance =
      0;  // metres, smallest horizontal distance to a footprint while below its top
  // Metres above the known terrain: the least height over the ground straight below, and the least
  // distance to the ground in any direction (the nearest hit of 37 rays: straight down, and 12
  // azimuths at 0, 30 and 60 degrees below the horizon). +inf where no ground was ever found.
  double min_terrain_clearance = 0, min_terrain_slant = 0;
  struct Collision {
    double time = 0;       // seconds
    bool terrain = false;  // with the ground (else with obstacle `obstacle`)
    int obstacle = -1;     // index into the scenario's obstacles
    double north = 0, east = 0, altitude = 0;
  };
  std::optional<Collision> collision;  // the first contact (the flight ends there)
  int frames = 0;
  double duration = 0;  // simulated seconds flown
  double fps = 0;       // frames per wall-clock second of the whole loop
  std::vector<std::pair<std::string, double>> stages_ms;  // mean per frame, in loop order
  int localized = 0;                                      // tracks with a final estimate
  double outlier_fraction = 0;  // farther than max(5 m, 10% of the true range) from the truth
  double median_error = 0;
  std::vector<RangeBin> error_by_range;
  struct CylinderEstimate {
    double center_n = 0, center_e = 0, radius = 0, top = 0, bottom = 0;  // altitudes up positive
    int frames = 0;
  };
  // The first avoidance's cylinder, averaged over its frames, and its features' true points'
  // enclosing circle (each avoidance carries its own below).
  std::optional<CylinderEstimate> cylinder;
  std::optional<CylinderEstimate> cylinder_truth;
  struct Avoidance {
    double began = 0, resumed = -1;  // seconds (resumed -1: never)
    double handed_over = -1;    // seconds: when another obstacle in the orbit's way was avoided
                                // instead (the next avoidance); -1: it was not
    int direction = 0;          // +1 clockwise, -1 counter-clockwise, when it began
    int direction_changes = 0;  // the grown model's centre moved over the path, or the orbit
                                // would have entered another obstacle
    double orbit_radius = 0;
    bool cannot_avoid = false;  // when it began: too close to turn away in time (AvoidanceStatus)
    std::optional<CylinderEstimate> cylinder;        // this avoidance's, averaged over its frames
    std::optional<CylinderEstimate> cylinder_truth;  // its features' true points' circle
  };
  // The terrain guard's interventions: seconds climbing over the terrain ahead, seconds turned away
  // from it, and the escapes flown because nothing cleared (cannot_avoid over terrain).
  double terrain_climb_s = 0, terrain_turn_s = 0;
  int terrain_escapes = 0;
  // Seconds the ground track (the course) lay outside the camera's horizontal field of view: in a
  // crosswind the vehicle crabs, and beyond the half field of view the camera does not see where
  // the vehicle goes.
  double track_outside_view_s = 0;
  std::vector<Avoidance> avoidances;
  struct Rejections {
    int ambiguous = 0, forward_backward = 0, epipolar = 0, reprojection = 0, low_score = 0,
        other = 0;
  } rejections;
  std::string json;  // summary.json's text
};

struct FlightOptions {
  Backend backend = Backend::Auto;
  int threads = 0;                   // 0: all hardware threads
  std::filesystem::path out_dir;     // empty: write nothing
  std::filesystem::path record_dir;  // non-empty: also write the flight as a recording there
  bool video = true;
  std::function<void(const FlightProgress&)> progress;  // called every frame
};

// Flies the scenario. Bad scenarios throw ScenarioError/Error before anything is written; an output
// folder that cannot be written is an Error before the flight starts.
FlightSummary fly(const Scenario& scenario, const FlightOptions& options = {});

}  // namespace sightline::sim
