# Beside encounters.yaml, the encounters a flight-test engineer tries next: 500 closed-loop flights
# of paper_short.yaml's vehicle and camera (320 x 240 at 15 frames/s) against walls up to 600 m
# long, a ridge of known terrain longer than a turn, hills of known terrain below and above the
# flight, fields of 3 to 8 buildings, crosswinds up to 60% of the airspeed, flight at 15 m, plain
# (untextured) faces, and a path of 25 m legs. `sightline campaign scenarios/encounters_extended.yaml`
# runs it on Dask; scenarios/README.md explains each choice, and the README reports the results.
name: encounters_extended
base: paper_short.yaml
runs: 500
seed: 2027

variables:
  kind: {choice: [long_wall, ridge, low_hill, high_hill, field, crosswind, low, plain, short_legs]}
  offset_m: {uniform: [-40, 40]}          # obstacle centre north of the path (the path runs east)
  size_m: {uniform: [30, 90]}             # box side, cylinder diameter
  wall_m: {uniform: [200, 600]}           # a long wall's length
  height_m: {uniform: [50, 90]}           # the vehicle flies at 40 m
  start_range_m: {uniform: [150, 250]}    # the start's distance west of the obstacle
  airspeed: {uniform: [10, 18]}           # m/s (stall 8)
  wind_speed: {uniform: [0, 5]}           # m/s, steady
  wind_from_deg: {uniform: [0, 360]}      # where it blows from, clockwise from north
  cross_share: {uniform: [0.3, 0.6]}      # crosswind: the wind's share of a 13 m/s airspeed
  cross_side: {choice: [1, -1]}           # from the north or from the south
  hill_peak_m: {uniform: [20, 35]}        # low_hill: below the 40 m flight
  high_peak_m: {uniform: [50, 110]}       # high_hill: above it
  ridge_along_m: {uniform: [-300, 300]}   # where along the ridge the path crosses it
  texture: {choice: [noise, facade], weights: [0.75, 0.25]}
  image_noise: {uniform: [0.5, 2]}        # grey levels
  position_noise_m: {uniform: [0, 0.05]}  # telemetry, white, per axis and frame
  attitude_noise_deg: {uniform: [0, 0.03]} # telemetry, white, per angle and frame
  field_count: {choice: [3, 4, 5, 6, 7, 8]}
  f1_n: {uniform: [-90, 90]}
  f1_e: {uniform: [-20, 260]}
  f2_n: {uniform: [-90, 90]}
  f2_e: {uniform: [-20, 260]}
  f3_n: {uniform: [-90, 90]}
  f3_e: {uniform: [-20, 260]}
  f4_n: {uniform: [-90, 90]}
  f4_e: {uniform: [-20, 260]}
  f5_n: {uniform: [-90, 90]}
  f5_e: {uniform: [-20, 260]}
  f6_n: {uniform: [-90, 90]}
  f6_e: {uniform: [-20, 260]}
  f7_n: {uniform: [-90, 90]}
  f7_e: {uniform: [-20, 260]}
  f8_n: {uniform: [-90, 90]}
  f8_e: {uniform: [-20, 260]}
  f_size: {uniform: [15, 35]}             # a field's buildings' side

set:
  duration_s: 150
  vehicle.airspeed: =airspeed
  vehicle.start.airspeed: =airspeed
  vehicle.start.east: =-start_range_m
  vehicle.wind: =[-wind_speed * cos(radians(wind_from_deg)), -wind_speed * sin(radians(wind_from_deg))]
  waypoints: =[[0, -start_range_m, 40], [0, 450, 40]]
  image_noise.sigma: =image_noise
  telemetry_noise.position_m: =position_noise_m
  telemetry_noise.attitude_deg: =attitude_noise_deg

cases:
  kind:
    long_wall:                            # across the path, 8 m thick
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =wall_m, size_east: 8,
           height: =height_m, texture: =texture}
    ridge:                                # known terrain: 70 m, 1.2 km long (terrain/make_ridge.py)
      obstacles: []
      terrain: {kind: heightmap, path: terrain/ridge.png, cell_size: 5, height_scale: 0.01,
                origin_north: =800 + ridge_along_m, origin_east: -500, texture: noise}
    low_hill:                             # known terrain below the flight (terrain/make_hill.py)
      obstacles: []
      terrain: {kind: heightmap, path: terrain/hill.png, cell_size: 2.5,
                height_scale: =0.01 * hill_peak_m / 75, origin_north: =offset_m + 350,
                origin_east: -400, texture: noise}
    high_hill:                            # and above it
      obstacles: []
      terrain: {kind: heightmap, path: terrain/hill.png, cell_size: 2.5,
                height_scale: =0.01 * high_peak_m / 75, origin_north: =offset_m + 350,
                origin_east: -400, texture: noise}
    field:                                # 3 to 8 boxes scattered over 280 m of the path; the boxes
      obstacles:                          # past field_count stand 100 km away, out of every view
        - {shape: box, north: =f1_n, east: =f1_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
        - {shape: box, north: =f2_n, east: =f2_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
        - {shape: box, north: =f3_n, east: =f3_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
        - {shape: box, north: "=f4_n + 100000 * min(1, max(0, 4 - field_count))", east: =f4_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
        - {shape: box, north: "=f5_n + 100000 * min(1, max(0, 5 - field_count))", east: =f5_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
        - {shape: box, north: "=f6_n + 100000 * min(1, max(0, 6 - field_count))", east: =f6_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
        - {shape: box, north: "=f7_n + 100000 * min(1, max(0, 7 - field_count))", east: =f7_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
        - {shape: box, north: "=f8_n + 100000 * min(1, max(0, 8 - field_count))", east: =f8_e, size_north: =f_size, size_east: =f_size,
           height: =height_m, texture: =texture}
    crosswind:                            # a box in a crosswind of 30 to 60% of 13 m/s
      vehicle.airspeed: 13
      vehicle.start.airspeed: 13
      vehicle.wind: =[cross_side * -13 * cross_share, 0]
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =size_m, size_east: =size_m,
           height: =height_m, texture: =texture}
    low:                                  # at 15 m, with 10 m kept above the ground
      vehicle.start.altitude: 15
      waypoints: =[[0, -start_range_m, 15], [0, 450, 15]]
      avoidance.terrain_clearance: 10
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =size_m, size_east: =size_m,
           height: =height_m, texture: =texture}
    plain:                                # untextured faces: corners and edges only
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =size_m, size_east: =size_m,
           height: =height_m, texture: plain}
    short_legs:                           # the same path as 25 m legs
      vehicle.start.east: -250
      waypoints: [[0, -250, 40], [0, -225, 40], [0, -200, 40], [0, -175, 40], [0, -150, 40],
                  [0, -125, 40], [0, -100, 40], [0, -75, 40], [0, -50, 40], [0, -25, 40], [0, 0, 40],
                  [0, 25, 40], [0, 50, 40], [0, 75, 40], [0, 100, 40], [0, 125, 40], [0, 150, 40],
                  [0, 175, 40], [0, 200, 40], [0, 225, 40], [0, 250, 40], [0, 275, 40], [0, 300, 40],
                  [0, 325, 40], [0, 350, 40], [0, 375, 40], [0, 400, 40], [0, 425, 40], [0, 450, 40]]
      obstacles:
        - {shape: box, north: =offset_m, east: 0, size_north: =size_m, size_east: =size_m,
           height: =height_m, texture: =texture}
