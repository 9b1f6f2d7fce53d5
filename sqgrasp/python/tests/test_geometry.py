"""Superquadric from Python: construction, the vectorised point methods,
sampling and meshing, checked against closed forms written here in numpy."""

import math
import pickle

import numpy as np
import pytest

import sqgrasp


def rotation(axis, angle_rad):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle_rad) * K + (1 - math.cos(angle_rad)) * K @ K


def pose(axis=(1, 2, 3), angle_rad=0.7, t=(0.1, -0.2, 0.5)):
    X = np.eye(4)
    X[:3, :3] = rotation(axis, angle_rad)
    X[:3, 3] = t
    return X


def to_local(X, points_W):
    return (points_W - X[:3, 3]) @ X[:3, :3]


def inside_outside_numpy(a, e1, e2, p_O):
    x, y, z = np.abs(p_O / a).T
    return (x ** (2 / e2) + y ** (2 / e2)) ** (e2 / e1) + z ** (2 / e1)


@pytest.fixture
def rng():
    return np.random.default_rng(7)


@pytest.fixture
def posed():
    return sqgrasp.Superquadric([0.05, 0.03, 0.02], 0.6, 1.3, pose())


def test_properties_and_repr(posed):
    np.testing.assert_allclose(posed.semi_axes_m, [0.05, 0.03, 0.02])
    assert posed.e1 == 0.6 and posed.e2 == 1.3
    np.testing.assert_allclose(posed.pose, pose(), atol=1e-15)
    np.testing.assert_allclose(posed.center, [0.1, -0.2, 0.5])
    # pose is a copy: writing to it does not move the superquadric.
    X = posed.pose
    X[0, 3] = 9.0
    assert posed.center[0] == pytest.approx(0.1)
    assert "Superquadric(semi_axes_m=[0.05, 0.03, 0.02], e1=0.6, e2=1.3" in repr(posed)
    default = sqgrasp.Superquadric((0.01, 0.02, 0.03), 1.0, 1.0)
    np.testing.assert_array_equal(default.pose, np.eye(4))


def test_constructor_rejects_bad_values_with_the_library_message():
    with pytest.raises(ValueError, match=r"semi-axis a3 = 0 m is outside \[0.0001, 10\] m"):
        sqgrasp.Superquadric([0.05, 0.03, 0.0], 0.5, 1.0)
    with pytest.raises(ValueError, match="e1"):
        sqgrasp.Superquadric([0.05, 0.03, 0.02], 2.5, 1.0)
    with pytest.raises(ValueError, match="e2"):
        sqgrasp.Superquadric([0.05, 0.03, 0.02], 1.0, float("nan"))
    with pytest.raises(ValueError, match="semi_axes_m must be three numbers"):
        sqgrasp.Superquadric([0.05, 0.03], 1.0, 1.0)
    with pytest.raises(ValueError, match="semi_axes_m must be finite"):
        sqgrasp.Superquadric([0.05, np.inf, 0.02], 1.0, 1.0)
    sheared = np.eye(4)
    sheared[0, 1] = 0.1
    with pytest.raises(ValueError, match="pose is not a rigid transform"):
        sqgrasp.Superquadric([0.05, 0.03, 0.02], 1.0, 1.0, sheared)
    with pytest.raises(ValueError, match="4 x 4"):
        sqgrasp.Superquadric([0.05, 0.03, 0.02], 1.0, 1.0, np.eye(3))


def test_volume_matches_closed_forms():
    ellipsoid = sqgrasp.Superquadric([0.05, 0.03, 0.02], 1.0, 1.0)
    assert ellipsoid.volume_m3 == pytest.approx(4 / 3 * math.pi * 0.05 * 0.03 * 0.02, rel=1e-12)
    # e1 = 1, e2 = 2 ... the octahedron-like e1 = e2 = 2 is |x|+|y|+|z| <= 1 scaled.
    octahedron = sqgrasp.Superquadric([0.05, 0.03, 0.02], 2.0, 2.0)
    assert octahedron.volume_m3 == pytest.approx(4 / 3 * 0.05 * 0.03 * 0.02, rel=1e-9)
    # Volume does not depend on the pose.
    assert ellipsoid.with_pose(pose()).volume_m3 == pytest.approx(ellipsoid.volume_m3)


def test_inside_outside_matches_the_formula_in_the_posed_frame(posed, rng):
    points = posed.center + rng.uniform(-0.08, 0.08, size=(500, 3))
    expected = inside_outside_numpy(posed.semi_axes_m, posed.e1, posed.e2,
                                    to_local(posed.pose, points))
    np.testing.assert_allclose(posed.inside_outside(points), expected, rtol=1e-10)


def test_with_pose_moves_the_shape(posed, rng):
    local = rng.uniform(-0.06, 0.06, size=(100, 3))
    at_origin = posed.with_pose(np.eye(4))
    X = pose((0, 1, 0), -1.1, (1.0, 2.0, 3.0))
    moved = posed.with_pose(X)
    np.testing.assert_allclose(moved.center, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(moved.inside_outside(local @ X[:3, :3].T + X[:3, 3]),
                               at_origin.inside_outside(local), rtol=1e-9)
    with pytest.raises(ValueError, match="pose"):
        posed.with_pose(np.zeros((4, 4)))


def test_radial_distances_on_a_sphere(rng):
    X = pose()
    sphere = sqgrasp.Superquadric([0.04, 0.04, 0.04], 1.0, 1.0, X)
    points = X[:3, 3] + rng.uniform(-0.1, 0.1, size=(300, 3))
    expected = np.linalg.norm(points - X[:3, 3], axis=1) - 0.04
    np.testing.assert_allclose(sphere.signed_radial_distance(points), expected, atol=1e-12)
    np.testing.assert_allclose(sphere.radial_distance(points), np.abs(expected), atol=1e-12)
    # The centre: -min(a).
    assert sphere.signed_radial_distance(X[:3, 3][None])[0] == pytest.approx(-0.04)


def test_normals_are_the_normalised_gradient(posed, rng):
    points = posed.sample_surface(n_eta=12, n_omega=16)[1:-1] + rng.normal(0, 1e-3, (160, 3))
    normals = posed.normals(points)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-12)
    # Central differences of F (numpy), in W.
    h = 1e-7
    gradient = np.stack([
        (posed.inside_outside(points + h * e) - posed.inside_outside(points - h * e)) / (2 * h)
        for e in np.eye(3)], axis=1)
    gradient /= np.linalg.norm(gradient, axis=1, keepdims=True)
    np.testing.assert_allclose(normals, gradient, atol=1e-5)


def test_support_of_an_ellipsoid(rng):
    X = pose()
    a = np.array([0.05, 0.03, 0.02])
    ellipsoid = sqgrasp.Superquadric(a, 1.0, 1.0, X)
    directions = rng.normal(size=(200, 3))
    u_O = directions @ X[:3, :3]
    expected = np.linalg.norm(u_O * a, axis=1) + directions @ X[:3, 3]
    np.testing.assert_allclose(ellipsoid.support(directions), expected, rtol=1e-9)


def test_support_bounds_every_surface_sample(posed, rng):
    samples = posed.sample_surface(n_eta=40, n_omega=80)
    directions = rng.normal(size=(50, 3))
    support = posed.support(directions)
    best_sample = (samples @ directions.T).max(axis=0)
    assert np.all(support >= best_sample - 1e-12)
    np.testing.assert_allclose(support, best_sample, rtol=0.02)


def test_sample_surface_parametric_and_equal_distance(posed):
    grid = posed.sample_surface(n_eta=10, n_omega=12)
    assert grid.shape == (2 + 8 * 12, 3)
    np.testing.assert_allclose(posed.inside_outside(grid), 1.0, atol=1e-9)
    spaced = posed.sample_surface(0.004)
    assert spaced.shape[1] == 3 and len(spaced) > 100
    np.testing.assert_allclose(posed.radial_distance(spaced), 0.0, atol=1e-9)
    # Roughly equal spacing: every sample has a neighbour within about 1.5 spacings.
    d = np.linalg.norm(spaced[:, None] - spaced[None], axis=2)
    np.fill_diagonal(d, np.inf)
    assert d.min(axis=1).max() < 0.006
    with pytest.raises(ValueError, match="SampleParametric"):
        posed.sample_surface(n_eta=1, n_omega=12)
    with pytest.raises(ValueError, match="spacing"):
        posed.sample_surface(-0.01)
    with pytest.raises(ValueError, match="more than"):
        posed.sample_surface(1e-6)
    with pytest.raises(TypeError):
        posed.sample_surface("dense")


def test_mesh_is_on_the_surface_and_encloses_the_volume(posed):
    vertices, triangles = posed.mesh(48, 96)
    assert vertices.shape == (2 + 48 * 96, 3)
    assert triangles.dtype == np.int32 and triangles.shape == (2 * 96 * 48, 3)
    assert triangles.min() == 0 and triangles.max() == len(vertices) - 1
    np.testing.assert_allclose(posed.inside_outside(vertices), 1.0, atol=1e-9)
    # Divergence theorem (outward orientation: positive).
    v0, v1, v2 = (vertices[triangles[:, k]] - posed.center for k in range(3))
    volume = np.einsum("ij,ij->i", v0, np.cross(v1, v2)).sum() / 6
    assert volume == pytest.approx(posed.volume_m3, rel=0.01)
    with pytest.raises(ValueError, match="n_omega"):
        posed.mesh(8, 2)


def test_points_in_any_layout_and_bad_shapes(posed, rng):
    points = rng.uniform(-0.1, 0.1, size=(64, 3))
    expected = posed.inside_outside(points)
    np.testing.assert_allclose(posed.inside_outside(np.asfortranarray(points)), expected)
    np.testing.assert_allclose(posed.inside_outside(points.astype(np.float32)),
                               posed.inside_outside(points.astype(np.float32).astype(float)))
    np.testing.assert_allclose(posed.inside_outside(points.tolist()), expected)
    wide = np.zeros((64, 6))
    wide[:, ::2] = points
    np.testing.assert_allclose(posed.inside_outside(wide[:, ::2]), expected)
    assert posed.inside_outside(np.zeros((0, 3))).shape == (0,)
    for method in (posed.inside_outside, posed.signed_radial_distance, posed.radial_distance,
                   posed.normals):
        with pytest.raises(ValueError, match=r"points must be an \(N, 3\) array"):
            method(np.zeros((5, 2)))
    with pytest.raises(ValueError, match=r"directions must be an \(N, 3\) array"):
        posed.support(np.zeros(3))
    with pytest.raises(ValueError, match="numbers"):
        posed.inside_outside([["a", "b", "c"]])


def test_large_inputs(posed, rng):
    points = rng.uniform(-0.1, 0.1, size=(1_000_000, 3))
    values = posed.signed_radial_distance(points)
    assert values.shape == (1_000_000,) and np.isfinite(values).all()
    assert posed.normals(points).shape == (1_000_000, 3)


def test_principal_curvature_of_a_sphere_and_bad_input():
    sphere = sqgrasp.Superquadric([0.04, 0.04, 0.04], 1.0, 1.0)
    for plane in ("xy", "xz", "yz"):
        for t in (0.0, 0.3, math.pi / 2):
            assert sphere.principal_curvature(plane, t) == pytest.approx(25.0)
    with pytest.raises(ValueError, match="'xy', 'xz' or 'yz'"):
        sphere.principal_curvature("zz", 0.1)
    with pytest.raises(ValueError):
        sphere.principal_curvature("xy", 2.0)


def test_pickle_round_trip(posed, rng):
    copy = pickle.loads(pickle.dumps(posed))
    points = rng.uniform(-0.1, 0.1, size=(20, 3))
    np.testing.assert_array_equal(copy.inside_outside(points), posed.inside_outside(points))
    np.testing.assert_array_equal(copy.pose, posed.pose)


def test_plane_signed_distance():
    plane = sqgrasp.Plane([0, 0, 2], -1.0)  # z = 0.5 after normalising
    np.testing.assert_allclose(plane.normal, [0, 0, 1])
    assert plane.offset_m == pytest.approx(-0.5)
    points = np.array([[0, 0, 0.5], [1, 2, 1.0], [0, 0, 0.0]])
    np.testing.assert_allclose(plane.signed_distance(points), [0.0, 0.5, -0.5])
    with pytest.raises(ValueError, match=r"points must be an \(N, 3\) array"):
        plane.signed_distance(np.zeros(3))
    with pytest.raises(ValueError, match="Plane normal"):
        sqgrasp.Plane([0, 0, np.nan], 0.0)
