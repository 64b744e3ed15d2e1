// A recorded flight through the pipeline, offline: the camera's video, the autopilot's telemetry
// and an OpenCV camera calibration in; the features, cylinders and (with waypoints) the avoidance
// decisions the system would have made out. The same per-frame code as the live loop (flight.hpp),
// so a flight that `fly --record` wrote replays to the same bits. Formats: docs/telemetry.md.
//
// Output files (each written whole or not at all; summary.json last):
//   features.csv     id,north,east,down,range,track_length,observations,frame: each localised
//                    track's latest estimate
//   cylinders.csv    as for fly
//   (frame,time,label,count,center_n,center_e,radius,top,bottom,avoided) decisions.csv    as for
//   fly, with waypoints only (what AvoidanceManager commands; the vehicle
//                    is not moved)
//   trajectory.csv   frame,time,video_time,north,east,altitude,yaw,pitch,roll (degrees): the
//                    telemetry at each frame
//   overlay.mp4      the frames with tracks, located features and the avoided cylinder (unless off)
//   overhead.png     the map from above: path, waypoints, features, cylinders
//   summary.json     frames, duration, counts, the inputs
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sightline/backend.hpp"
#include "sightline/geometry.hpp"
#include "sightline/mapping.hpp"
#include "sightline/sim/flight.hpp"

namespace sightline::sim {

struct ReplayInputs {
  std::filesystem::path video;  // any file or image sequence (frame_%04d.png) VideoCapture opens
  std::filesystem::path telemetry;    // native CSV, or a folder of PX4 ulog2csv files
  std::filesystem::path calibration;  // OpenCV FileStorage YAML/XML
  std::filesystem::path mount;        // empty: camera along the body's x axis at its centre
  // Empty: the settings' terrain (default flat at altitude 0); a number: flat ground at that
  // altitude; a .obj/.ply mesh; a .yaml/.yml/.json scenario file whose `terrain` is taken.
  std::string terrain;
  std::filesystem::path waypoints;  // CSV north,east,altitude; empty: no avoidance decisions
  // A scenario file for the pipeline's parameters (pipeline, vehicle model and airspeed; its
  // camera, obstacles and waypoints are not used); empty: the built-in defaults. Overrides as for
  // fly.
  std::filesystem::path settings;
  std::vector<std::string> overrides;
  std::optional<double> fps;  // frame times i / fps instead of the container's timestamps
  double time_offset = 0;     // seconds added to video time to get telemetry time
  std::optional<std::array<double, 3>>
      origin;  // latitude, longitude (degrees), altitude (m) of NED's origin
};

struct ReplayOptions {
  Backend backend = Backend::Auto;
  int threads = 0;
  std::filesystem::path out_dir;  // empty: write nothing
  bool video = true;
  std::function<void(const FlightProgress&)> progress;  // called every frame
};

struct ReplayResult {
  int frames = 0;
  double duration = 0;  // telemetry seconds from the first frame to the last
  struct Feature {
    int id = 0;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    double range = 0;
    int track_length = 0, observations = 0, frame = 0;
  };
  std::vector<Feature> features;  // each localised track's latest estimate, by id
  struct CylinderRow {
    int frame = 0;
    double time = 0;
    Cylinder cylinder;
    bool avoided = false;
  };
  std::vector<CylinderRow> cylinders;
  struct Decision {
    int frame = 0;
    double time = 0;
    bool avoiding = false;
    double course = 0, altitude = 0, airspeed = 0;  // the command (radians, metres, m/s)
    int target_waypoint = 0;
    std::optional<Cylinder> obstacle;
    int direction = 0;
    double orbit_radius = 0;
    bool cannot_avoid = false;
  };
  std::vector<Decision> decisions;  // empty without waypoints
  struct Frame {
    double time = 0, video_time = 0;
    Pose pose;  // the telemetry interpolated to the frame
  };
  std::vector<Frame> trajectory;
  std::string json;  // summary.json's text
};

// Checks every input before the first frame is processed (an Error naming the file and the problem:
// a video that does not open, telemetry without a needed column or with time that does not
// increase, a calibration for another image size, a frame outside the telemetry log, a missing
// file), then replays. An output folder that cannot be written is an Error before processing too.
ReplayResult replay(const ReplayInputs& inputs, const ReplayOptions& options = {});

}  // namespace sightline::sim
