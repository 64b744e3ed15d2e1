"""The conventions every function keeps (README "Conventions"): what a pixel point, a frame, a
coordinate and an altitude are, what reading an attribute gives, and how errors name their caller."""

import math

import numpy as np
import pytest

import sightline
from sightline_testing import assert_same_bits


def textured(rng, height=96, width=128):
    """A frame with corners everywhere (blurred noise), and the same frame shifted by (2, 1)."""
    noise = rng.integers(0, 256, (height + 8, width + 8)).astype(np.float64)
    kernel = np.ones(3) / 3
    smooth = np.apply_along_axis(lambda r: np.convolve(r, kernel, "same"), 1, noise)
    smooth = np.apply_along_axis(lambda c: np.convolve(c, kernel, "same"), 0, smooth)
    frame = np.clip(smooth, 0, 255).astype(np.uint8)
    return np.ascontiguousarray(frame[4:-4, 4:-4]), np.ascontiguousarray(frame[3:-5, 2:-6])


@pytest.fixture
def frames(rng):
    return textured(rng)


def features(frame, n=40):
    return sightline.select_features(sightline.harris(frame), max_features=n, min_distance=6)


# ---- Pixel points: (N, 2), OpenCV's (N, 1, 2) float32 and select_features' (N, 3) are one thing.


def test_track_takes_feature_rows_opencv_points_and_pairs_alike(frames):
    prev, curr = frames
    feats = features(prev)
    assert feats.shape[1] == 3 and len(feats) > 10
    reference = sightline.track(prev, curr, feats[:, :2])
    opencv = feats[:, :2].astype(np.float32).reshape(-1, 1, 2)
    for points in (feats, opencv, feats[:, :2].tolist()):
        result = sightline.track(prev, curr, points)
        np.testing.assert_array_equal(result.points, reference.points)
        np.testing.assert_array_equal(result.status, reference.status)
    assert reference.ok.sum() > 5


def test_predictions_take_the_same_shapes(frames):
    prev, curr = frames
    feats = features(prev)
    predicted = feats[:, :2] + (-2.0, -1.0)
    reference = sightline.track(prev, curr, feats, predicted=predicted)
    result = sightline.track(prev, curr, feats, predicted=predicted.astype(np.float32).reshape(-1, 1, 2))
    np.testing.assert_array_equal(result.points, reference.points)


def test_pixel_to_ray_takes_feature_rows_and_opencv_points():
    camera = sightline.Camera.from_fov(640, 480, math.radians(60))
    pose = sightline.Pose(position=(0, 0, -50))
    feats = np.array([[100.0, 200.0, 0.5], [320.0, 240.0, 0.25]])
    reference = sightline.pixel_to_ray(camera, pose, feats[:, :2])
    for pixels in (feats, feats[:, :2].astype(np.float32).reshape(-1, 1, 2)):
        origins, directions = sightline.pixel_to_ray(camera, pose, pixels)
        np.testing.assert_allclose(directions, reference[1], rtol=0, atol=1e-6)
        np.testing.assert_array_equal(origins, reference[0])
    origin, direction = sightline.pixel_to_ray(camera, pose, feats[0])  # one (x, y, strength) row
    np.testing.assert_array_equal(direction, reference[1][0])


def test_integer_pixels_take_integral_floats_and_refuse_fractions(frames):
    prev, curr = frames
    feats = features(prev, 10)
    feats = feats[(feats[:, 0] > 20) & (feats[:, 0] < 100) & (feats[:, 1] > 20) & (feats[:, 1] < 70)]
    as_ints = feats[:, :2].astype(np.int64)
    reference = sightline.correlation_surfaces(prev, curr, as_ints, as_ints)
    np.testing.assert_array_equal(sightline.correlation_surfaces(prev, curr, feats, feats), reference)
    x, y = feats[0, :2]
    assert_same_bits(sightline.correlation_surface(prev, curr, x, y), reference[0], "float x, y")
    with pytest.raises(ValueError, match=r"^correlation_surfaces: templates must be integers"):
        sightline.correlation_surfaces(prev, curr, feats[:, :2] + 0.5, as_ints)
    with pytest.raises(ValueError, match=r"^correlation_surface: x must be an integer"):
        sightline.correlation_surface(prev, curr, 20.5, 30)
    r = sightline.harris(prev, roi=(4, 5, 30, 20))
    np.testing.assert_array_equal(sightline.harris(prev, roi=(4.0, 5.0, 30.0, np.float32(20))), r)
    with pytest.raises(ValueError, match=r"^harris: roi"):
        sightline.harris(prev, roi=(4.5, 5, 30, 20))
    with pytest.raises(TypeError, match=r"^harris: roi"):
        sightline.harris(prev, roi=("4", 5, 30, 20))


def test_other_point_shapes_are_errors_naming_the_argument(frames):
    prev, curr = frames
    for bad in (np.zeros((4, 4)), np.zeros((4, 2, 2)), np.zeros((4, 1, 3))):
        with pytest.raises(ValueError, match=r"^track: points must have shape \(N, 2\), \(N, 1, 2\) or \(N, 3\)"):
            sightline.track(prev, curr, bad)


# ---- Frames: viewed where a row view describes them, else copied once; outputs never copied.


@pytest.mark.parametrize("layout", ["fortran", "reversed rows", "column step 2"])
def test_frames_of_any_layout_give_the_same_bits(frames, layout):
    prev, curr = frames
    make = {
        "fortran": np.asfortranarray,
        "reversed rows": lambda a: np.ascontiguousarray(a[::-1])[::-1],
        "column step 2": lambda a: np.repeat(a, 2, axis=1)[:, ::2],
    }[layout]
    assert_same_bits(sightline.harris(make(prev)), sightline.harris(prev), layout)
    response = sightline.harris(prev)
    np.testing.assert_array_equal(sightline.select_features(make(response)), sightline.select_features(response))
    feats = features(prev)
    np.testing.assert_array_equal(sightline.track(make(prev), make(curr), feats).points,
                                  sightline.track(prev, curr, feats).points)
    a, b = sightline.Tracker(target_count=30), sightline.Tracker(target_count=30)
    a.update(prev), b.update(make(prev))
    assert [t.id for t in a.update(curr)] == [t.id for t in b.update(make(curr))]
    np.testing.assert_array_equal([t.position for t in a.tracks], [t.position for t in b.tracks])


def test_an_output_is_never_copied(frames):
    prev, _ = frames
    with pytest.raises(ValueError, match=r"^harris: out .*written in place"):
        sightline.harris(prev, out=np.asfortranarray(np.zeros(prev.shape, np.float32)))


# ---- Values read from an object are read-only arrays: mutation raises instead of changing a copy.


def test_mutating_a_returned_copy_raises_and_assigning_works():
    pose = sightline.Pose(position=(1, 2, -3))
    with pytest.raises(ValueError, match="read-only"):
        pose.position[0] = 5
    pose.position = (5, 2, -3)
    np.testing.assert_array_equal(pose.position, [5, 2, -3])
    cases = [
        (sightline.Gimbal(offset=(1, 0, 0)), "offset"),
        (sightline.Cylinder((1, 2), 3, -4), "centre"),
        (sightline.MapPoint(1, (1, 2, 3)), "position"),
        (sightline.MapPoint(1, (1, 2, 3)), "covariance"),
        (sightline.VehicleState(1, 2, 3), "position"),
        (sightline.Waypoint(1, 2, 3), "position"),
        (sightline.Camera(500, 500, 320, 240, 640, 480, (0.1, 0, 0, 0)), "distortion"),
        (sightline.VehicleModel(), "wind"),
        (sightline.closest_points((0, 0, 0), (1, 1, 0), (0, 2, 0), (1, -1, 0)), "point"),
    ]
    for obj, name in cases:
        value = getattr(obj, name)
        assert isinstance(value, np.ndarray) and not value.flags.writeable, (obj, name)
        with pytest.raises(ValueError, match="read-only"):
            value.flat[0] = 7


def test_track_position_is_an_array_like_history(frames):
    prev, curr = frames
    tracker = sightline.Tracker(target_count=20)
    tracker.update(prev)
    tracks = tracker.update(curr)
    assert tracks
    for t in tracks:
        assert isinstance(t.position, np.ndarray) and t.position.shape == (2,)
        np.testing.assert_array_equal(t.position, t.history[-1])
        assert not t.position.flags.writeable and not t.history.flags.writeable
    # Positions of live tracks are ready for track() and pixel_to_ray() as they are.
    points = np.array([t.position for t in tracks])
    assert sightline.track(curr, curr, points).ok.all()


# ---- Coordinates are NED (down); anything named altitude or height is up.


def test_a_40_m_wall_has_top_minus_40_and_top_altitude_40():
    rng = np.random.default_rng(4)
    wall = np.column_stack([rng.uniform(-1, 1, 200), rng.uniform(-20, 20, 200), rng.uniform(-40, 0, 200)])
    wall[0, 2] = -40.0
    terrain = sightline.Terrain.flat(0.0)
    (c,) = sightline.bounding_cylinders(wall, np.zeros(200, np.int64), terrain)
    assert c.top == -40.0 and c.top_altitude == 40.0
    assert c.floor == pytest.approx(0.0, abs=1e-6) and c.floor_altitude == pytest.approx(0.0, abs=1e-6)
    c.top_altitude = 50
    assert c.top == -50
    c.floor_altitude = 2.0
    assert c.floor == -2.0
    c.floor_altitude = None
    assert c.floor is None and c.floor_altitude is None


def test_terrain_heights_are_altitudes_and_its_ground_under_a_disc_is_down_or_altitude():
    terrain = sightline.Terrain.flat(10.0)
    assert terrain.height_at(0, 0) == pytest.approx(10.0, abs=1e-4)
    assert terrain.lowest_ground((0, 0), 5.0) == pytest.approx(-10.0, abs=1e-4)
    assert terrain.lowest_ground_altitude((0, 0), 5.0) == pytest.approx(10.0, abs=1e-4)
    assert terrain.lowest_ground_altitude((1e6, 0), 5.0) is None


def test_poses_states_and_waypoints_agree_on_altitude():
    pose = sightline.Pose(position=(1, 2, -30))
    assert pose.altitude == 30
    pose.altitude = 45
    np.testing.assert_array_equal(pose.position, [1, 2, -45])
    state = sightline.VehicleState(north=1, east=2, altitude=30)
    np.testing.assert_array_equal(state.position, [1, 2, -30])
    assert state.pose().altitude == 30
    np.testing.assert_array_equal(sightline.Waypoint(1, 2, 30).position, [1, 2, -30])


# ---- Rays from one origin have no baseline.


def test_rays_from_one_origin_report_no_baseline():
    o = (10.0, 0.0, -50.0)
    with pytest.raises(ValueError, match="no baseline"):
        sightline.intersect_rays(o, (1, 0, 0), o, (1, 0.1, 0))
    r = sightline.closest_points(o, (1, 0, 0), o, (1, 0.1, 0))
    assert r.status == sightline.RayStatus.no_baseline and not r.ok
    with pytest.raises(ValueError, match="no_baseline"):
        sightline.triangulate([o, o, o], [(1, 0, 0), (1, 0.1, 0), (1, 0, 0.1)])
    # Any baseline at all is a baseline.
    point, _ = sightline.intersect_rays((0, 0, 0), (1, 1, 0), (0, 2, 0), (1, -1, 0))
    np.testing.assert_allclose(point, [1, 1, 0], atol=1e-12)


# ---- Errors name their caller one way: "function: argument ...", "Class.method: ...".


def test_errors_start_with_the_caller(frames):
    prev, curr = frames
    cases = {
        r"^harris: img must be a 2-D uint8 numpy array": lambda: sightline.harris(prev.astype(np.float32)),
        r"^harris: backend 'gpu' is not one of": lambda: sightline.harris(prev, backend="gpu"),
        r"^track: points": lambda: sightline.track(prev, curr, "points"),
        r"^Tracker.update: frame": lambda: sightline.Tracker().update(np.zeros((2, 2, 2), np.uint8)),
        r"^Tracker: template_size": lambda: sightline.Tracker(template_size=4),
        r"^correlation_surface: the 11x11 template": lambda: sightline.correlation_surface(prev, curr, 2, 2),
        r"^Pose: position must be finite": lambda: sightline.Pose(position=(0, math.nan, 0)),
        r"^Cylinder: radius must be finite and >= 0": lambda: sightline.Cylinder((0, 0), -1, 0),
        r"^Waypoint: altitude must be finite": lambda: sightline.Waypoint(0, 0, math.inf),
        r"^VehicleState: airspeed must be positive": lambda: sightline.VehicleState(airspeed=0),
        r"^Terrain.heights_at: north_east row 1": lambda: sightline.Terrain.flat(0).heights_at([[0, 0], [1e10, 0]]),
        r"^cluster: linkage 'ward' is not one of": lambda: sightline.cluster(np.zeros((3, 3)), 1.0, "ward"),
    }
    for pattern, call in cases.items():
        with pytest.raises((ValueError, TypeError), match=pattern):
            call()


def test_a_rejected_assignment_leaves_the_object_unchanged():
    c = sightline.Cylinder((1, 2), 3, -4, floor=0)
    with pytest.raises(ValueError, match=r"^Cylinder: radius"):
        c.radius = -1
    with pytest.raises(ValueError, match=r"^Cylinder: centre"):
        c.centre = (math.nan, 0)
    assert c.radius == 3 and list(c.centre) == [1, 2]
    s = sightline.VehicleState(airspeed=15)
    with pytest.raises(ValueError, match=r"^VehicleState: airspeed"):
        s.airspeed = -1
    assert s.airspeed == 15
