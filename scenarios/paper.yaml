# The reference paper's experiment (section V), spelled out in full: this file loads to exactly the
# built-in default scenario. Units: metres, seconds, degrees where a key says _deg.
# Every key is documented in scenarios/README.md.
name: paper
seed: 1                      # the run's random generator (image and telemetry noise)
duration_s: 120              # seconds of flight at most

terrain:                     # the known ground: flat at altitude 0
  kind: flat
  altitude: 0
  texture: plain
  texture_scale: 8
  albedo: 0.35

obstacles:                   # one textured building: an 80 m square box at the origin, 60 m tall
  - shape: box
    north: 0
    east: 0
    size_north: 80
    size_east: 80
    height: 60
    base: null               # null: stands on the terrain
    yaw_deg: 0
    texture: noise
    texture_scale: 4
    albedo: 0.6

camera:                      # 640 x 480, 60 degrees across, 30 frames per second, looking ahead
  width: 640
  height: 480
  fov_deg: 60
  distortion: []
  frame_rate: 30
  gimbal:
    azimuth_deg: 0
    elevation_deg: 0
    offset: [0, 0, 0]

vehicle:                     # a small fixed-wing UAV flying east at 40 m and 13 m/s
  airspeed: 13
  start:
    north: 0
    east: -400
    altitude: 40
    course_deg: 90
    airspeed: 13
  alpha_course: 1.5
  alpha_altitude: 0.8
  alpha_airspeed: 1
  max_bank_deg: 30
  max_climb_rate: 3
  min_airspeed: 8
  max_airspeed: 25
  wind: [0, 0]

waypoints:                   # [north, east, altitude]: straight through the building's west face
  - [0, -400, 40]
  - [0, 600, 40]               # far beyond it, so the resumed path clears the far corner

telemetry_noise:             # none: the pipeline is told the true pose
  position_m: 0
  attitude_deg: 0

image_noise:
  sigma: 1                   # grey levels

lighting:
  sun: [-0.5, 0.3, -0.8]     # NED, towards the sun (normalised on loading)
  ambient: 0.35
  sky: 200

# The pipeline: the library's defaults.
tracking:
  template_size: 11
  search_radius: 8
  min_score: 0.8
  max_residual: 0.001
  subpixel: refined
  max_ambiguity: 0.4
  max_forward_backward: 1
  target_count: 150
  max_history: 64
  max_key_correction: 0.5

harris:
  block_size: 3
  k: 0.04
  border: reflect101

features:
  min_distance: 8
  min_strength: 0
  min_relative_strength: 0.0001             # the face's texture, not only its silhouette (library: 0.01)
  margin: 13
  roi: null                  # null: the whole image
  epipole_weight: 0

localization:
  min_parallax_deg: 3                         # the library default is 0.02 rad (1.15 deg)
  min_observations: 3
  max_rays: 16
  two_ray: false
  pixel_sigma: 0.5
  max_epipolar_error_deg: 0.2291831180523293  # 0.004 rad, the library's default
  min_baseline: 0.5
  max_reprojection_error: 1.5                 # pixels, RMS over a track's rays
  max_relative_sigma: 0                       # worst-axis sigma / range before a point is mapped (0: off)
  min_range: 5
  max_range: 120                              # near obstacles only; far grazing ground gave the outliers
  map_max_age: 60

mapping:
  cluster_threshold: 12
  linkage: single
  min_cluster_size: 40                        # the face, not its first corner, sets the turn
  terrain_floors: true

avoidance:
  safety_margin: 25
  association_distance: 30
  horizon: 0                                  # metres ahead a crossing must be to start avoiding (0: any)
  orbit:
    k: 0.05
    kappa: 0.6
    epsilon: 0.1
  path:
    chi_inf_deg: 60.0001403060998             # 1.0472 rad, the library's default
    k_path: 0.02
