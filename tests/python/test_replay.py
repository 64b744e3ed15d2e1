"""sightline.replay and sightline.record (issue 12): a recorded flight replays to the live run's
features, cylinders and decisions bit for bit; PX4 ulog2csv files made from it give the same within
the rounding of microsecond timestamps and quaternions; an image sequence with an fps replays like
the video; every bad input is a ValueError naming the problem, before any frame is processed."""

import csv
import math
import pathlib
import shutil

import numpy as np
import pytest

import sightline

SHORT = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "paper_short.yaml"
# 20 s of the short flight: the avoidance begins at 7.5 s and ends at 15.5 s; telemetry noise on, so
# the recording must carry the noisy values the pipeline saw.
OVERRIDES = {"duration_s": 20, "telemetry_noise.position_m": 0.05, "telemetry_noise.attitude_deg": 0.02}


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    base = tmp_path_factory.mktemp("replay")
    live, rec = base / "live", base / "rec"
    summary = sightline.record(SHORT, rec, live, overrides=OVERRIDES)
    assert summary["avoidance"], "the short flight should avoid the building within 20 s"
    return base, live, rec


def _inputs(rec):
    return dict(video=rec / "video.mkv", telemetry=rec / "telemetry.csv", calibration=rec / "calibration.yaml",
                mount=rec / "mount.yaml", waypoints=rec / "waypoints.csv", settings=rec / "settings.json")


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_recorded_flight_replays_bit_for_bit(flight):
    base, live, rec = flight
    out = base / "replayed"
    result = sightline.replay(**_inputs(rec), out_dir=out)
    for name in ("cylinders.csv", "decisions.csv"):
        assert (out / name).read_bytes() == (live / name).read_bytes(), name
    same = ("id", "north", "east", "down", "track_length", "observations", "frame")
    live_features = [{k: r[k] for k in same} for r in _rows(live / "features.csv")]
    assert [{k: r[k] for k in same} for r in _rows(out / "features.csv")] == live_features
    assert len(live_features) > 50
    # The arrays are the files' columns.
    f = result["features"]
    assert f["id"].tolist() == [int(r["id"]) for r in live_features]
    assert f["north"].tolist() == [float(r["north"]) for r in live_features]
    d = result["decisions"]
    assert d["avoiding"].any() and not d["avoiding"].all()
    live_decisions = _rows(live / "decisions.csv")
    assert d["command_course"].tolist() == [float(r["command_course"]) for r in live_decisions]
    assert result["summary"]["frames"] == len(live_decisions)
    assert {"features.csv", "cylinders.csv", "decisions.csv", "trajectory.csv", "overhead.png", "summary.json"} <= {
        p.name for p in out.iterdir()}
    assert not [p for p in out.iterdir() if p.name.startswith(".")], "temporary files left behind"


def _px4_folder(rec, folder):
    """vehicle_local_position and vehicle_attitude as PX4's ulog2csv writes them: timestamp in
    microseconds, x/y/z NED, vx/vy, q[0..3] (w, x, y, z) body to NED."""
    folder.mkdir()
    rows = _rows(rec / "telemetry.csv")
    rows.append(dict(rows[-1], time=str(float(rows[-1]["time"]) + 1 / 15)))  # the log outlasts the video
    with open(folder / "flight_vehicle_local_position_0.csv", "w", encoding="utf-8") as f:
        f.write("timestamp,x,y,z,vx,vy,vz,xy_valid\n")
        for r in rows:
            course, speed = float(r["course_rad"]), float(r["ground_speed"])
            f.write(f"{round(float(r['time']) * 1e6)},{r['north']},{r['east']},{r['down']},"
                    f"{speed * math.cos(course)!r},{speed * math.sin(course)!r},0,1\n")
    with open(folder / "flight_vehicle_attitude_0.csv", "w", encoding="utf-8") as f:
        f.write("timestamp,q[0],q[1],q[2],q[3],delta_q_reset[0]\n")
        for r in rows:
            roll, pitch, yaw = (float(r[k]) / 2 for k in ("roll_rad", "pitch_rad", "yaw_rad"))
            cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
            q = (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)
            f.write(f"{round(float(r['time']) * 1e6)}," + ",".join(repr(v) for v in q) + ",0\n")
    # A setpoint topic beside it must not be taken for the estimate.
    (folder / "flight_vehicle_local_position_setpoint_0.csv").write_text("timestamp,x\n0,1e9\n")
    return folder


def test_px4_ulog2csv_folder_gives_the_same_result(flight):
    base, live, rec = flight
    native = sightline.replay(**_inputs(rec))
    px4 = sightline.replay(**dict(_inputs(rec), telemetry=_px4_folder(rec, base / "px4")))
    # Microsecond timestamps put a frame up to 0.5 us off its sample, so interpolation and slerp (and
    # the Euler -> quaternion -> Euler round trip) move the poses slightly; triangulation magnifies
    # that. Measured: features 0.09 mm, cylinders 0.03 mm, commanded course 2e-4 degrees apart, with
    # the same tracks, cylinders and modes; since the avoided model grows (it keeps the largest
    # circle seen, so a difference persists instead of averaging out) the course is 1.3e-3 degrees
    # apart. Held to 1 mm and 5e-3 degrees.
    a, b = native["features"], px4["features"]
    assert a["id"].tolist() == b["id"].tolist()
    for k in ("north", "east", "down"):
        np.testing.assert_allclose(b[k], a[k], atol=1e-3, rtol=0)
    a, b = native["cylinders"], px4["cylinders"]
    assert a["frame"].tolist() == b["frame"].tolist() and a["label"].tolist() == b["label"].tolist()
    assert a["avoided"].tolist() == b["avoided"].tolist()
    for k in ("center_n", "center_e", "radius", "top"):
        np.testing.assert_allclose(b[k], a[k], atol=1e-3, rtol=0)
    a, b = native["decisions"], px4["decisions"]
    assert a["avoiding"].tolist() == b["avoiding"].tolist()
    np.testing.assert_allclose(b["command_course"], a["command_course"], atol=5e-3, rtol=0)


def test_image_sequence_needs_fps_and_replays_like_the_video(flight):
    cv2 = pytest.importorskip("cv2")
    base, live, rec = flight
    frames = base / "frames"
    frames.mkdir()
    capture = cv2.VideoCapture(str(rec / "video.mkv"))
    for i in range(30):
        ok, image = capture.read()
        assert ok
        cv2.imwrite(str(frames / f"frame_{i:04d}.png"), cv2.cvtColor(image, cv2.COLOR_BGR2GRAY))
    pattern = frames / "frame_%04d.png"
    with pytest.raises(ValueError, match="image sequence.*--fps"):
        sightline.replay(**dict(_inputs(rec), video=pattern))
    result = sightline.replay(**dict(_inputs(rec), video=pattern), fps=15)
    live_rows = [r for r in _rows(live / "decisions.csv") if int(r["frame"]) < 30]
    assert result["decisions"]["command_course"].tolist() == [float(r["command_course"]) for r in live_rows]
    assert result["summary"]["frames"] == 30


def _bad(rec, tmp_path, match, **changes):
    out = tmp_path / "bad-out"
    with pytest.raises(ValueError, match=match):
        sightline.replay(**dict(_inputs(rec), **changes), out_dir=out)
    assert not out.exists(), "a failed replay left its output folder"


def _edited_telemetry(rec, tmp_path, edit):
    lines = (rec / "telemetry.csv").read_text().splitlines()
    path = tmp_path / "telemetry.csv"
    path.write_text("\n".join(edit(lines)) + "\n")
    return path


def test_bad_inputs_are_clear_errors_before_processing(flight, tmp_path):
    base, live, rec = flight
    _bad(rec, tmp_path, "video .*nowhere.mkv does not exist", video=tmp_path / "nowhere.mkv")
    (tmp_path / "text.mkv").write_text("not a video")
    _bad(rec, tmp_path, "cannot be opened by OpenCV's VideoCapture", video=tmp_path / "text.mkv")
    _bad(rec, tmp_path, "telemetry .* does not exist", telemetry=tmp_path / "none.csv")
    _bad(rec, tmp_path, "calibration .* does not exist", calibration=tmp_path / "none.yaml")
    no_yaw = _edited_telemetry(rec, tmp_path, lambda ls: [",".join(c for i, c in enumerate(l.split(",")) if i != 6) for l in ls])
    _bad(rec, tmp_path, "missing attitude columns: needs roll_rad,pitch_rad,yaw_rad", telemetry=no_yaw)
    swapped = _edited_telemetry(rec, tmp_path, lambda ls: ls[:3] + [ls[4], ls[3]] + ls[5:])
    _bad(rec, tmp_path, r"telemetry.csv:5: column 'time': time .* is not after the previous row's .* \(time must increase\)",
         telemetry=swapped)
    no_course = _edited_telemetry(rec, tmp_path, lambda ls: [",".join(l.split(",")[:7]) for l in ls])
    _bad(rec, tmp_path, "avoidance decisions need the vehicle's course", telemetry=no_course)
    calibration = (rec / "calibration.yaml").read_text().replace("image_width: 320", "image_width: 640")
    (tmp_path / "calibration.yaml").write_text(calibration)
    _bad(rec, tmp_path, "is for 640x240 images, but the video's frames are 320x240", calibration=tmp_path / "calibration.yaml")
    (tmp_path / "nomatrix.yaml").write_text("%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\n")
    _bad(rec, tmp_path, "missing camera_matrix", calibration=tmp_path / "nomatrix.yaml")
    _bad(rec, tmp_path, r"frame 0 at video time 0 s \(telemetry time 1000 s .*\) is outside the telemetry log", time_offset=1000)
    (tmp_path / "mount.yaml").write_text("azimuth_deg: 0\nelevaton_deg: 5\n")
    _bad(rec, tmp_path, "mount.yaml:2: elevaton_deg", mount=tmp_path / "mount.yaml")
    with pytest.raises(TypeError, match="terrain"):
        sightline.replay(**_inputs(rec), terrain=[1, 2])


def test_gimbal_columns_take_the_moving_gimbal_path(flight, tmp_path):
    """Gimbal angles in the telemetry (here the recorded mount's zeros) go through the pose of an
    equivalent fixed camera, a rotation round trip: the same result to rounding."""
    base, live, rec = flight
    lines = (rec / "telemetry.csv").read_text().splitlines()
    telemetry = tmp_path / "gimbal.csv"
    telemetry.write_text("\n".join([lines[0] + ",gimbal_azimuth_deg,gimbal_elevation_deg"] + [l + ",0,0" for l in lines[1:]]) + "\n")
    native = sightline.replay(**_inputs(rec))
    gimbal = sightline.replay(**dict(_inputs(rec), telemetry=telemetry))
    assert gimbal["features"]["id"].tolist() == native["features"]["id"].tolist()
    for k in ("north", "east", "down"):
        np.testing.assert_allclose(gimbal["features"][k], native["features"][k], atol=1e-6, rtol=0)
    assert gimbal["decisions"]["avoiding"].tolist() == native["decisions"]["avoiding"].tolist()
