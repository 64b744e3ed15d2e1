"""Camera, Pose, Gimbal, rays and projection: the frames of docs/architecture.md ("Frames and
units"), pixel -> ray -> pixel round trips with distortion, the rotation homography, ray
intersection and triangulation, errors that name the argument."""

import math

import numpy as np
import pytest

import sightline
import sightline_testing


def random_pose(rng):
    return sightline.Pose(
        position=rng.uniform(-500, 500, 3),
        yaw=rng.uniform(-math.pi, math.pi),
        pitch=rng.uniform(-0.5, 0.5),
        roll=rng.uniform(-0.7, 0.7),
    )


def random_gimbal(rng):
    return sightline.Gimbal(
        azimuth=rng.uniform(-math.pi, math.pi),
        elevation=rng.uniform(-1.4, 0.3),
        offset=rng.uniform(-0.5, 0.5, 3),
    )


def radial_is_monotonic(distortion, r_max):
    """Whether the radial model r (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
    keeps growing out to r_max: beyond its fold a pixel has no undistorted preimage."""
    k = list(distortion) + [0.0] * (8 - len(distortion))
    r = np.linspace(0, r_max, 2000)
    r2 = r * r
    distorted = r * (1 + k[0] * r2 + k[1] * r2**2 + k[4] * r2**3) / (1 + k[5] * r2 + k[6] * r2**2 + k[7] * r2**3)
    return bool(np.all(np.diff(distorted) > 0.3 * np.diff(r)))


def random_camera(rng, coefficients):
    """A camera with random lens distortion of 0, 4, 5 or 8 coefficients, as strong as a real lens
    may be but monotonic well past the image corners (so that every pixel has a ray)."""
    while True:
        # Up to about 100 degrees across: wider lenses need a fisheye model, and OpenCV's iterative
        # undistortion stops converging near their corners.
        width = int(rng.integers(320, 1280))
        height = int(width * rng.uniform(0.5, 1.0))
        f = rng.uniform(0.6, 1.4) * width
        distortion = [rng.uniform(-0.15, 0.15), rng.uniform(-0.05, 0.05), rng.uniform(-1e-3, 1e-3),
                      rng.uniform(-1e-3, 1e-3), rng.uniform(-0.01, 0.01),
                      rng.uniform(-0.05, 0.05), rng.uniform(-0.01, 0.01), rng.uniform(-0.005, 0.005)]
        distortion = distortion[:coefficients]
        corner = math.hypot(width, height) / (2 * f)  # normalised radius of the corners, roughly
        if radial_is_monotonic(distortion, 1.5 * corner + 0.1):
            break
    return sightline.Camera(
        fx=f, fy=f * rng.uniform(0.95, 1.05), cx=width / 2 + rng.uniform(-20, 20),
        cy=height / 2 + rng.uniform(-20, 20), width=width, height=height, distortion=distortion,
    )


# Value classes.


def test_camera_fields_matrix_and_repr():
    camera = sightline.Camera(fx=500, fy=510, cx=320, cy=240, width=640, height=480,
                              distortion=[0.1, -0.01, 0.001, 0.002])
    assert (camera.fx, camera.fy, camera.cx, camera.cy) == (500, 510, 320, 240)
    assert (camera.width, camera.height) == (640, 480)
    np.testing.assert_array_equal(camera.distortion, [0.1, -0.01, 0.001, 0.002])
    np.testing.assert_array_equal(camera.matrix(), [[500, 0, 320], [0, 510, 240], [0, 0, 1]])
    assert repr(camera).startswith("Camera(fx=500.0, fy=510.0, cx=320.0, cy=240.0, width=640, height=480")
    camera.fx = 600
    assert camera.matrix()[0, 0] == 600
    camera.distortion = ()
    assert camera.distortion.shape == (0,)


def test_camera_from_fov():
    camera = sightline.Camera.from_fov(640, 480, math.radians(90))
    assert camera.fx == pytest.approx(320) and camera.fy == pytest.approx(320)
    assert (camera.cx, camera.cy) == (319.5, 239.5)
    assert camera.distortion.size == 0
    with pytest.raises(ValueError, match="fov"):
        sightline.Camera.from_fov(640, 480, 4.0)
    with pytest.raises(ValueError, match="width"):
        sightline.Camera.from_fov(0, 480, 1.0)


@pytest.mark.parametrize(
    "change, field",
    [({"fx": 0}, "fx"), ({"fy": -3}, "fy"), ({"fx": math.nan}, "fx"), ({"cx": math.inf}, "cx"),
     ({"width": 0}, "width"), ({"distortion": [0.1, 0.2, 0.3]}, "distortion")],
)
def test_bad_cameras_are_value_errors_naming_the_field(change, field):
    kwargs = dict(fx=500, fy=500, cx=320, cy=240, width=640, height=480)
    kwargs.update(change)
    with pytest.raises(ValueError, match=field):
        sightline.Camera(**kwargs)


def test_an_invalid_assignment_leaves_the_camera_unchanged():
    camera = sightline.Camera(fx=500, fy=500, cx=320, cy=240, width=640, height=480)
    with pytest.raises(ValueError, match="fx"):
        camera.fx = -1
    assert camera.fx == 500
    with pytest.raises(TypeError):
        camera.distortion = "abc"


def test_pose_and_gimbal_fields():
    pose = sightline.Pose(position=(1, 2, -3), yaw=0.1, pitch=0.2, roll=0.3)
    np.testing.assert_array_equal(pose.position, [1, 2, -3])
    assert (pose.yaw, pose.pitch, pose.roll) == (0.1, 0.2, 0.3)
    assert repr(pose) == "Pose(position=(1.0, 2.0, -3.0), yaw=0.1, pitch=0.2, roll=0.3)"
    pose.position = np.array([4.0, 5.0, 6.0])
    np.testing.assert_array_equal(pose.position, [4, 5, 6])
    gimbal = sightline.Gimbal(azimuth=0.5, elevation=-0.25, offset=[0.1, 0, 0.2])
    assert (gimbal.azimuth, gimbal.elevation) == (0.5, -0.25)
    np.testing.assert_array_equal(gimbal.offset, [0.1, 0, 0.2])
    assert "Gimbal(azimuth=0.5" in repr(gimbal)
    default = sightline.Pose()
    np.testing.assert_array_equal(default.position, [0, 0, 0])


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: sightline.Pose(position=(0, math.nan, 0)), "position"),
        (lambda: sightline.Pose(yaw=math.inf), "yaw"),
        (lambda: sightline.Pose(position=(0, 0)), "position"),
        (lambda: sightline.Gimbal(elevation=math.nan), "elevation"),
        (lambda: sightline.Gimbal(offset=(0, 0, math.inf)), "offset"),
    ],
)
def test_nan_poses_and_gimbals_are_value_errors(make, name):
    with pytest.raises(ValueError, match=name):
        make()


def test_assigning_nan_to_a_pose_raises():
    pose = sightline.Pose()
    with pytest.raises(ValueError, match="pitch"):
        pose.pitch = math.nan
    with pytest.raises(TypeError, match="position"):
        pose.position = "north"


# Frames.


def test_frames_follow_design_md():
    """Camera x right, y down, z optical axis; gimbal x forward; body Z-Y-X; NED."""
    camera = sightline.Camera.from_fov(641, 481, 1.0)
    centre = (camera.cx, camera.cy)
    right = (camera.cx + 100, camera.cy)
    below = (camera.cx, camera.cy + 100)

    origin, ahead = sightline.pixel_to_ray(camera, sightline.Pose(), centre)
    np.testing.assert_allclose(ahead, [1, 0, 0], atol=1e-12)  # looking north
    _, d = sightline.pixel_to_ray(camera, sightline.Pose(), right)
    assert d[1] > 0.1  # right of the image is east
    _, d = sightline.pixel_to_ray(camera, sightline.Pose(), below)
    assert d[2] > 0.1  # below in the image is down

    _, d = sightline.pixel_to_ray(camera, sightline.Pose(yaw=math.pi / 2), centre)
    np.testing.assert_allclose(d, [0, 1, 0], atol=1e-12)  # yaw 90 degrees: east
    _, d = sightline.pixel_to_ray(camera, sightline.Pose(pitch=0.3), centre)
    np.testing.assert_allclose(d, [math.cos(0.3), 0, -math.sin(0.3)], atol=1e-12)  # nose up
    _, d = sightline.pixel_to_ray(camera, sightline.Pose(), centre, sightline.Gimbal(elevation=-math.pi / 2))
    np.testing.assert_allclose(d, [0, 0, 1], atol=1e-12)  # looking down
    _, d = sightline.pixel_to_ray(camera, sightline.Pose(), centre, sightline.Gimbal(azimuth=math.pi / 2))
    np.testing.assert_allclose(d, [0, 1, 0], atol=1e-12)  # gimbal to the right

    pose = sightline.Pose(position=(10, 20, -30), yaw=math.pi / 2)
    gimbal = sightline.Gimbal(offset=(1, 0, 0))
    origin, _ = sightline.pixel_to_ray(camera, pose, centre, gimbal)
    np.testing.assert_allclose(origin, [10, 21, -30], atol=1e-12)
    np.testing.assert_allclose(sightline.camera_centre(pose, gimbal), origin, atol=1e-12)
    np.testing.assert_allclose(sightline.body_to_ned(pose) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    r = sightline.camera_to_ned(pose, gimbal)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(r[:, 2], [0, 1, 0], atol=1e-12)  # optical axis east


@pytest.mark.parametrize("coefficients", [0, 4, 5, 8])
def test_pixel_to_ray_to_pixel_round_trips(coefficients, rng):
    worst = 0.0
    for _ in range(25):
        camera = random_camera(rng, coefficients)
        pose, gimbal = random_pose(rng), random_gimbal(rng)
        pixels = np.column_stack([rng.uniform(0, camera.width - 1, 40), rng.uniform(0, camera.height - 1, 40)])
        origins, directions = sightline.pixel_to_ray(camera, pose, pixels, gimbal)
        assert origins.shape == (40, 3) and directions.shape == (40, 3)
        np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1, atol=1e-12)
        ranges = rng.uniform(1, 2000, (40, 1))
        back = sightline.project(camera, pose, origins + ranges * directions, gimbal)
        assert back.shape == (40, 2)
        worst = max(worst, float(np.abs(back - pixels).max()))
        # One pixel at a time gives the same as the batch.
        o, d = sightline.pixel_to_ray(camera, pose, pixels[3], gimbal)
        assert o.shape == (3,) and d.shape == (3,)
        np.testing.assert_allclose(d, directions[3], atol=1e-12)
        p = sightline.project(camera, pose, o + ranges[3] * d, gimbal)
        assert p.shape == (2,)
        np.testing.assert_allclose(p, back[3], atol=1e-9)
    assert worst < 1e-6, f"worst round-trip error {worst} px"


def test_points_behind_the_camera_project_to_nan():
    camera = sightline.Camera.from_fov(640, 480, 1.0)
    pose = sightline.Pose(position=(0, 0, -100))
    points = np.array([[50.0, 0, -100], [-50.0, 0, -100], [0.0, 0, -100], [50.0, 3, -99]])
    pixels = sightline.project(camera, pose, points)
    assert np.isfinite(pixels[0]).all() and np.isfinite(pixels[3]).all()
    assert np.isnan(pixels[1]).all() and np.isnan(pixels[2]).all()
    np.testing.assert_allclose(pixels[0], [camera.cx, camera.cy], atol=1e-9)
    assert np.isnan(sightline.project(camera, pose, (-1, 0, -100))).all()
    assert sightline.project(camera, pose, np.zeros((0, 3))).shape == (0, 2)
    o, d = sightline.pixel_to_ray(camera, pose, np.zeros((0, 2)))
    assert o.shape == (0, 3) and d.shape == (0, 3)


def test_rotation_homography_maps_points_at_infinity(rng):
    camera = sightline.Camera.from_fov(800, 600, 1.2)
    gimbal = sightline.Gimbal(elevation=-0.4)
    for _ in range(10):
        a = random_pose(rng)
        b = sightline.Pose(position=a.position + rng.normal(0, 1, 3), yaw=a.yaw + rng.uniform(-0.2, 0.2),
                           pitch=a.pitch + rng.uniform(-0.1, 0.1), roll=a.roll + rng.uniform(-0.2, 0.2))
        h = sightline.rotation_homography(camera, a, b, gimbal)
        assert h.shape == (3, 3) and h[2, 2] == pytest.approx(1)
        pixels = np.column_stack([rng.uniform(200, 600, 20), rng.uniform(150, 450, 20)])
        _, d = sightline.pixel_to_ray(camera, a, pixels, gimbal)
        far = sightline.camera_centre(b, gimbal) + 1e9 * d  # the same directions, at infinity
        expected = sightline.project(camera, b, far, gimbal)
        mapped = np.column_stack([pixels, np.ones(20)]) @ h.T
        mapped = mapped[:, :2] / mapped[:, 2:]
        ok = np.isfinite(expected).all(axis=1)
        assert ok.sum() >= 15
        np.testing.assert_allclose(mapped[ok], expected[ok], atol=1e-4)
    pose = random_pose(rng)
    np.testing.assert_allclose(sightline.rotation_homography(camera, pose, pose), np.eye(3), atol=1e-12)


def test_pixel_and_point_arguments_are_checked():
    camera = sightline.Camera.from_fov(640, 480, 1.0)
    pose = sightline.Pose()
    with pytest.raises(ValueError, match="pixels"):  # (N, 3) rows are select_features' x, y, strength
        sightline.pixel_to_ray(camera, pose, [[1, 2, 3, 4]])
    with pytest.raises(ValueError, match="pixel"):
        sightline.pixel_to_ray(camera, pose, [[1, math.nan]])
    with pytest.raises(TypeError, match="pixels"):
        sightline.pixel_to_ray(camera, pose, "centre")
    with pytest.raises(TypeError, match="pixels"):
        sightline.pixel_to_ray(camera, pose, [[1, "a"]])
    with pytest.raises(ValueError, match="points"):
        sightline.project(camera, pose, [1, 2])
    with pytest.raises(ValueError, match="points"):
        sightline.project(camera, pose, [[1, 2, math.inf]])
    with pytest.raises(TypeError):
        sightline.project(camera, (0, 0, 0), [1, 2, 3])  # a pose must be a Pose


# Ray intersection.


def test_intersect_rays_on_known_geometry(rng):
    target = np.array([120.0, -40.0, -30.0])
    p1, p2 = np.array([0.0, 0, -100]), np.array([0.0, 50, -100])
    point, gap = sightline.intersect_rays(p1, target - p1, p2, 3.5 * (target - p2))
    np.testing.assert_allclose(point, target, atol=1e-9)
    assert gap == pytest.approx(0, abs=1e-9)

    # Skew rays: along x from the origin, and along y through (5, -5, 2): closest points
    # (5, 0, 0) and (5, 0, 2).
    point, gap = sightline.intersect_rays((0, 0, 0), (1, 0, 0), (5, -5, 2), (0, 2, 0))
    np.testing.assert_allclose(point, [5, 0, 1], atol=1e-12)
    assert gap == pytest.approx(2)

    r = sightline.closest_points((0, 0, 0), (1, 0, 0), (5, -5, 2), (0, 2, 0))
    assert r.status == sightline.RayStatus.ok and r.ok
    assert r.k1 == pytest.approx(5) and r.k2 == pytest.approx(5)
    np.testing.assert_allclose(r.point, [5, 0, 1], atol=1e-12)
    assert "status=ok" in repr(r)


def test_parallel_and_bad_rays_are_value_errors():
    with pytest.raises(ValueError, match="parallel"):
        sightline.intersect_rays((0, 0, 0), (1, 0, 0), (0, 1, 0), (2, 0, 0))
    with pytest.raises(ValueError, match="parallel"):
        sightline.intersect_rays((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1e-6, 0))
    # Wider than min_angle: fine; a larger min_angle rejects it.
    sightline.intersect_rays((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, -0.01, 0))
    with pytest.raises(ValueError, match="parallel"):
        sightline.intersect_rays((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, -0.01, 0), min_angle=0.1)
    with pytest.raises(ValueError, match="behind"):
        sightline.intersect_rays((0, 0, 0), (-1, 0, 0), (5, -5, 0), (0, 1, 0))
    with pytest.raises(ValueError, match="v1"):
        sightline.intersect_rays((0, 0, 0), (0, 0, 0), (5, -5, 0), (0, 1, 0))
    with pytest.raises(ValueError, match="p2"):
        sightline.intersect_rays((0, 0, 0), (1, 0, 0), (5, math.nan, 0), (0, 1, 0))
    with pytest.raises(ValueError, match="v2"):
        sightline.intersect_rays((0, 0, 0), (1, 0, 0), (5, -5, 0), (0, 1))
    with pytest.raises(ValueError, match="min_angle"):
        sightline.intersect_rays((0, 0, 0), (1, 0, 0), (5, -5, 0), (0, 1, 0), min_angle=-1)
    # The core's domain, [0, pi/2], one check for both languages.
    for bad in (-1e-9, 1.6, math.nan, math.inf):
        with pytest.raises(ValueError, match=r"closest_points: min_angle must be in \[0, pi/2\]"):
            sightline.closest_points((0, 0, 0), (1, 0, 0), (5, -5, 0), (0, 1, 0), min_angle=bad)
    assert sightline.closest_points((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 0, 0)).status == sightline.RayStatus.parallel
    assert sightline.closest_points((0, 0, 0), (0, 0, 0), (0, 1, 0), (1, 0, 0)).status == sightline.RayStatus.non_finite


# Triangulation.


def test_triangulate_exact_rays_give_the_point(rng):
    target = np.array([200.0, 30.0, -20.0])
    origins = rng.uniform(-20, 20, (6, 3)) + [0, 0, -100]
    point, covariance = sightline.triangulate(origins, target - origins)
    np.testing.assert_allclose(point, target, atol=1e-8)
    assert covariance.shape == (3, 3)
    np.testing.assert_allclose(covariance, covariance.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(covariance) > 0)


def test_triangulation_improves_with_baseline(rng):
    """Noisy rays from two cameras: the error and the predicted covariance both shrink as the
    baseline grows, and the covariance predicts the scatter."""
    target = np.array([150.0, 0.0, -50.0])
    sigma = 2e-3
    errors, spreads = [], []
    for baseline in (2.0, 10.0, 50.0):
        origins = np.array([[0, -baseline / 2, -60.0], [0, baseline / 2, -60.0], [0, 0, -60.0 - baseline / 4]])
        trial_errors, predicted = [], []
        for _ in range(150):
            directions = target - origins
            directions /= np.linalg.norm(directions, axis=1, keepdims=True)
            directions += rng.normal(0, sigma, directions.shape)
            point, covariance = sightline.triangulate(origins, directions, sigma_angle=sigma)
            trial_errors.append(np.linalg.norm(point - target))
            predicted.append(np.sqrt(np.trace(covariance)))
        errors.append(np.sqrt(np.mean(np.square(trial_errors))))
        spreads.append(np.median(predicted))
    assert errors[0] > 2 * errors[1] > 4 * errors[2], errors
    assert spreads[0] > spreads[1] > spreads[2], spreads
    for e, s in zip(errors, spreads):
        assert 0.5 < e / s < 2, (errors, spreads)


def test_triangulate_failures_name_the_status():
    with pytest.raises(ValueError, match="parallel"):
        sightline.triangulate([[0, 0, 0]], [[1, 0, 0]])
    with pytest.raises(ValueError, match="parallel"):
        sightline.triangulate([[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 0, 0]])
    with pytest.raises(ValueError, match="behind_camera"):
        sightline.triangulate([[0, 0, 0], [0, 10, 0]], [[1, -1, 0], [1, 1, 0]])
    with pytest.raises(ValueError, match="directions row 1 has zero length"):
        sightline.triangulate([[0, 0, 0], [0, 10, 0]], [[1, 1, 0], [0, 0, 0]])
    with pytest.raises(ValueError, match="differ in length"):
        sightline.triangulate([[0, 0, 0], [0, 10, 0]], [[1, 1, 0]])
    with pytest.raises(ValueError, match="origins"):
        sightline.triangulate([[0, 0], [0, 10]], [[1, 1, 0], [1, -1, 0]])
    with pytest.raises(ValueError, match="origins row 0"):
        sightline.triangulate([[math.nan, 0, 0], [0, 10, 0]], [[1, 1, 0], [1, -1, 0]])
    with pytest.raises(ValueError, match="sigma_angle"):
        sightline.triangulate([[0, 0, 0], [0, 10, 0]], [[1, 1, 0], [1, -1, 0]], sigma_angle=0)
    for bad in (1e-13, 2.0, math.nan):
        with pytest.raises(ValueError, match=r"triangulate: sigma_angle must be in \[1e-12, 1\]"):
            sightline.triangulate([[0, 0, 0], [0, 10, 0]], [[1, 1, 0], [1, -1, 0]], sigma_angle=bad)
    with pytest.raises(ValueError, match=r"triangulate: min_angle must be in \[0, pi/2\]"):
        sightline.triangulate([[0, 0, 0], [0, 10, 0]], [[1, 1, 0], [1, -1, 0]], min_angle=2.0)
    with pytest.raises(TypeError, match="directions"):
        sightline.triangulate([[0, 0, 0], [0, 10, 0]], "up")


# Documentation.

CLASSES = [sightline.Camera, sightline.Pose, sightline.Gimbal, sightline.RayStatus, sightline.RayIntersection]
FUNCTIONS = [sightline.pixel_to_ray, sightline.project, sightline.rotation_homography, sightline.body_to_ned,
             sightline.camera_to_ned, sightline.camera_centre, sightline.closest_points, sightline.intersect_rays,
             sightline.triangulate]


def test_every_member_is_documented():
    sightline_testing.assert_documented(CLASSES, FUNCTIONS)
