"""sightline.Pipeline and sightline.FeatureLocalizer: the per-frame pipeline of `sightline fly` run
from Python on frames held in memory. Given the frames and the telemetry a flight recorded, it makes
the live run's map, cylinders and decisions bit for bit; its parameters come from the scenario (the
C++ reader), and bad input is an error that leaves it as it was."""

import csv
import math
import pathlib

import cv2
import numpy as np
import pytest

import sightline

SHORT = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "paper_short.yaml"
# 12 s of the short flight with telemetry noise, so that the poses are the noisy ones the pipeline saw;
# clusters of 40 points, so the approach stays straight at the building for those 12 s (with the
# default 12 the turn begins inside them and brings the ground into view).
OVERRIDES = {"duration_s": 12, "telemetry_noise.position_m": 0.05, "telemetry_noise.attitude_deg": 0.02,
             "mapping.min_cluster_size": 40}


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    base = tmp_path_factory.mktemp("pipeline")
    live, rec = base / "live", base / "rec"
    sightline.record(SHORT, rec, live, overrides=OVERRIDES)
    capture = cv2.VideoCapture(str(rec / "video.mkv"))
    frames = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        frames.append(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame)
    telemetry = _rows(rec / "telemetry.csv")
    assert len(frames) == len(telemetry) > 150
    return live, frames, telemetry


def _pose(row):
    return sightline.Pose((float(row["north"]), float(row["east"]), float(row["down"])),
                          yaw=float(row["yaw_rad"]), pitch=float(row["pitch_rad"]), roll=float(row["roll_rad"]))


def _state(row):
    # What replay tells the guidance: the navigation filter's position, course and speeds.
    return sightline.VehicleState(float(row["north"]), float(row["east"]), -float(row["down"]), float(row["course_rad"]),
                                  float(row["airspeed"]), heading=float(row["yaw_rad"]),
                                  ground_speed=float(row["ground_speed"]))


def test_in_memory_frames_make_the_live_runs_map_bit_for_bit(flight):
    live, frames, telemetry = flight
    pipeline = sightline.Pipeline(SHORT, overrides=OVERRIDES)
    assert pipeline.guided and pipeline.backend in sightline.backends()
    latest, cylinder_rows, courses = {}, [], []
    for frame, row in zip(frames, telemetry):
        r = pipeline.process(frame, float(row["time"]), _pose(row), _state(row))
        for f in r.located:
            latest[f.id] = f
        for c in r.cylinders:
            cylinder_rows.append((r.frame, c.label, c.count, float(c.centre[0]), float(c.centre[1]), c.radius))
        courses.append(r.command.course * (180.0 / math.pi))
        assert len(r.positions) == len(r.points) == len(r.labels)
    features = _rows(live / "features.csv")
    assert len(features) > 50
    assert sorted(latest) == [int(f["id"]) for f in features]
    for f in features:
        point = latest[int(f["id"])].point
        assert point.tolist() == [float(f["north"]), float(f["east"]), float(f["down"])], f["id"]
    live_cylinders = [(int(c["frame"]), int(c["label"]), int(c["count"]), float(c["center_n"]), float(c["center_e"]),
                       float(c["radius"])) for c in _rows(live / "cylinders.csv")]
    assert cylinder_rows == live_cylinders and live_cylinders
    assert courses == [float(d["command_course"]) for d in _rows(live / "decisions.csv")]


def test_mapping_only_and_the_stages_of_a_frame(flight):
    _, frames, telemetry = flight
    pipeline = sightline.Pipeline(SHORT, waypoints=[], overrides=OVERRIDES)
    assert not pipeline.guided and pipeline.waypoints == []
    first = pipeline.process(frames[0], 0.0, _pose(telemetry[0]))
    assert first.frame == 0 and first.command is None and first.avoidance is None
    # The first frame starts every track: each started row is a track at its first pixel.
    started = {int(i): (x, y) for i, x, y in first.started}
    assert len(started) == len(first.tracks) > 50
    for t in first.tracks:
        assert started[t.id] == pytest.approx(tuple(t.position), abs=0)
    assert set(first.times_ms) == {"harris", "select", "track", "locate", "cluster", "guidance"}
    for i in range(1, 120):
        r = pipeline.process(frames[i], float(telemetry[i]["time"]), _pose(telemetry[i]))
    assert r.counts["located"] + r.counts["waiting"] > 0
    assert len(r.points) > 0


def test_bad_input_is_an_error_that_changes_nothing(flight):
    _, frames, telemetry = flight
    pipeline = sightline.Pipeline(SHORT, overrides=OVERRIDES)
    for i in range(3):
        pipeline.process(frames[i], float(telemetry[i]["time"]), _pose(telemetry[i]), _state(telemetry[i]))
    good_time, good_pose, good_state = float(telemetry[3]["time"]), _pose(telemetry[3]), _state(telemetry[3])
    # (A NaN pose cannot be made in Python: sightline.Pose refuses it itself.)
    with pytest.raises(sightline.Error, match="time is not finite"):
        pipeline.process(frames[3], float("nan"), good_pose, good_state)
    with pytest.raises(sightline.Error, match="before the last frame"):
        pipeline.process(frames[3], 0.0, good_pose, good_state)
    with pytest.raises(sightline.Error, match="state"):
        pipeline.process(frames[3], good_time, good_pose)
    with pytest.raises(TypeError, match="frame"):
        pipeline.process(frames[3].astype(np.float32), good_time, good_pose, good_state)
    with pytest.raises(TypeError, match="pose"):
        pipeline.process(frames[3], good_time, (0, 0, 0), good_state)
    r = pipeline.process(frames[3], good_time, good_pose, good_state)
    assert r.frame == 3


def test_parameters_come_from_the_scenario_with_errors_naming_the_key():
    with pytest.raises(sightline.Error, match="mapping.cluster_threshold"):
        sightline.Pipeline(overrides={"mapping.cluster_threshold": -1})
    with pytest.raises(sightline.Error, match="bogus"):
        sightline.Pipeline(overrides={"mapping.bogus": 1})
    with pytest.raises(TypeError, match="terrain"):
        sightline.Pipeline(terrain="flat")
    camera = sightline.Camera.from_fov(320, 240, math.radians(60))
    p = sightline.Pipeline(camera=camera, waypoints=[], terrain=sightline.Terrain.flat(0.0), backend="scalar")
    assert (p.camera.width, p.camera.height, p.backend) == (320, 240, "scalar")
    with pytest.raises(sightline.Error, match="the frame is 640x480, the camera's images 320x240"):
        p.process(np.zeros((480, 640), np.uint8), 0.0, sightline.Pose())
    p.process(np.zeros((240, 320), np.uint8), 0.0, sightline.Pose())


def test_feature_localizer_localises_a_trackers_tracks_on_the_building(flight):
    _, frames, telemetry = flight
    camera = sightline.Camera.from_fov(640, 480, math.radians(60))
    with pytest.raises(sightline.Error, match="min_observations"):
        sightline.FeatureLocalizer(camera, min_observations=1)
    pipeline = sightline.Pipeline(SHORT, waypoints=[], overrides=OVERRIDES)
    localizer = sightline.FeatureLocalizer(pipeline.camera, pipeline.gimbal, max_range=120.0)
    assert localizer.counts == dict(located=0, waiting=0, epipolar_rejected=0, reprojection_rejected=0, failed=0)
    tracker = sightline.Tracker(min_relative_strength=1e-4)
    located = []
    for i in range(len(frames)):
        tracks = tracker.update(frames[i])
        located += [(*f.point, f.range) for f in localizer.update(i, float(telemetry[i]["time"]), _pose(telemetry[i]), tracks)]
        assert set(localizer.rejected.tolist()) <= {t.id for t in tracks}
    with pytest.raises(sightline.Error, match="frame"):
        localizer.update(len(frames) + 5, 99.0, _pose(telemetry[-1]), tracker.tracks)
    assert localizer.totals["located"] == len(located) > 100
    assert len(localizer.map) > 0
    # The scene: an 80 m square building, 60 m tall, at the origin, on flat ground at 0. Nearly
    # every point lies on one or the other (within 10% of its range), most on the building the flight
    # approaches. (This flight, deterministic: 72% and 89%; given the poses of the frames 5 later,
    # 77% on either.)
    points = np.array(located)
    on_building = (np.abs(points[:, 0]) <= 45) & (np.abs(points[:, 1]) <= 45) & (points[:, 2] >= -65) & (points[:, 2] <= 1)
    on_ground = np.abs(points[:, 2]) <= np.maximum(2.0, 0.1 * points[:, 3])
    assert on_building.mean() > 0.6, on_building.mean()
    assert (on_building | on_ground).mean() > 0.85, (on_building | on_ground).mean()
