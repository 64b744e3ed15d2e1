"""Short closed-loop encounters of each kind the avoidance must survive (issue 21): a ridge of known
terrain too close to out-climb at once, a hill of known terrain below the flight, a wall longer than
any turn, a field of buildings, a strong crosswind, and the path as 25 m legs. Each flies
scenarios/paper_short.yaml's vehicle and camera (320 x 240, 15 frames/s) until the last waypoint
and asserts no collision, the clearance and what the summary says happened. A run is a pure
function of its scenario (seed included), so none of these can pass or fail by chance.
"""

import pathlib

import pytest

import sightline

REPO = pathlib.Path(__file__).resolve().parents[2]
PAPER_SHORT = REPO / "scenarios" / "paper_short.yaml"
MARGIN = 25.0  # paper_short's avoidance.safety_margin (paper.yaml's)


def fly(tmp_path, **overrides):
    summary = sightline.simulate(PAPER_SHORT, tmp_path, video=False, duration_s=90, **overrides)
    assert summary["scenario"]["avoidance"]["safety_margin"] == MARGIN
    return summary


def terrain(png, **geometry):
    return {"kind": "heightmap", "path": f"terrain/{png}", "texture": "noise", **geometry}


def box(north, east, size_north, size_east, height=70):
    return {"shape": "box", "north": north, "east": east, "size_north": size_north, "size_east": size_east,
            "height": height, "texture": "noise"}


def test_a_ridge_too_close_to_out_climb_is_turned_from_then_climbed_over(tmp_path):
    s = fly(tmp_path, obstacles=[], vehicle__start__east=-150, waypoints=[[0, -150, 40], [0, 400, 40]],
            terrain=terrain("ridge.png", cell_size=5, height_scale=0.01, origin_north=800, origin_east=-500))
    assert not s["collided"] and s["collision"] is None
    assert s["reached_final_waypoint"]
    assert s["terrain_guard"]["turning_s"] > 0 and s["terrain_guard"]["climbing_s"] > 0
    assert s["terrain_guard"]["escapes"] == 0  # a turn cleared: no escape without a way
    assert s["min_terrain_clearance_m"]["slant"] >= 15 / 2  # half the terrain clearance


def test_a_hill_below_the_flight_is_climbed_to_keep_the_terrain_clearance(tmp_path):
    # The 75 m hill scaled to 30 m, under a 40 m flight: 10 m over it is under the 15 m clearance.
    s = fly(tmp_path, obstacles=[], vehicle__start__east=-250, waypoints=[[0, -250, 40], [0, 350, 40]],
            terrain=terrain("hill.png", cell_size=2.5, height_scale=0.004, origin_north=350, origin_east=-400))
    assert not s["collided"] and s["reached_final_waypoint"]
    assert s["terrain_guard"]["climbing_s"] > 0
    assert s["min_terrain_clearance_m"]["vertical"] >= 15 - 1.0


def test_a_wall_longer_than_a_turn_is_flown_round(tmp_path):
    s = fly(tmp_path, obstacles=[box(20, 0, 300, 8)], vehicle__start__east=-200,
            waypoints=[[0, -200, 40], [0, 350, 40]])
    assert not s["collided"] and s["reached_final_waypoint"]
    assert s["min_clearance_m"] >= MARGIN / 2
    # One avoidance, round the grown model of the wall: it began at the first cluster (about 10 m) and
    # took the wall as it was seen, to 107 m (a mean of 81 m over the avoidance).
    assert len(s["avoidance"]) == 1
    assert s["avoidance"][0]["cylinder"]["radius"] > 60


def test_a_field_of_buildings(tmp_path):
    field = [box(-30, 0, 25, 25), box(40, 120, 30, 30), box(-20, 230, 25, 25)]
    s = fly(tmp_path, obstacles=field, vehicle__start__east=-200, waypoints=[[0, -200, 40], [0, 450, 40]])
    assert not s["collided"] and s["reached_final_waypoint"]
    assert s["min_clearance_m"] >= MARGIN / 2
    assert len(s["avoidance"]) >= 2
    # Each avoidance carries its own cylinder: no mean over different buildings.
    centres = [(a["cylinder"]["center_n"], a["cylinder"]["center_e"]) for a in s["avoidance"] if a["cylinder"]]
    assert len({round(e, -1) for _, e in centres}) >= 2


def test_a_strong_crosswind_crabs_beyond_the_field_of_view_and_still_avoids(tmp_path):
    # 7.8 m/s from the north on 13 m/s: a 37 degree crab, past the 30 degree half field of view.
    s = fly(tmp_path, obstacles=[box(10, 0, 60, 60)], vehicle__wind=[-7.8, 0], vehicle__start__east=-200,
            waypoints=[[0, -200, 40], [0, 350, 40]])
    assert not s["collided"] and s["reached_final_waypoint"]
    assert s["min_clearance_m"] >= MARGIN / 2
    assert s["track_outside_view_s"] > 10


def test_a_path_of_short_legs_avoids_as_one_leg_does(tmp_path):
    legs = [[0, east, 40] for east in range(-200, 351, 25)]
    one = fly(tmp_path / "one", obstacles=[box(5, 0, 60, 60)], waypoints=[legs[0], legs[-1]])
    many = fly(tmp_path / "many", obstacles=[box(5, 0, 60, 60)], waypoints=legs)
    for s in (one, many):
        assert not s["collided"] and s["reached_final_waypoint"]
        assert s["min_clearance_m"] >= MARGIN / 2
    assert len(many["avoidance"]) == len(one["avoidance"]) >= 1
    assert [a["direction"] for a in many["avoidance"]] == [a["direction"] for a in one["avoidance"]]
    assert many["avoidance"][0]["began_s"] == pytest.approx(one["avoidance"][0]["began_s"], abs=0.5)
    assert many["min_clearance_m"] == pytest.approx(one["min_clearance_m"], abs=5.0)
