"""Guidance in closed loop: the vehicle model's turn radius, waypoint following to the last
waypoint, the orbit law's direction and convergence, avoidance of a cylinder on the path with the
safety margin kept, and errors that name the argument."""

import math

import numpy as np
import pytest

import sightline
import sightline_testing

DT = 0.1


def fly(model, state, command_of, seconds, dt=DT):
    """Steps the model under command_of(state) -> VehicleCommand; returns the states, first included."""
    states = [state]
    for _ in range(int(round(seconds / dt))):
        state = model.step(state, command_of(state), dt)
        states.append(state)
    return states


def positions(states):
    return np.array([[s.north, s.east] for s in states])


# Value classes.


def test_value_classes_and_reprs():
    s = sightline.VehicleState(1, 2, 100, 0.5, 15)
    assert (s.north, s.east, s.altitude, s.course, s.airspeed) == (1, 2, 100, 0.5, 15)
    assert s.heading == 0.5 and s.ground_speed == 15  # still air until a model derives them
    np.testing.assert_array_equal(s.position, [1, 2, -100])
    pose = s.pose()
    np.testing.assert_array_equal(pose.position, [1, 2, -100])
    assert pose.yaw == 0.5
    assert repr(s).startswith("VehicleState(north=1.0, east=2.0, altitude=100.0, course=0.5, airspeed=15.0")
    c = sightline.VehicleCommand(course=1.0, altitude=50, airspeed=14)
    assert repr(c) == "VehicleCommand(course=1.0, altitude=50.0, airspeed=14.0)"
    w = sightline.Waypoint(10, 20, 30)
    np.testing.assert_array_equal(w.position, [10, 20, -30])
    assert repr(w) == "Waypoint(north=10.0, east=20.0, altitude=30.0)"
    s.east = 7.0
    assert s.east == 7.0


def test_wrap_angle_and_gravity():
    assert sightline.wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert sightline.wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert sightline.wrap_angle(math.pi) == pytest.approx(math.pi)
    wrapped = sightline.wrap_angle(np.array([0.0, 7.0, -7.0]))
    np.testing.assert_allclose(wrapped, [0, 7 - 2 * math.pi, -7 + 2 * math.pi])
    assert sightline.GRAVITY == pytest.approx(9.80665)


# The vehicle model.


@pytest.mark.parametrize("airspeed, bank_degrees", [(13.0, 30.0), (20.0, 45.0), (10.0, 20.0)])
def test_turn_radius_is_v_squared_over_g_tan_bank(airspeed, bank_degrees):
    bank = math.radians(bank_degrees)
    model = sightline.VehicleModel(max_bank=bank)
    expected = airspeed**2 / (sightline.GRAVITY * math.tan(bank))
    assert model.min_turn_radius(airspeed) == pytest.approx(expected)
    assert sightline.min_turn_radius(airspeed, bank) == pytest.approx(expected)
    # Fly a full-bank turn (a course command always far to the right) and measure the circle.
    state = sightline.VehicleState(altitude=100, airspeed=airspeed)
    states = fly(model, state, lambda s: sightline.VehicleCommand(s.course + 2.0, 100, airspeed), 60)
    steady = positions(states[len(states) // 2:])
    _, radius = sightline.minimum_enclosing_circle(steady)
    assert radius == pytest.approx(expected, rel=0.01)
    assert states[-1].roll == pytest.approx(bank, rel=1e-6)  # banked at the limit, right wing down
    assert states[-1].course_rate > 0  # clockwise seen from above


def test_model_limits_climb_and_airspeed():
    model = sightline.VehicleModel(max_climb_rate=2.0, min_airspeed=9.0, max_airspeed=20.0)
    assert (model.max_climb_rate, model.min_airspeed, model.max_airspeed) == (2.0, 9.0, 20.0)
    state = sightline.VehicleState(altitude=100, airspeed=15)
    after = model.step(state, sightline.VehicleCommand(0.0, 200.0, 40.0), 10.0)
    assert after.altitude == pytest.approx(120.0, rel=1e-6)  # 2 m/s for 10 s
    assert after.climb_rate == pytest.approx(2.0)
    assert after.pitch == pytest.approx(math.asin(2.0 / after.airspeed))
    assert 15 < after.airspeed <= 20.0 + 1e-9  # commanded 40, clamped to 20


def test_wind_gives_a_crab_angle():
    model = sightline.VehicleModel(wind=(0.0, 5.0))  # from the west
    np.testing.assert_array_equal(model.wind, [0, 5])
    state = model.derive(sightline.VehicleState(course=0.0, airspeed=13), sightline.VehicleCommand(0.0, 0.0, 13))
    assert state.heading == pytest.approx(-math.asin(5 / 13))  # into the wind
    assert state.ground_speed == pytest.approx(math.sqrt(13**2 - 5**2))


@pytest.mark.parametrize(
    "kwargs, name",
    [({"max_bank": 2.0}, "max_bank"), ({"max_bank": 0.0}, "max_bank"), ({"alpha_course": -1.0}, "alpha"),
     ({"min_airspeed": 30.0}, "airspeed"), ({"wind": (20.0, 0.0)}, "wind"), ({"wind": (1.0,)}, "wind"),
     ({"max_climb_rate": math.nan}, "max_climb_rate")],
)
def test_bad_models_are_value_errors(kwargs, name):
    with pytest.raises(ValueError, match=name):
        sightline.VehicleModel(**kwargs)


def test_state_and_step_errors():
    model = sightline.VehicleModel()
    with pytest.raises(ValueError, match="airspeed"):
        sightline.VehicleState(airspeed=-1.0)
    with pytest.raises(ValueError, match="north"):
        sightline.VehicleState(north=math.nan)
    state = sightline.VehicleState()
    with pytest.raises(ValueError, match="airspeed"):
        state.airspeed = 0.0
    with pytest.raises(ValueError, match="airspeed"):
        sightline.VehicleCommand(airspeed=-3.0)
    with pytest.raises(ValueError, match="dt"):
        model.step(state, sightline.VehicleCommand(), 0.0)
    with pytest.raises(ValueError, match="airspeed"):
        model.min_turn_radius(-13.0)
    with pytest.raises(ValueError, match="airspeed"):
        sightline.min_turn_radius(-13.0)
    with pytest.raises(TypeError):
        model.step(state, (0, 0, 13), 0.1)


# Waypoint following.


def test_waypoint_follower_reaches_the_final_waypoint():
    waypoints = [(0, 0, 100), (400, 0, 100), (400, 400, 120), sightline.Waypoint(800, 400, 120)]
    follower = sightline.WaypointFollower(waypoints, chi_inf=1.0, k_path=0.02)
    assert follower.target_index == 1 and not follower.finished
    assert len(follower.waypoints) == 4 and follower.waypoints[3].north == 800
    model = sightline.VehicleModel()
    state = sightline.VehicleState(north=-50, east=60, altitude=90, course=-1.0, airspeed=13)
    targets = []
    states = [state]
    for _ in range(int(300 / DT)):
        command = follower.command(state, 13.0)
        targets.append(follower.target_index)
        if follower.finished:
            break
        state = model.step(state, command, DT)
        states.append(state)
    assert follower.finished, f"still flying to waypoint {follower.target_index} at {state}"
    assert sorted(set(targets)) == [1, 2, 3]
    assert targets == sorted(targets)  # legs in order
    # On the last leg's line when it finished, at its altitude, past the final waypoint.
    assert abs(state.east - 400) < 3.0
    assert state.north >= 800 - 1e-6
    assert state.altitude == pytest.approx(120, abs=1.0)
    # It passed close to every corner.
    track = positions(states)
    for w in [(400, 0), (400, 400)]:
        assert np.min(np.linalg.norm(track - w, axis=1)) < 40


def test_waypoint_follower_errors():
    with pytest.raises(ValueError, match="at least two waypoints"):
        sightline.WaypointFollower([(0, 0, 100)])
    with pytest.raises(ValueError, match="coincide"):
        sightline.WaypointFollower([(0, 0, 100), (0, 0, 50)])
    with pytest.raises(ValueError, match=r"waypoints\[1\] must be finite"):
        sightline.WaypointFollower([(0, 0, 100), (0, math.nan, 50)])
    with pytest.raises(ValueError, match=r"waypoints\[1\]"):
        sightline.WaypointFollower([(0, 0, 100), (10, 0)])
    with pytest.raises(TypeError, match="waypoints"):
        sightline.WaypointFollower("north")
    with pytest.raises(TypeError, match=r"waypoints\[0\]"):
        sightline.WaypointFollower([None, (1, 0, 0)])
    with pytest.raises(ValueError, match="chi_inf"):
        sightline.WaypointFollower([(0, 0, 0), (1, 0, 0)], chi_inf=2.0)
    with pytest.raises(ValueError, match="k_path"):
        sightline.WaypointFollower([(0, 0, 0), (1, 0, 0)], k_path=0.0)
    follower = sightline.WaypointFollower(np.array([[0, 0, 0], [100, 0, 0.0]]))
    with pytest.raises(ValueError, match="airspeed"):
        follower.command(sightline.VehicleState(), -13.0)


# The orbit law.


@pytest.mark.parametrize("direction", [1, -1])
def test_orbit_converges_in_the_chosen_direction(direction):
    model = sightline.VehicleModel()
    orbit = sightline.OrbitController(alpha=model.alpha_course)
    centre, radius = np.array([300.0, 200.0]), 80.0
    state = sightline.VehicleState(altitude=100, course=0.3, airspeed=13)
    states = fly(model, state, lambda s: sightline.VehicleCommand(orbit.command(s, centre, radius, direction), 100, 13),
                 240)
    track = positions(states[-300:]) - centre
    np.testing.assert_allclose(np.linalg.norm(track, axis=1), radius, atol=1.0)
    # Clockwise seen from above (north up, east right) is the angle atan2(east, north) increasing.
    angles = np.unwrap(np.arctan2(track[:, 1], track[:, 0]))
    assert np.sign(angles[-1] - angles[0]) == direction
    # The field: toward the centre far away, tangent on the circle, outward at the centre.
    far = orbit.desired_course(centre + [5000, 0], centre, radius, direction)
    assert abs(sightline.wrap_angle(far - math.pi)) < 0.05
    on = orbit.desired_course(centre + [radius, 0], centre, radius, direction)
    assert on == pytest.approx(direction * math.pi / 2)


def test_orbit_errors():
    orbit = sightline.OrbitController()
    assert (orbit.k, orbit.kappa, orbit.epsilon, orbit.alpha) == (0.05, 0.6, 0.1, 1.5)
    with pytest.raises(ValueError, match="direction"):
        orbit.command(sightline.VehicleState(), (0, 0), 10.0, 0)
    with pytest.raises(ValueError, match="radius"):
        orbit.command(sightline.VehicleState(), (0, 0), -10.0, 1)
    with pytest.raises(ValueError, match="centre"):
        orbit.desired_course((0, 0), (0, math.nan), 10.0, 1)
    with pytest.raises(ValueError, match="kappa"):
        sightline.OrbitController(kappa=0.0)


# Avoidance.


def fly_with_avoidance(manager, model, cylinders, state, seconds=300):
    states, statuses = [state], []
    for _ in range(int(seconds / DT)):
        command = manager.update(state, cylinders, 13.0)
        statuses.append(manager.status)
        if manager.finished:
            break
        state = model.step(state, command, DT)
        states.append(state)
    return states, statuses


@pytest.mark.parametrize("offset", [0.0, 12.0, -12.0])
def test_avoidance_passes_a_cylinder_on_the_path_and_reaches_the_goal(offset):
    model = sightline.VehicleModel()
    margin = 20.0
    manager = sightline.AvoidanceManager([(0, 0, 100), (900, 0, 100)], model, safety_margin=margin)
    obstacle = sightline.Cylinder((450.0, offset), 30.0, top=-150.0)  # 150 m tall, open below
    state = sightline.VehicleState(altitude=100, airspeed=13)
    states, statuses = fly_with_avoidance(manager, model, [obstacle], state)
    assert manager.finished, f"did not reach the goal: {manager.status.message}"
    clearance = np.linalg.norm(positions(states) - obstacle.centre, axis=1).min() - obstacle.radius
    assert clearance >= margin - 3.0, clearance
    avoiding = [s for s in statuses if s.avoiding]
    assert avoiding, "never avoided"
    # Clockwise when the obstacle is right of the path (east of it) or on it.
    assert avoiding[0].direction == (1 if offset >= 0 else -1)
    assert avoiding[0].orbit_radius == pytest.approx(obstacle.radius + margin)
    assert not any(s.cannot_avoid for s in avoiding)
    assert avoiding[0].obstacle.radius == obstacle.radius
    assert "avoiding the cylinder" in avoiding[0].message
    assert not statuses[-1].avoiding  # resumed waypoint following


def test_avoidance_ignores_cylinders_off_the_path_or_below_it():
    model = sightline.VehicleModel()
    manager = sightline.AvoidanceManager([(0, 0, 100), (600, 0, 100)], model)
    aside = sightline.Cylinder((300.0, 200.0), 30.0, top=-150.0)
    below = sightline.Cylinder((300.0, 0.0), 30.0, top=-50.0)  # 50 m tall: the vehicle flies at 100 m
    states, statuses = fly_with_avoidance(manager, model, [aside, below], sightline.VehicleState(altitude=100))
    assert manager.finished
    assert not any(s.avoiding for s in statuses)
    assert np.abs(positions(states)[:, 1]).max() < 1.0  # straight down the path


def test_avoidance_raises_a_too_tight_orbit_to_the_turn_radius():
    model = sightline.VehicleModel(max_bank=math.radians(15))
    manager = sightline.AvoidanceManager([(0, 0, 100), (900, 0, 100)], model, safety_margin=2.0)
    obstacle = sightline.Cylinder((450.0, 0.0), 5.0, top=-150.0)
    state = sightline.VehicleState(altitude=100, airspeed=13)
    manager.update(state, [obstacle], 13.0)
    status = manager.status
    assert status.avoiding and status.radius_raised
    assert status.orbit_radius == pytest.approx(model.min_turn_radius(13.0))
    assert "raised" in status.message
    assert "AvoidanceStatus(avoiding=True" in repr(status)


def test_avoidance_manager_errors():
    model = sightline.VehicleModel()
    with pytest.raises(ValueError, match="AvoidanceManager: needs at least two waypoints"):
        sightline.AvoidanceManager([(0, 0, 100)], model)
    with pytest.raises(ValueError, match="safety_margin"):
        sightline.AvoidanceManager([(0, 0, 100), (1, 0, 100)], model, safety_margin=-1.0)
    manager = sightline.AvoidanceManager([(0, 0, 100), (100, 0, 100)])  # the default model
    with pytest.raises(ValueError, match="airspeed"):
        manager.update(sightline.VehicleState(), [], -13.0)
    with pytest.raises(TypeError, match=r"cylinders\[0\]"):
        manager.update(sightline.VehicleState(), [(1, 2, 3)], 13.0)
    with pytest.raises(TypeError, match="cylinders"):
        manager.update(sightline.VehicleState(), None, 13.0)
    assert manager.target_index == 1 and manager.target.north == 100
    assert "AvoidanceManager(target_index=1" in repr(manager)


# Documentation.

CLASSES = [sightline.VehicleState, sightline.VehicleCommand, sightline.VehicleModel, sightline.Waypoint,
           sightline.WaypointFollower, sightline.OrbitController, sightline.AvoidanceStatus,
           sightline.AvoidanceManager]
FUNCTIONS = [sightline.wrap_angle, sightline.min_turn_radius]


def test_every_member_is_documented():
    sightline_testing.assert_documented(CLASSES, FUNCTIONS)
