# The encounter envelope of a small fixed-wing UAV: 500 closed-loop flights of paper_short.yaml's
# vehicle and camera (320 x 240 at 15 frames/s) toward one of five kinds of obstacle, with the
# obstacle's size, its offset from the path, the range it starts at, airspeed, wind, texture and
# sensor noise drawn at random. `sightline campaign scenarios/encounters.yaml` runs it on Dask;
# scenarios/README.md explains each choice, and the README reports the results.
name: encounters
base: paper_short.yaml
runs: 500
seed: 2026

variables:
  kind: {choice: [box, cylinder, pair, wall, hill]}
  offset_m: {uniform: [-40, 40]}          # obstacle centre north of the path (the path runs east)
  size_m: {uniform: [30, 90]}             # box side, cylinder diameter, wall length; pair: each box's side
  height_m: {uniform: [50, 90]}           # the vehicle flies at 40 m
  start_range_m: {uniform: [150, 250]}    # the start's distance west of the obstacle
  airspeed: {uniform: [10, 18]}           # m/s (stall 8)
  wind_speed: {uniform: [0, 5]}           # m/s, steady
  wind_from_deg: {uniform: [0, 360]}      # where it blows from, clockwise from north
  texture: {choice: [noise, facade], weights: [0.75, 0.25]}   # facade: repetitive windows
  image_noise: {uniform: [0.5, 2]}        # grey levels
  position_noise_m: {uniform: [0, 0.05]}  # telemetry, white, per axis and frame
  attitude_noise_deg: {uniform: [0, 0.03]} # telemetry, white, per angle and frame

set:
  duration_s: 120
  vehicle.airspeed: =airspeed
  vehicle.start.airspeed: =airspeed
  vehicle.start.east: =-start_range_m
  vehicle.wind: =[-wind_speed * cos(radians(wind_from_deg)), -wind_speed * sin(radians(wind_from_deg))]
  waypoints: =[[0, -start_range_m, 40], [0, 350, 40]]
  image_noise.sigma: =image_noise
  telemetry_noise.position_m: =position_noise_m
  telemetry_noise.attitude_deg: =attitude_noise_deg

cases:
  kind:
    box:
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =size_m, size_east: =size_m,
           height: =height_m, texture: =texture}
    cylinder:
      obstacles:
        - {shape: cylinder, north: =offset_m, east: 0, radius: =size_m / 2, height: =height_m,
           texture: =texture}
    pair:                                 # two in a row, 150 m apart, on either side of the path
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =size_m / 2, size_east: =size_m / 2,
           height: =height_m, texture: =texture}
        - {shape: box, north: =-offset_m / 2, east: 150, size_north: =size_m / 2, size_east: =size_m / 2,
           height: =height_m, texture: =texture}
    wall:                                 # across the path, 8 m thick, twice as long as a box is wide
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =2 * size_m, size_east: 8,
           height: =height_m, texture: =texture}
    hill:                                 # known terrain: a 75 m round hill (terrain/make_hill.py)
      obstacles: []
      terrain: {kind: heightmap, path: terrain/hill.png, cell_size: 2.5, height_scale: 0.01,
                origin_north: =offset_m + 350, origin_east: -400, texture: noise}
