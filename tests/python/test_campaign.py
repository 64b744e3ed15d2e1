"""sightline.campaign: Monte-Carlo campaigns on Dask (the package bindings/python/sightline/campaign/).

A 6-run campaign of short flights on a LocalCluster of 2 workers: every run present once and equal
to the same scenario flown alone with sightline.simulate; a rerun skips them all and gives the same
runs.csv; a worker killed mid-campaign still gives six complete rows; bad campaign files fail, with
file, line and key, before any run.
"""

import csv
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading

import distributed  # python3-distributed, installed by scripts/setup.sh
import pytest

import sightline
from sightline.campaign import fly_run, load_campaign


REPO = pathlib.Path(__file__).resolve().parents[2]

# Six short flights toward a box or a cylinder, 160 x 120 at 10 frames/s for 12 s: about a second
# each, yet long enough to localise features and, for some, to begin an avoidance.
SMALL = f"""
name: small
base: {REPO / "scenarios" / "paper_short.yaml"}
runs: 6
seed: 11
variables:
  kind: {{choice: [box, cylinder]}}
  offset_m: {{uniform: [-30, 30]}}
  airspeed: {{normal: {{mean: 13, sd: 1}}, min: 11, max: 15}}
  targets: {{uniform: [60, 120], integer: true}}
set:
  duration_s: 12
  camera.width: 160
  camera.height: 120
  camera.frame_rate: 10
  vehicle.start.east: -150
  waypoints: [[0, -150, 40], [0, 300, 40]]
  vehicle.airspeed: =airspeed
  obstacles[0].north: =offset_m
  tracking.target_count: =targets
cases:
  kind:
    cylinder:
      obstacles: [{{shape: cylinder, north: =offset_m, east: 0, radius: 25, height: 60}}]
"""

# Every column of runs.csv that is a function of the run alone (all of them: wall-clock figures
# live in campaign.json).
RESULT_COLUMNS = ("collided", "reached_final_waypoint", "min_clearance_m", "frames", "localized", "outlier_fraction",
                  "median_error_m", "avoidances")


def read_runs(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def small_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("campaign") / "small.yaml"
    path.write_text(SMALL, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def reference(small_file, tmp_path_factory):
    """The 6-run campaign on a LocalCluster of 2 workers: (out_dir, result)."""
    out = tmp_path_factory.mktemp("reference")
    result = sightline.campaign(small_file, out, workers=2, figures=True)
    return out, result


def test_every_run_is_present_once_and_equals_simulate_alone(small_file, reference):
    out, result = reference
    rows = read_runs(out / "runs.csv")
    assert [int(r["run"]) for r in rows] == list(range(6))
    assert result["runs"] == 6 and result["errors"] == 0 and result["workers"] == 2
    assert result["engine"]["name"].startswith("dask.distributed")
    assert all(r["status"] in ("ok", "collision") for r in rows)
    spec = load_campaign(small_file)
    kinds = set()
    for row in rows:
        run = spec.run(int(row["run"]))
        assert int(row["seed"]) == run.seed and row["kind"] == run.values["kind"]
        assert float(row["offset_m"]) == run.values["offset_m"]
        kinds.add(row["kind"])
        alone = sightline.simulate(spec.base, threads=1, overrides=run.overrides)
        features = alone["features"]
        expected = {"collided": alone["collided"], "reached_final_waypoint": alone["reached_final_waypoint"],
                    "min_clearance_m": alone["min_clearance_m"], "frames": alone["frames"],
                    "localized": features["localized"], "outlier_fraction": features["outlier_fraction"],
                    "median_error_m": features["median_error_m"], "avoidances": len(alone["avoidance"])}
        for column in RESULT_COLUMNS:
            value = expected[column]
            text = "" if value is None else ("true" if value is True else "false" if value is False else repr(value)
                                             if isinstance(value, float) else str(value))
            assert row[column] == text, (row["run"], column)
        assert int(row["localized"]) > 0  # the flights are long enough to localise something
    assert kinds == {"box", "cylinder"}  # the cases were exercised


def test_journal_figures_and_totals(reference):
    out, result = reference
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert sorted(json.loads(l)["run"] for l in lines) == list(range(6))
    on_disk = json.loads((out / "campaign.json").read_text())
    assert on_disk["runs"] == 6 and on_disk["collisions"] == result["collisions"]
    assert on_disk["this_session"]["runs"] == 6 and on_disk["this_session"]["runs_per_minute"] > 0
    for name in ("success.png", "clearance.png", "cylinder_error.png", "paths.png"):
        assert (out / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".*"))  # no temporary files left behind
    mask = os.umask(0)
    os.umask(mask)
    for path in (out / "runs.csv", out / "campaign.json", out / "figures" / "paths.png"):
        assert path.stat().st_mode & 0o777 == 0o666 & ~mask, path  # as any file made plainly, not mkstemp's 0600


def test_rerun_skips_every_run_and_gives_the_same_rows(small_file, reference):
    out, _ = reference
    before = (out / "runs.csv").read_bytes()
    result = sightline.campaign(small_file, out, workers=2, figures=False)
    assert result["this_session"]["runs"] == 0
    assert (out / "runs.csv").read_bytes() == before
    assert len((out / "runs.jsonl").read_text().splitlines()) == 6


def test_an_interrupted_campaign_finishes_with_the_same_rows(small_file, reference, tmp_path):
    out_ref, _ = reference
    first = sightline.campaign(small_file, tmp_path, runs=2, workers=1, figures=False)
    assert first["runs"] == 2
    # A torn last line, as a crash in the middle of an append leaves it, is ignored.
    with open(tmp_path / "runs.jsonl", "a") as f:
        f.write('{"run": 5, "seed": 1, "valu')
    rest = sightline.campaign(small_file, tmp_path, workers=2, figures=False)
    assert rest["this_session"]["runs"] == 4
    assert (tmp_path / "runs.csv").read_bytes() == (out_ref / "runs.csv").read_bytes()


def test_a_killed_worker_still_gives_six_complete_rows(small_file, reference, tmp_path):
    out_ref, _ = reference
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = distributed.Client(cluster)
    try:
        pids = list(client.run(os.getpid).values())
        killed = threading.Event()

        def kill_one(record):
            if not killed.is_set():  # the first run is done, the other worker is in its second run
                os.kill(pids[0], signal.SIGKILL)
                killed.set()

        result = sightline.campaign(small_file, tmp_path, scheduler=cluster.scheduler_address, progress=kill_one,
                                    figures=False)
    finally:
        client.close()
        cluster.close()
    assert killed.is_set()
    assert result["runs"] == 6 and result["errors"] == 0
    assert (tmp_path / "runs.csv").read_bytes() == (out_ref / "runs.csv").read_bytes()


def test_a_run_that_raises_is_recorded_with_its_error(small_file):
    spec = load_campaign(small_file).run(0)
    spec.overrides = spec.overrides + ["camera.width=-5"]
    record = fly_run(load_campaign(small_file).base, spec)
    assert record["status"] == "error" and "camera.width" in record["error"] and record["run"] == 0


def test_sampling_depends_only_on_seed_and_index(small_file):
    a, b = load_campaign(small_file), load_campaign(small_file)
    for i in (0, 3, 1000):
        ra, rb = a.run(i), b.run(i)
        assert ra.seed == rb.seed and ra.values == rb.values and ra.overrides == rb.overrides
        assert -30 <= ra.values["offset_m"] <= 30 and 11 <= ra.values["airspeed"] <= 15
        assert isinstance(ra.values["targets"], int) and 60 <= ra.values["targets"] <= 120
    assert a.run(0).seed != a.run(1).seed


BAD = [
    ("runs: 6\nspeed: 3\n", "bad.yaml:2: speed: unknown key"),
    ("variables:\n  x: {uniform: [3, 1]}\n", "bad.yaml:2: variables.x.uniform: low must be below high"),
    ("variables:\n  x: {gamma: [3, 1]}\n", "bad.yaml:2: variables.x.gamma: unknown key"),
    ("variables:\n  x: {normal: {mean: 1, sd: 0}}\n", "bad.yaml:2: variables.x.normal: sd must be positive"),
    ("variables:\n  x: {choice: []}\n", "bad.yaml:2: variables.x.choice: choice takes a non-empty list"),
    ("variables:\n  x: {uniform: [0, 1]}\nset:\n  vehicle.airspeed: =y + 1\n",
     "bad.yaml:4: set.vehicle.airspeed: expression 'y + 1' names 'y', which is not a variable"),
    ("set:\n  vehicle.airspeed: =__import__('os')\n", "bad.yaml:2: set.vehicle.airspeed: expression"),
    ("runs: 0\n", "bad.yaml:1: runs: must be an integer in [1, 1000000], got 0"),
    ("base: nowhere.yaml\n", "bad.yaml:1: base: scenario file"),
    ("cases:\n  kind:\n    box: {}\n", "bad.yaml:2: cases.kind: cases belong to a choice variable"),
    ("runs: [1\n", "bad.yaml:2: not valid YAML"),  # the end of the stream, where the list was to close
    # A sampled scenario the simulator refuses: named by the key that set it and the run.
    ("variables:\n  w: {uniform: [-20, -10]}\nset:\n  camera.width: =round(w)\n",
     "bad.yaml:4: set.camera.width: run 0"),
]


@pytest.mark.parametrize("text,message", BAD, ids=[m.split(":")[2].strip() for _, m in BAD])
def test_bad_campaign_files_fail_before_any_run(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    with pytest.raises(sightline.Error) as e:
        sightline.campaign(path, out, workers=1)
    assert message in str(e.value).replace(str(tmp_path) + "/", "")
    assert not out.exists()


def test_missing_campaign_file(tmp_path):
    with pytest.raises(sightline.Error, match="does not exist"):
        sightline.campaign(tmp_path / "none.yaml", tmp_path / "out")


def test_command_line_exit_codes(tmp_path):
    env = dict(os.environ)
    bad = tmp_path / "bad.yaml"
    bad.write_text("runs: -1\n", encoding="utf-8")
    p = subprocess.run([sys.executable, "-m", "sightline", "campaign", str(bad), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 2 and "runs: must be an integer" in p.stderr and not (tmp_path / "o").exists()
    p = subprocess.run([sys.executable, "-m", "sightline", "campaign", "--help"], capture_output=True, text=True,
                       env=env, timeout=60)
    assert p.returncode == 0 and "--scheduler" in p.stdout and "--keep-runs" in p.stdout


def test_the_paths_figure_leaves_out_obstacles_parked_far_from_every_flight():
    # encounters_extended.yaml parks a field's unused boxes 100 km north: drawn, they made
    # paths.png 100 km tall and every path a dot.
    from sightline.campaign.figures import obstacles_near_paths

    def box(north, east, size=20):
        return {"shape": "box", "north": north, "east": east, "size_north": size, "size_east": size, "yaw_deg": 0}

    records = [
        {"path": [[0, -200], [0, 0], [10, 450]], "obstacles": [box(0, 100), box(100000, 50)]},
        {"path": [[0, -150], [-30, 200]], "obstacles": [{"shape": "cylinder", "north": 40, "east": 0, "radius": 20},
                                                      box(100000, 120)]},
        {"path": [], "obstacles": [box(-600, 0)]},  # within reach (650 m of path): kept
    ]
    near = obstacles_near_paths(records)
    assert [(o["north"], o["east"]) for o in near] == [(0, 100), (40, 0), (-600, 0)]
    assert obstacles_near_paths([{"path": [], "obstacles": [box(0, 0)]}]) == []
