"""sightline.simulate / scenario / figures and `python3 -m sightline fly`.

The figures are tested on small synthetic run folders (the columns of sightline/sim/flight.hpp), so
they do not depend on the simulator; the rest flies scenarios/paper_short.yaml for a few seconds.
"""

import json
import os
import pathlib
import subprocess
import sys

import pytest

import sightline

REPO = pathlib.Path(__file__).resolve().parents[2]
PAPER_SHORT = REPO / "scenarios" / "paper_short.yaml"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIGURES = ("overhead.png", "profile.png", "features_face.png", "error_range.png")

# Short flights on small frames: seconds of CPU time, not minutes.
SHORT = {"duration_s": 2, "camera__width": 160, "camera__height": 120, "camera__frame_rate": 10}
SUMMARY_KEYS = {"collided", "reached_final_waypoint", "min_clearance_m", "frames", "fps", "stages_ms", "features",
                "cylinder", "avoidance", "scenario", "seed", "version"}

TRAJECTORY_COLUMNS = ("frame,time,north,east,altitude,course,heading,roll,pitch,airspeed,ground_speed,reported_north,"
                      "reported_east,reported_altitude,reported_yaw,reported_pitch,reported_roll,command_course,"
                      "command_altitude,command_airspeed,mode,clearance")
FEATURE_COLUMNS = "id,north,east,down,true_north,true_east,true_down,true_object,error,range,track_length,observations,frame"
CYLINDER_COLUMNS = "frame,time,label,count,center_n,center_e,radius,top,bottom,avoided"
OBSTACLE_COLUMNS = "index,shape,north,east,size_north,size_east,radius,yaw_deg,base,top"


def write_run(folder, avoided=True, features=True):
    """A synthetic run: a flight east past a 30 deg yawed box and a cylinder, with or without an avoidance."""
    folder.mkdir(parents=True, exist_ok=True)
    rows = [TRAJECTORY_COLUMNS]
    for i in range(40):
        mode = "avoiding" if avoided and 15 <= i < 30 else "following"
        north = 0.0 if mode == "following" else -40.0 * ((i - 15) / 15) * (1 - (i - 15) / 15) * 4
        east = -200 + 10 * i
        clearance = "" if i % 7 == 0 else f"{abs(east) + 1:.1f}"
        rows.append(f"{i},{i / 10},{north},{east},40,90,90,0,0,13,13,{north},{east},40,90,0,0,90,40,13,{mode},{clearance}")
    (folder / "trajectory.csv").write_text("\n".join(rows) + "\n")
    rows = [FEATURE_COLUMNS]
    if features:
        for i in range(30):
            true_n, true_e = -40 + 80 * i / 29, -40.0
            obj, error = (1, f"{0.1 * i:.2f}") if i < 25 else (-1, "")  # the last ones with no truth (sky)
            rows.append(f"{i},{true_n + 0.5},{true_e - 0.2 * i},-20,{true_n},{true_e},-20,{obj},{error},{40 + 5 * i},"
                        f"{5 + i},{3 + i % 4},{100 + i}")
        rows.append("99,5,-300,-1,2,-305,0,0,3.5,80,9,4,120")  # a terrain point
    (folder / "features.csv").write_text("\n".join(rows) + "\n")
    rows = [CYLINDER_COLUMNS]
    for i in range(12):
        rows.append(f"{100 + i},{10 + i / 10},0,{20 + i},{1.5 * i / 11},{-2 + i / 11},{45 + i / 3},55,,"
                    f"{1 if avoided and i >= 3 else 0}")
    (folder / "cylinders.csv").write_text("\n".join(rows) + "\n")
    (folder / "obstacles.csv").write_text("\n".join([
        OBSTACLE_COLUMNS, "0,box,0,0,80,80,,30,0,60", "1,cylinder,120,150,,,15,0,0,35"]) + "\n")
    summary = {
        "collided": False, "reached_final_waypoint": True, "min_clearance_m": 12.5, "frames": 40, "duration_s": 4.0,
        "fps": 25.0, "stages_ms": {"render": 1.0},
        "features": {"localized": 30 if features else 0, "outlier_fraction": 0.1, "median_error_m": 1.2,
                     "error_by_range": [
                         {"from_m": 0, "to_m": 50, "count": 3 if features else 0, "median_error_m": 0.3},
                         {"from_m": 50, "to_m": 100, "count": 0, "median_error_m": 0},
                         {"from_m": 100, "to_m": 150, "count": 10 if features else 0, "median_error_m": 1.8}]},
        "cylinder": {"center_n": 1.0, "center_e": -1.5, "radius": 47, "top": 55, "bottom": None, "frames": 9}
        if avoided else None,
        "cylinder_truth": None,
        "avoidance": [{"began_s": 1.5, "resumed_s": 3.0, "direction": "clockwise", "orbit_radius_m": 62.0}]
        if avoided else [],
        "seed": 1, "version": "test",
        "scenario": {"name": "synthetic", "waypoints": [[0, -200, 40], [0, 250, 40]]},
    }
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))
    return folder


def assert_figures(folder, paths):
    out = folder / "figures"
    assert sorted(p.name for p in paths) == sorted(FIGURES)
    for name in FIGURES:
        data = (out / name).read_bytes()
        assert data.startswith(PNG_SIGNATURE), f"{name} is not a PNG"
        assert len(data) > 5000, f"{name} is suspiciously small ({len(data)} bytes)"
    assert sorted(os.listdir(out)) == sorted(FIGURES), f"temporary files left in {out}: {os.listdir(out)}"


def run_module(*args, cwd):
    package_root = str(pathlib.Path(sightline.__file__).resolve().parents[1])  # absolute: cwd changes
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [package_root, os.environ.get("PYTHONPATH")])))
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600)


# Figures on synthetic runs.

def test_figures_of_a_run_with_an_avoidance(tmp_path):
    run = write_run(tmp_path / "run")
    paths = sightline.figures(run)
    assert all(isinstance(p, pathlib.Path) for p in paths)
    assert_figures(run, paths)


def test_figures_redraw_in_place(tmp_path):
    run = write_run(tmp_path / "run")
    sightline.figures(str(run))
    assert_figures(run, sightline.figures(str(run)))


def test_figures_without_avoidance_or_features(tmp_path):
    run = write_run(tmp_path / "plain", avoided=False)
    assert_figures(run, sightline.figures(run))
    bare = write_run(tmp_path / "bare", avoided=False, features=False)
    assert_figures(bare, sightline.figures(bare))


def test_figures_of_a_missing_folder(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        sightline.figures(tmp_path / "nowhere")


def test_figures_module_command(tmp_path):
    run = write_run(tmp_path / "run")
    done = run_module("sightline.figures", str(run), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr, done.stderr
    assert_figures(run, [run / "figures" / name for name in FIGURES])
    missing = run_module("sightline.figures", str(tmp_path / "nowhere"), cwd=tmp_path)
    assert missing.returncode == 2
    assert "does not exist" in missing.stderr


def test_figures_module_stays_callable(tmp_path):
    import importlib

    module = importlib.import_module("sightline.figures")
    assert isinstance(module, type(sys))
    run = write_run(tmp_path / "run")
    assert_figures(run, sightline.figures(run))  # whether the name holds the function or the module
    assert_figures(run, module(run))
    assert callable(module.main)


# The simulator.

def test_paper_short_exists():
    assert PAPER_SHORT.is_file(), f"{PAPER_SHORT} is missing"


def test_simulate_paper_short(tmp_path):
    calls = []
    out = tmp_path / "run"
    summary = sightline.simulate(PAPER_SHORT, out, backend="scalar", threads=2, progress=calls.append, **SHORT)
    assert SUMMARY_KEYS <= set(summary), f"missing keys: {SUMMARY_KEYS - set(summary)}"
    assert summary["frames"] == 20
    assert summary["scenario"]["name"] == "paper_short"
    assert summary["scenario"]["camera"]["width"] == 160
    assert calls and calls[0]["frame"] == 0
    assert {"frame", "time", "fps", "avoiding", "message", "event"} <= set(calls[0])
    for name in ("summary.json", "trajectory.csv", "features.csv", "cylinders.csv", "obstacles.csv"):
        assert (out / name).is_file(), name
    assert not (out / "overlay.mp4").exists()  # video is off by default
    assert json.loads((out / "summary.json").read_text())["frames"] == summary["frames"]
    assert_figures(out, sightline.figures(out))


def test_simulate_writes_nothing_without_out_dir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    summary = sightline.simulate(str(PAPER_SHORT), **SHORT)
    assert summary["frames"] == 20
    assert os.listdir(tmp_path) == []


def test_simulate_dict_and_yaml_string():
    text = PAPER_SHORT.read_text()
    from_text = sightline.simulate(text, overrides={"duration_s": 1, "camera.width": 160, "camera.height": 120})
    assert from_text["scenario"]["camera"]["width"] == 160
    as_dict = {"name": "from_dict", "duration_s": 1, "camera": {"width": 160, "height": 120, "frame_rate": 10}}
    from_dict = sightline.simulate(as_dict)
    assert from_dict["frames"] == 10
    assert from_dict["scenario"]["name"] == "from_dict"


def test_scenario_as_run():
    default = sightline.scenario()
    assert default["name"] == "paper"
    changed = sightline.scenario(PAPER_SHORT, camera__width=200, overrides={"seed": 7})
    assert changed["name"] == "paper_short"
    assert changed["camera"]["width"] == 200
    assert changed["seed"] == 7
    # The scenario as run goes back in and gives the same scenario.
    assert sightline.scenario(changed) == changed


def test_bad_override_names_the_key():
    with pytest.raises(ValueError, match="camera.width"):
        sightline.scenario(camera__width=-5)
    with pytest.raises(ValueError, match="no_such_key"):
        sightline.simulate(PAPER_SHORT, no_such_key=1)
    with pytest.raises(ValueError, match="does not exist"):
        sightline.simulate("no/such/scenario.yaml")
    with pytest.raises(ValueError, match="backend"):
        sightline.simulate(PAPER_SHORT, backend="warp", **SHORT)


def test_progress_is_throttled_and_the_gil_released():
    import threading
    import time

    calls, result = [], {}
    flight = threading.Thread(target=lambda: result.update(sightline.simulate(
        PAPER_SHORT, duration_s=8, camera__frame_rate=15, progress=calls.append)))
    gaps, last = [], time.perf_counter()
    start = last
    flight.start()
    while flight.is_alive():  # this thread keeps running Python while the other one flies
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
        time.sleep(0.001)
    flight.join()
    wall_s = time.perf_counter() - start
    assert result["frames"] == 120
    # A flight holding the GIL would stall this thread for about the whole flight; a loaded machine
    # (ctest -j, a campaign's workers) can delay a 1 ms sleep by a few tenths of a second.
    assert max(gaps) < max(0.25, 0.5 * wall_s), f"the main thread waited {max(gaps):.2f} s of {wall_s:.2f}: is the GIL held while flying?"
    # Frame 0, the mode changes and one call per 0.5 s of wall time, not one per frame.
    assert calls[0]["frame"] == 0
    assert len(calls) <= 2 + sum(c["event"] for c in calls) + wall_s / 0.5, (len(calls), wall_s)


def test_progress_exception_stops_the_flight(tmp_path):
    def fail(progress):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        sightline.simulate(PAPER_SHORT, tmp_path / "run", progress=fail, **SHORT)
    assert not (tmp_path / "run").exists()


def test_error_range_keeps_its_axes_to_the_range_of_interest(tmp_path):
    """A feature on the horizon (true point 100 km away, error 100 km) and the scorer's open last
    range bin (400 m to 1e9 m) must not stretch the axes: the figure shows the range of interest and
    says what it leaves out."""
    import importlib

    from matplotlib.figure import Figure

    figures_module = importlib.import_module("sightline.figures")  # the module (sightline.figures is the function)

    run = write_run(tmp_path / "run")
    with open(run / "features.csv", "a", encoding="utf-8") as f:
        f.write("98,40,0,-40,1e5,0,-40,0,100000,100000,9,4,130\n")
    summary = json.loads((run / "summary.json").read_text())
    summary["features"]["error_by_range"].append({"from_m": 400, "to_m": 1e9, "count": 1, "median_error_m": 1e5})
    (run / "summary.json").write_text(json.dumps(summary))
    fig = figures_module._error_range(Figure, figures_module._Run(run))
    ax = fig.axes[0]
    assert ax.get_xlim()[1] <= 400 and ax.get_ylim()[1] < 10, (ax.get_xlim(), ax.get_ylim())
    texts = " ".join(t.get_text() for t in fig.texts)
    assert "1 features beyond 400 m" in texts and "100,000" in texts, texts
    assert all(x <= 400 for line in ax.lines for x in line.get_xdata())


# python3 -m sightline fly.

def test_module_fly(tmp_path):
    sets = ["--set", "duration_s=2", "--set", "camera.width=160", "--set", "camera.height=120",
            "--set", "camera.frame_rate=10"]
    done = run_module("sightline", "fly", str(PAPER_SHORT), *sets, "--no-video", "--out", "tmp", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    out = tmp_path / "tmp"
    assert json.loads((out / "summary.json").read_text())["frames"] == 20
    assert "Flew 20 frames" in done.stdout and "Results in tmp/" in done.stdout
    assert_figures(out, [out / "figures" / name for name in FIGURES])


def test_module_fly_default_folder(tmp_path):
    done = run_module("sightline", "fly", str(PAPER_SHORT), "--set", "duration_s=1", "--set", "camera.width=160",
                      "--set", "camera.height=120", "--quiet", "--no-figures", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    (folder,) = (tmp_path / "runs").iterdir()
    assert folder.name.startswith("paper_short-")
    assert (folder / "summary.json").is_file()


def test_module_fly_bad_input(tmp_path):
    missing = run_module("sightline", "fly", "no_such.yaml", "--out", "out", cwd=tmp_path)
    assert missing.returncode == 2
    assert "no_such.yaml" in missing.stderr and "does not exist" in missing.stderr
    bad_set = run_module("sightline", "fly", str(PAPER_SHORT), "--set", "camera.width=-3", "--out", "out",
                         cwd=tmp_path)
    assert bad_set.returncode == 2
    assert "camera.width" in bad_set.stderr
    assert os.listdir(tmp_path) == []


def test_module_is_the_program_itself(tmp_path):
    """python3 -m sightline runs the C++ program's own commands: the same help, the same exit codes
    and the same files as build/bindings/cli/sightline, byte for byte."""
    program = pathlib.Path(sightline.__file__).resolve().parents[2] / "bindings" / "cli" / "sightline"
    assert program.is_file(), f"the sightline program is not beside the package: {program}"
    for args in (["fly", "--help"], ["replay", "--help"], ["--version"]):
        module = run_module("sightline", *args, cwd=tmp_path)
        # (argv[0] "sightline", as the module names it: CLI11 prints argv[0] in its usage lines)
        direct = subprocess.run(["sightline", *args], executable=str(program), cwd=tmp_path, capture_output=True,
                                text=True, timeout=60)
        assert (module.returncode, module.stdout) == (direct.returncode, direct.stdout), args
    sets = ["--set", "duration_s=3", "--set", "camera.width=320", "--set", "camera.height=240", "--no-video",
            "--no-figures", "--quiet"]
    module = run_module("sightline", "fly", str(PAPER_SHORT), *sets, "--out", "module", cwd=tmp_path)
    direct = subprocess.run([str(program), "fly", str(PAPER_SHORT), *sets, "--out", "direct"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=600)
    assert module.returncode == direct.returncode == 0, module.stderr + direct.stderr
    for name in ("trajectory.csv", "features.csv", "cylinders.csv", "decisions.csv", "obstacles.csv"):
        assert (tmp_path / "module" / name).read_bytes() == (tmp_path / "direct" / name).read_bytes(), name
    bad = ["fly", "no_such.yaml", "--out", "bad"]
    module = run_module("sightline", *bad, cwd=tmp_path)
    direct = subprocess.run(["sightline", *bad], executable=str(program), cwd=tmp_path, capture_output=True,
                            text=True, timeout=60)
    assert module.returncode == direct.returncode == 2
    assert module.stderr == direct.stderr and "no_such.yaml" in module.stderr


def test_the_overhead_view_fits_the_scene_not_obstacles_parked_far_away(tmp_path):
    # A campaign parks unused obstacles 100 km off: the view holds the path, the waypoints and the
    # obstacles near them, and features beyond it are left out.
    from sightline.figures import _extent, _Run

    folder = write_run(tmp_path / "run")
    near = _extent(_Run(folder))
    with open(folder / "obstacles.csv", "a", encoding="utf-8") as f:
        f.write("2,box,100000,150,20,20,,0,0,60\n")
    parked = _extent(_Run(folder))
    assert parked == near
    east0, east1, north0, north1 = near
    assert east0 <= -200 and east1 >= 250  # the path and waypoints
    assert north0 <= -40 and north1 >= 135  # the box and the cylinder (120 + 15)
    assert north1 - north0 < 1000
