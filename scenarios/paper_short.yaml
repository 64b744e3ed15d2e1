# A short variant of the paper's experiment for CI: a 320 x 240 camera at 15 frames per second, the
# same building, 200 m of approach instead of 400, 60 s at most. Everything not given here is the
# built-in default (scenarios/paper.yaml). The loop owner tunes it.
name: paper_short
duration_s: 75

camera:
  width: 320
  height: 240
  fov_deg: 60
  frame_rate: 15

vehicle:
  start:
    north: 0
    east: -200
    altitude: 40
    course_deg: 90

waypoints:
  - [0, -200, 40]
  - [0, 500, 40]

# A quarter of the paper camera's pixels at half its frame rate finds about an eighth of the features
# on a face, so a cluster counts from 12 points, not the paper's 40: a plain face gives few, and the
# grown model takes the rest as it is mapped (scenarios/README.md).
mapping:
  min_cluster_size: 12
