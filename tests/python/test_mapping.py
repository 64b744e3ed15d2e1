"""Clustering against scipy, minimum enclosing circles against brute force, bounding cylinders with
and without ground, path crossings, the feature map, and Terrain from heightmaps (arrays and
files), meshes and planes, with ray casting."""

import itertools
import math

import numpy as np
import pytest

import sightline
import sightline_testing

hierarchy = pytest.importorskip("scipy.cluster.hierarchy")

# Heights come from Embree's float32 ray casts started just above the terrain: exact to well under
# a millimetre at these scales.
HEIGHT_TOLERANCE = 1e-3


def blobs(rng, clusters=6, per_cluster=(3, 25), spread=1.5, extent=60.0, outliers=8):
    """Gaussian blobs of random sizes plus scattered outliers, in random order, (N, 3)."""
    parts = [rng.uniform(-extent, extent, (outliers, 3))]
    for _ in range(clusters):
        centre = rng.uniform(-extent, extent, 3)
        parts.append(centre + rng.normal(0, spread, (int(rng.integers(*per_cluster)), 3)))
    points = np.concatenate(parts)
    return points[rng.permutation(len(points))]


def partition(labels):
    """The set of groups (frozensets of indices) of labels >= 0."""
    groups = {}
    for i, label in enumerate(labels):
        if label >= 0:
            groups.setdefault(int(label), set()).add(i)
    return {frozenset(g) for g in groups.values()}


# Clustering.


@pytest.mark.parametrize("method", ["single", "complete", "average"])
def test_cluster_equals_scipy_fcluster(method, rng):
    for trial in range(12):
        points = blobs(rng)
        threshold = float(rng.uniform(1.0, 12.0))
        labels = sightline.cluster(points, threshold, linkage=method)
        assert labels.shape == (len(points),) and labels.dtype == np.int64
        expected = hierarchy.fcluster(hierarchy.linkage(points, method), threshold, criterion="distance")
        assert partition(labels) == partition(expected), f"trial {trial}, threshold {threshold}"
        assert labels.min() == 0


@pytest.mark.parametrize("method", ["single", "complete", "average"])
def test_min_size_drops_small_clusters(method, rng):
    points = blobs(rng, outliers=15)
    threshold, min_size = 5.0, 4
    labels = sightline.cluster(points, threshold, method, min_size=min_size)
    expected = hierarchy.fcluster(hierarchy.linkage(points, method), threshold, criterion="distance")
    sizes = np.bincount(expected)
    kept = sizes[expected] >= min_size
    assert np.all(labels[~kept] == -1)
    assert np.all(labels[kept] >= 0)
    assert partition(labels) == {g for g in partition(expected) if len(g) >= min_size}
    assert (labels == -1).sum() > 0  # the outliers went


def test_labels_count_up_in_order_of_first_point():
    points = np.array([[100.0, 0, 0], [0, 0, 0], [100.5, 0, 0], [50, 0, 0], [0.5, 0, 0]])
    np.testing.assert_array_equal(sightline.cluster(points, 1.0), [0, 1, 0, 2, 1])
    np.testing.assert_array_equal(sightline.cluster(points, 1.0, min_size=2), [0, 1, 0, -1, 1])
    assert sightline.cluster(np.zeros((0, 3)), 1.0).shape == (0,)


def test_cluster_errors_name_the_argument():
    points = np.zeros((4, 3))
    with pytest.raises(ValueError, match="linkage"):
        sightline.cluster(points, 1.0, linkage="ward")
    with pytest.raises(ValueError, match="threshold"):
        sightline.cluster(points, -1.0)
    with pytest.raises(ValueError, match="min_size"):
        sightline.cluster(points, 1.0, min_size=0)
    with pytest.raises(ValueError, match="points"):
        sightline.cluster(np.zeros((4, 2)), 1.0)
    with pytest.raises(ValueError, match="points row 2"):
        sightline.cluster([[0, 0, 0], [1, 1, 1], [0, math.nan, 0]], 1.0)
    with pytest.raises(TypeError, match="points"):
        sightline.cluster("points", 1.0)


# Circles.


def brute_force_circle(points):
    """The smallest of the circles on every pair and triple that encloses all points."""
    best = None
    candidates = []
    for a, b in itertools.combinations(points, 2):
        candidates.append(((a + b) / 2, np.linalg.norm(a - b) / 2))
    for a, b, c in itertools.combinations(points, 3):
        d = 2 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        if abs(d) < 1e-12:
            continue
        ab2, ac2 = np.sum((b - a) ** 2), np.sum((c - a) ** 2)
        offset = np.array([(c[1] - a[1]) * ab2 - (b[1] - a[1]) * ac2, (b[0] - a[0]) * ac2 - (c[0] - a[0]) * ab2]) / d
        candidates.append((a + offset, np.linalg.norm(offset)))
    for centre, radius in candidates:
        if np.all(np.linalg.norm(points - centre, axis=1) <= radius * (1 + 1e-9) + 1e-9):
            if best is None or radius < best[1]:
                best = (centre, radius)
    return best


def test_minimum_enclosing_circle_equals_brute_force(rng):
    for n in [2, 3, 4, 7, 12, 20]:
        for _ in range(4):
            points = rng.normal(0, 10, (n, 2)) + rng.uniform(-100, 100, 2)
            centre, radius = sightline.minimum_enclosing_circle(points)
            expected_centre, expected_radius = brute_force_circle(points)
            assert radius == pytest.approx(expected_radius, rel=1e-9)
            np.testing.assert_allclose(centre, expected_centre, atol=1e-7)
            assert np.all(np.linalg.norm(points - centre, axis=1) <= radius * (1 + 1e-9))


def test_minimum_enclosing_circle_edge_cases():
    centre, radius = sightline.minimum_enclosing_circle([[3.0, 4.0]])
    np.testing.assert_array_equal(centre, [3, 4])
    assert radius == 0
    _, radius = sightline.minimum_enclosing_circle([[0, 0], [1, 0], [2, 0], [4, 0]])  # collinear
    assert radius == pytest.approx(2)
    with pytest.raises(ValueError, match="no points"):
        sightline.minimum_enclosing_circle(np.zeros((0, 2)))
    with pytest.raises(ValueError, match="points"):
        sightline.minimum_enclosing_circle([[0, 0, 0]])


# Cylinders.


def test_bounding_cylinders_with_flat_ground_and_open(rng):
    points = blobs(rng, clusters=4, outliers=0)
    points[:, 2] = -np.abs(points[:, 2]) - 5  # above the ground (NED down negative)
    labels = sightline.cluster(points, 6.0, min_size=3)
    ground = sightline.Terrain.flat(-12.0)  # altitude -12: NED down 12
    floored = sightline.bounding_cylinders(points, labels, ground)
    open_ = sightline.bounding_cylinders(points, labels)
    assert [c.label for c in floored] == sorted(set(labels[labels >= 0]))
    for c, o in zip(floored, open_):
        members = points[labels == c.label]
        centre, radius = sightline.minimum_enclosing_circle(members[:, :2])
        np.testing.assert_allclose(c.centre, centre, atol=1e-12)
        assert c.radius == pytest.approx(radius)
        assert c.count == len(members)
        assert c.top == members[:, 2].min()
        assert c.floor == pytest.approx(12.0, abs=1e-4)
        assert o.floor is None and o.top == c.top and o.radius == c.radius
        assert c.spans(c.top) and c.spans(12.0) and not c.spans(12.1) and not c.spans(c.top - 0.1)
        assert o.spans(1e6)


def test_bounding_cylinders_outside_the_terrain_are_open():
    points = np.array([[0.0, 0, -10], [1, 1, -12], [5000, 5000, -10], [5001, 5000, -11]])
    cylinders = sightline.bounding_cylinders(points, [0, 0, 1, 1], sightline.Terrain.flat(0.0, half_extent=100))
    assert cylinders[0].floor == pytest.approx(0.0, abs=1e-6)
    assert cylinders[1].floor is None
    assert "floor=None" in repr(cylinders[1])


def test_bounding_cylinders_errors():
    with pytest.raises(ValueError, match="differ in length"):
        sightline.bounding_cylinders(np.zeros((3, 3)), [0, 0])
    with pytest.raises(TypeError, match="labels"):
        sightline.bounding_cylinders(np.zeros((2, 3)), [0.5, 1.5])
    with pytest.raises(ValueError, match="labels"):
        sightline.bounding_cylinders(np.zeros((2, 3)), [[0, 0]])
    with pytest.raises(TypeError):
        sightline.bounding_cylinders(np.zeros((2, 3)), [0, 0], terrain="flat")


def test_cylinder_fields_and_errors():
    c = sightline.Cylinder((10, 20), 5, -30, floor=-2, label=3, count=7)
    np.testing.assert_array_equal(c.centre, [10, 20])
    assert (c.radius, c.top, c.floor, c.label, c.count) == (5, -30, -2, 3, 7)
    c.floor = None
    assert c.floor is None
    assert repr(c) == "Cylinder(label=3, count=7, centre=(10.0, 20.0), radius=5.0, top=-30.0, floor=None)"
    with pytest.raises(ValueError, match="radius"):
        sightline.Cylinder((0, 0), -1, 0)
    with pytest.raises(ValueError, match="centre"):
        sightline.Cylinder((0, math.nan), 1, 0)
    with pytest.raises(ValueError, match="floor"):
        c.floor = math.inf
    with pytest.raises(TypeError, match="floor"):
        c.floor = "ground"


def test_path_crossing():
    c = sightline.Cylinder((100, 0), 10, -80, floor=0)
    x = sightline.path_crossing(c, (0, 0, -50), (200, 0, -50))
    assert (x.entry, x.exit, x.distance) == pytest.approx((0.45, 0.55, 90))
    x = sightline.path_crossing(c, (0, 0, -50), (200, 0, -50), margin=5)
    assert x.distance == pytest.approx(85)
    assert "PathCrossing(entry=" in repr(x)
    assert sightline.path_crossing(c, (0, 0, -100), (200, 0, -100)) is None  # above the top
    assert sightline.path_crossing(c, (0, 0, 10), (200, 0, 10)) is None  # below the floor
    open_ = sightline.Cylinder((100, 0), 10, -80)
    assert sightline.path_crossing(open_, (0, 0, 10), (200, 0, 10)) is not None
    assert sightline.path_crossing(c, (0, 20, -50), (200, 20, -50)) is None  # passes beside
    assert sightline.path_crossing(c, (0, 20, -50), (200, 20, -50), margin=15) is not None
    # Descending through the top: only the part below it counts.
    x = sightline.path_crossing(c, (90, 0, -100), (110, 0, -60))
    assert x.entry == pytest.approx(0.5)
    with pytest.raises(ValueError, match="margin"):
        sightline.path_crossing(c, (0, 0, 0), (1, 0, 0), margin=-1)
    with pytest.raises(ValueError, match="start"):
        sightline.path_crossing(c, (0, math.nan, 0), (1, 0, 0))


def test_nearest_crossing():
    near = sightline.Cylinder((50, 0), 5, -100)
    far = sightline.Cylinder((150, 0), 5, -100)
    aside = sightline.Cylinder((100, 50), 5, -100)
    assert sightline.nearest_crossing([far, aside, near], (0, 0, -10), (300, 0, -10)) == 2
    assert sightline.nearest_crossing([aside], (0, 0, -10), (300, 0, -10)) is None
    assert sightline.nearest_crossing([], (0, 0, -10), (300, 0, -10)) is None
    with pytest.raises(TypeError, match=r"cylinders\[1\]"):
        sightline.nearest_crossing([near, (1, 2)], (0, 0, -10), (300, 0, -10))


# The feature map.


def test_feature_map():
    fmap = sightline.FeatureMap(max_age=5.0)
    assert len(fmap) == 0 and fmap.max_age == 5.0
    fmap.update(sightline.MapPoint(7, (1, 2, 3), last_seen=1.0))
    fmap.update(sightline.MapPoint(3, (4, 5, 6), covariance=np.eye(3), last_seen=4.0))
    fmap.update(sightline.MapPoint(7, (1, 2, 4), last_seen=2.0))  # replaces
    assert len(fmap) == 2
    points = fmap.points()
    assert [p.id for p in points] == [3, 7]
    np.testing.assert_array_equal(points[0].covariance, np.eye(3))
    np.testing.assert_array_equal(fmap.positions(), [[4, 5, 6], [1, 2, 4]])
    assert "MapPoint(id=3" in repr(points[0])
    assert fmap.age_out(8.0) == 1  # 7 last seen at 2 < 8 - 5
    assert [p.id for p in fmap.points()] == [3]
    assert fmap.erase(3) and not fmap.erase(3)
    assert fmap.positions().shape == (0, 3)
    with pytest.raises(ValueError, match="max_age"):
        sightline.FeatureMap(max_age=0)
    with pytest.raises(ValueError, match="position"):
        sightline.MapPoint(1, (0, math.nan, 0))
    with pytest.raises(ValueError, match="covariance"):
        sightline.MapPoint(1, (0, 0, 0), covariance=np.eye(2))


# Terrain.


def sloped_heightmap(rows=30, cols=40, cell=2.5, origin=(100.0, -50.0), a=0.3, b=-0.2, c=40.0):
    """Altitudes of the plane a * north + b * east + c sampled on the heightmap grid."""
    r, col = np.mgrid[0:rows, 0:cols]
    north = origin[0] - r * cell
    east = origin[1] + col * cell
    return a * north + b * east + c


def test_terrain_from_a_numpy_heightmap_matches_the_plane(rng):
    origin, cell, a, b, c = (100.0, -50.0), 2.5, 0.3, -0.2, 40.0
    heights = sloped_heightmap(origin=origin, cell=cell, a=a, b=b, c=c)
    terrain = sightline.Terrain.from_heightmap(heights, origin=origin, cell_size=cell)
    assert terrain.triangle_count == 2 * 29 * 39
    north = rng.uniform(origin[0] - 29 * cell + 0.01, origin[0] - 0.01, 200)
    east = rng.uniform(origin[1] + 0.01, origin[1] + 39 * cell - 0.01, 200)
    expected = a * north + b * east + c
    got = terrain.heights_at(np.column_stack([north, east]))
    np.testing.assert_allclose(got, expected, atol=HEIGHT_TOLERANCE)
    # Exactly (to float32), by rays cast down from 10 m above the highest point.
    above = heights.max() + 10
    t = terrain.raycast(np.column_stack([north, east, np.full(200, -above)]), (0, 0, 1))
    np.testing.assert_allclose(above - t, expected, atol=1e-4)
    assert terrain.height_at(north[0], east[0]) == pytest.approx(expected[0], abs=HEIGHT_TOLERANCE)
    assert terrain.height_at(origin[0] + 10, origin[1]) is None  # north of the map
    assert np.isnan(terrain.heights_at([[origin[0] + 10, origin[1]]])[0])
    # Float32, uint16 and scaled inputs.
    np.testing.assert_allclose(
        sightline.Terrain.from_heightmap(heights.astype(np.float32), origin=origin, cell_size=cell).heights_at(
            np.column_stack([north, east])), expected, atol=HEIGHT_TOLERANCE)
    raw = np.arange(12, dtype=np.uint16).reshape(3, 4) * 100
    scaled = sightline.Terrain.from_heightmap(raw, height_scale=0.01, height_offset=-5.0)
    # Inside the cells (values 400 r + 100 c: a plane, interpolated exactly).
    assert scaled.height_at(-0.5, 0.5) == pytest.approx(2.5 - 5.0, abs=HEIGHT_TOLERANCE)
    assert scaled.height_at(-1.25, 2.5) == pytest.approx(7.5 - 5.0, abs=HEIGHT_TOLERANCE)
    down = scaled.raycast([[-0.5, 0.5, -100.0], [-1.25, 2.5, -100.0]], (0, 0, 1))
    np.testing.assert_allclose(100.0 - down, [-2.5, 2.5], atol=1e-4)


def test_height_at_is_exact_to_a_millimetre():
    terrain = sightline.Terrain.flat(0.25)
    assert terrain.height_at(1.0, 2.0) == pytest.approx(0.25, abs=1e-3)
    heights = sightline.Terrain.from_heightmap(np.array([[0.0, 1.0], [0.0, 1.0]]))
    assert heights.height_at(-0.5, 0.5) == pytest.approx(0.5, abs=1e-3)


def test_lowest_ground_under_a_disc_on_a_slope():
    origin, cell, a, b, c = (100.0, -50.0), 2.5, 0.3, -0.2, 40.0
    terrain = sightline.Terrain.from_heightmap(sloped_heightmap(origin=origin, cell=cell, a=a, b=b, c=c),
                                               origin=origin, cell_size=cell)
    centre, radius = np.array([60.0, -10.0]), 10.0
    lowest_altitude = a * centre[0] + b * centre[1] + c - radius * math.hypot(a, b)
    down = terrain.lowest_ground(centre, radius)
    # Sampled on rings of 32 points: within the sampling's sag of the exact lowest point.
    sag = radius * math.hypot(a, b) * (1 - math.cos(math.pi / 32))
    assert -lowest_altitude - sag - HEIGHT_TOLERANCE <= down <= -lowest_altitude + HEIGHT_TOLERANCE
    assert terrain.lowest_ground((1e4, 1e4), 5.0) is None
    with pytest.raises(ValueError, match="radius"):
        terrain.lowest_ground(centre, -1.0)


def test_terrain_from_a_heightmap_file(tmp_path):
    cv2 = pytest.importorskip("cv2")
    raw = (np.arange(20, dtype=np.uint16).reshape(4, 5) * 1000)
    path = tmp_path / "heights.png"
    assert cv2.imwrite(str(path), raw)
    from_file = sightline.Terrain.from_heightmap(str(path), origin=(10, 20), cell_size=2.0, height_scale=0.01)
    from_path = sightline.Terrain.from_heightmap(path, origin=(10, 20), cell_size=2.0, height_scale=0.01)
    from_array = sightline.Terrain.from_heightmap(raw, origin=(10, 20), cell_size=2.0, height_scale=0.01)
    queries = np.array([[10.0, 20.0], [8.0, 24.0], [5.5, 25.1], [4.0, 28.0]])
    np.testing.assert_array_equal(from_file.heights_at(queries), from_array.heights_at(queries))
    np.testing.assert_array_equal(from_path.heights_at(queries), from_array.heights_at(queries))
    assert from_file.height_at(8.0, 24.0) == pytest.approx(raw[1, 2] * 0.01, abs=1e-4)


def test_terrain_from_an_obj_mesh(tmp_path):
    path = tmp_path / "hill.obj"
    # A square (a quad, fanned into two triangles) at altitude 10 and a pyramid triangle on top.
    path.write_text(
        "# north east altitude\n"
        "v 0 0 10\nv 100 0 10\nv 100 100 10\nv 0 100 10\n"
        "v 40 40 30\nv 60 40 30\nv 50 60 30\n"
        "f 1 2 3 4\nf 5 6 7\n"
    )
    terrain = sightline.Terrain.from_mesh(path)
    assert terrain.triangle_count == 3
    assert terrain.height_at(10.0, 10.0) == pytest.approx(10.0)
    assert terrain.height_at(50.0, 45.0) == pytest.approx(30.0)  # the highest ground
    assert terrain.height_at(-5.0, 10.0) is None
    assert repr(terrain) == "Terrain(triangle_count=3)"
    # The same from vertices and triangles.
    same = sightline.Terrain.from_triangles(
        [[0, 0, 10], [100, 0, 10], [100, 100, 10], [0, 100, 10], [40, 40, 30], [60, 40, 30], [50, 60, 30]],
        [[0, 1, 2], [0, 2, 3], [4, 5, 6]])
    assert same.height_at(50.0, 45.0) == pytest.approx(30.0)


def test_raycast():
    terrain = sightline.Terrain.flat(10.0)  # NED down -10
    origins = np.array([[0.0, 0, -100], [5, 5, -100], [0, 0, -100], [0, 0, -100], [0, 0, -5]])
    directions = np.array([[0.0, 0, 1], [1, 0, 1], [0, 0, 2], [0, 0, -1], [0, 0, -1]])
    t = terrain.raycast(origins, directions)
    assert t.shape == (5,)
    assert t[0] == pytest.approx(90, rel=1e-6)
    assert t[1] == pytest.approx(90, rel=1e-6)  # in units of the direction's length
    assert t[2] == pytest.approx(45, rel=1e-6)
    assert t[3] == math.inf  # up, away from the ground
    assert t[4] == pytest.approx(5, rel=1e-6)  # from below, upward
    # One origin for every direction; both single: a float.
    np.testing.assert_allclose(terrain.raycast((0, 0, -100), directions[:3]), t[:3])
    assert terrain.raycast((0, 0, -100), (0, 0, 1)) == pytest.approx(90, rel=1e-6)
    assert terrain.raycast(np.zeros((0, 3)), np.zeros((0, 3))).shape == (0,)
    many = np.column_stack([np.random.default_rng(1).uniform(-1, 1, (1000, 2)), np.ones(1000)])
    hits = terrain.raycast((0, 0, -100), many)
    np.testing.assert_allclose(hits, 90 / many[:, 2], rtol=1e-5)
    with pytest.raises(ValueError, match="directions row 1 has zero length"):
        terrain.raycast(origins[:2], [[0, 0, 1], [0, 0, 0]])
    with pytest.raises(ValueError, match="differ in length"):
        terrain.raycast(origins[:2], directions[:3])
    with pytest.raises(ValueError, match="origins"):
        terrain.raycast([[0, 0, math.nan]], [[0, 0, 1]])


def test_terrain_errors(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        sightline.Terrain.from_mesh(tmp_path / "missing.obj")
    with pytest.raises(ValueError, match="does not exist"):
        sightline.Terrain.from_heightmap(str(tmp_path / "missing.png"))
    (tmp_path / "mesh.stl").write_text("solid")
    with pytest.raises(ValueError, match="unknown mesh format"):
        sightline.Terrain.from_mesh(tmp_path / "mesh.stl")
    with pytest.raises(TypeError, match="path"):
        sightline.Terrain.from_mesh(42)
    with pytest.raises(ValueError, match="NaN"):
        sightline.Terrain.from_heightmap(np.array([[0.0, 1.0], [math.nan, 2.0]]))
    with pytest.raises(ValueError, match="2x2"):
        sightline.Terrain.from_heightmap(np.zeros((1, 5)))
    with pytest.raises(TypeError, match="2-D"):
        sightline.Terrain.from_heightmap(np.zeros(5))
    with pytest.raises(TypeError, match="heightmap"):
        sightline.Terrain.from_heightmap(np.zeros((3, 3), dtype=bool))
    with pytest.raises(ValueError, match="cell_size"):
        sightline.Terrain.from_heightmap(np.zeros((3, 3)), cell_size=0)
    with pytest.raises(ValueError, match="origin"):
        sightline.Terrain.from_heightmap(np.zeros((3, 3)), origin=(0, 0, 0))
    with pytest.raises(ValueError, match="altitude"):
        sightline.Terrain.flat(math.nan)
    with pytest.raises(ValueError, match="refers to vertex 5"):
        sightline.Terrain.from_triangles([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 5]])
    with pytest.raises(ValueError, match="north_east"):
        sightline.Terrain.flat(0.0).heights_at([[0, 0, 0]])


# Documentation.

CLASSES = [sightline.Cylinder, sightline.PathCrossing, sightline.MapPoint, sightline.FeatureMap, sightline.Terrain]
FUNCTIONS = [sightline.cluster, sightline.minimum_enclosing_circle, sightline.bounding_cylinders,
             sightline.path_crossing, sightline.nearest_crossing]


def test_every_member_is_documented():
    sightline_testing.assert_documented(CLASSES, FUNCTIONS)
