"""sqgrasp.open3d with Debian's python3-open3d: clouds both ways and the
geometries it builds (never a window)."""

import os
import subprocess
import sys
import types

import numpy as np
import open3d as o3d
import pytest

import sqgrasp
import sqgrasp.open3d as sqo3d


def run_python(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ))


def test_import_sqgrasp_does_not_import_open3d():
    run = run_python("import sys, sqgrasp; print('open3d' in sys.modules)")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "False"


def test_import_without_open3d_says_what_to_install():
    # sys.modules[name] = None makes `import name` raise ImportError.
    run = run_python("import sys; sys.modules['open3d'] = None\n"
                     "import sqgrasp\n"
                     "try:\n"
                     "    import sqgrasp.open3d\n"
                     "except ImportError as e:\n"
                     "    print('ImportError:', e)\n")
    assert run.returncode == 0, run.stderr
    assert "ImportError: sqgrasp.open3d needs Open3D" in run.stdout
    assert "install python3-open3d" in run.stdout


def test_from_open3d_copies_points_and_colours():
    pcd = o3d.geometry.PointCloud()
    points = np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 1.0], [np.nan, 0, 0], [0.0, 0.1, 1.2]])
    colours = np.array([[1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0, 0, 0], [0.2, 0.4, 1.0]])
    pcd.points = o3d.utility.Vector3dVector(points)
    pcd.colors = o3d.utility.Vector3dVector(colours)
    cloud = sqo3d.from_open3d(pcd, sensor_origin=(0, 0, 0.1))
    assert isinstance(cloud, sqgrasp.PointCloud) and len(cloud) == 3  # the NaN row is dropped
    np.testing.assert_array_equal(cloud.points, points[[0, 1, 3]])
    np.testing.assert_array_equal(cloud.colors, [[255, 0, 0], [0, 128, 0], [51, 102, 255]])
    np.testing.assert_array_equal(cloud.sensor_origin, [0, 0, 0.1])
    plain = o3d.geometry.PointCloud()
    plain.points = o3d.utility.Vector3dVector(points[:2])
    assert sqo3d.from_open3d(plain).colors is None


def test_from_open3d_bad_input():
    with pytest.raises(ValueError, match="no finite point"):
        sqo3d.from_open3d(o3d.geometry.PointCloud())
    with pytest.raises(TypeError, match="open3d.geometry.PointCloud"):
        sqo3d.from_open3d(np.zeros((3, 3)))


def test_to_open3d_round_trip(shared_data):
    cloud = sqgrasp.read_point_cloud(str(shared_data / "mosd" / "learn" / "learn0.pcd"))
    pcd = sqo3d.to_open3d(cloud)
    assert isinstance(pcd, o3d.geometry.PointCloud) and pcd.has_colors()
    np.testing.assert_array_equal(np.asarray(pcd.points), cloud.points)
    back = sqo3d.from_open3d(pcd, sensor_origin=cloud.sensor_origin)
    np.testing.assert_array_equal(back.points, cloud.points)
    np.testing.assert_array_equal(back.colors, cloud.colors)
    from_array = sqo3d.to_open3d(np.zeros((4, 3)))
    assert len(from_array.points) == 4 and not from_array.has_colors()
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        sqo3d.to_open3d(np.zeros((4, 2)))


def test_superquadric_mesh():
    X = np.eye(4)
    X[:3, 3] = [0.1, 0.2, 0.6]
    sq = sqgrasp.Superquadric([0.05, 0.03, 0.02], 0.7, 1.2, X)
    mesh = sqo3d.superquadric_mesh(sq, n_eta=24, n_omega=48, color=(1, 0, 0))
    vertices, triangles = sq.mesh(24, 48)
    np.testing.assert_array_equal(np.asarray(mesh.vertices), vertices)
    np.testing.assert_array_equal(np.asarray(mesh.triangles), triangles)
    assert mesh.is_watertight() and mesh.is_orientable()
    assert mesh.get_volume() == pytest.approx(sq.volume_m3, rel=0.02)
    assert mesh.has_vertex_normals()
    # Outward normals: pointing away from the centre.
    normals = np.asarray(mesh.vertex_normals)
    assert np.all(np.einsum("ij,ij->i", normals, vertices - sq.center) > 0)
    np.testing.assert_array_equal(np.asarray(mesh.vertex_colors)[0], [1, 0, 0])
    with pytest.raises(ValueError, match="color"):
        sqo3d.superquadric_mesh(sq, color=(2, 0, 0))
    with pytest.raises(TypeError, match="Superquadric"):
        sqo3d.superquadric_mesh("sphere")


def test_gripper_line_set():
    g = sqgrasp.gripper_preset("franka")
    identity = sqo3d.gripper_line_set(g, np.eye(4), 0.04)
    points = np.asarray(identity.points)
    lines = np.asarray(identity.lines)
    assert points.shape == (20, 3) and lines.shape == (26, 2)
    centers, half = sqgrasp.gripper_bodies(g, 0.04)
    for finger in range(2):
        corners = points[8 * finger:8 * finger + 8]
        np.testing.assert_allclose(corners.min(axis=0), centers[finger] - half[finger])
        np.testing.assert_allclose(corners.max(axis=0), centers[finger] + half[finger])
    # Every box edge is axis-aligned and as long as the box's extent on that axis.
    edges = points[lines[:24, 1]] - points[lines[:24, 0]]
    assert np.all(np.count_nonzero(np.abs(edges) > 1e-12, axis=1) == 1)
    # The bridge joins the finger roots; the stem reaches back to the palm's back.
    np.testing.assert_allclose(points[lines[24]], [[0, 0.026, -0.04], [0, -0.026, -0.04]])
    np.testing.assert_allclose(points[lines[25]], [[0, 0, -0.04], [0, 0, -0.103]])
    # Posed: the same points moved rigidly.
    X = np.eye(4)
    X[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    X[:3, 3] = [0.3, 0.1, 0.5]
    posed = np.asarray(sqo3d.gripper_line_set(g, X, 0.04, color=(0, 1, 0)).points)
    np.testing.assert_allclose(posed, points @ X[:3, :3].T + X[:3, 3])


def test_gripper_line_set_bad_input():
    g = sqgrasp.gripper_preset("franka")
    with pytest.raises(ValueError, match="X_WG is not a rigid transform"):
        sqo3d.gripper_line_set(g, 2 * np.eye(4), 0.04)
    with pytest.raises(ValueError, match="X_WG must be a 4 x 4"):
        sqo3d.gripper_line_set(g, np.eye(3), 0.04)
    with pytest.raises(ValueError, match="opening_m 0.2 must be between 0"):
        sqo3d.gripper_line_set(g, np.eye(4), 0.2)
    with pytest.raises(TypeError, match="GripperSpec"):
        sqo3d.gripper_line_set("franka", np.eye(4), 0.04)


def fake_plan(num_grasps=3):
    """A stand-in with the plan result's attributes (docs/python.md)."""
    sq = sqgrasp.Superquadric([0.03, 0.03, 0.05], 0.5, 1.0)
    moved = np.eye(4)
    moved[:3, 3] = [0.2, 0.0, 0.1]
    poses = np.tile(np.eye(4), (num_grasps, 1, 1))
    poses[:, 0, 3] = np.arange(num_grasps) * 0.1
    return types.SimpleNamespace(
        objects=[types.SimpleNamespace(superquadric=sq),
                 types.SimpleNamespace(superquadric=None),
                 types.SimpleNamespace(superquadric=sq.with_pose(moved))],
        poses=poses, widths=np.full(num_grasps, 0.05), gripper=sqgrasp.gripper_preset("franka"))


def test_plan_geometries():
    result = fake_plan()
    geometries = sqo3d.plan_geometries(result, top=2)
    kinds = [type(g).__name__ for g in geometries]
    assert kinds == ["TriangleMesh", "TriangleMesh", "LineSet", "LineSet"]
    best, second = geometries[2], geometries[3]
    np.testing.assert_array_equal(np.asarray(best.colors)[0], [0, 0.8, 0])
    np.testing.assert_array_equal(np.asarray(second.colors)[0], [1, 0.5, 0])
    np.testing.assert_allclose(np.asarray(second.points).mean(axis=0)[0], 0.1)
    # The two meshes get different colours.
    assert not np.array_equal(np.asarray(geometries[0].vertex_colors)[0],
                              np.asarray(geometries[1].vertex_colors)[0])
    everything = sqo3d.plan_geometries(result, top=10, cloud=np.zeros((5, 3)))
    assert type(everything[0]).__name__ == "PointCloud" and len(everything) == 1 + 2 + 3
    assert len(sqo3d.plan_geometries(result, top=0)) == 2
    assert len(sqo3d.plan_geometries(fake_plan(0))) == 2


def test_plan_geometries_bad_input():
    result = fake_plan()
    with pytest.raises(ValueError, match="top must be a whole number"):
        sqo3d.plan_geometries(result, top=-1)
    with pytest.raises(ValueError, match="top must be a whole number"):
        sqo3d.plan_geometries(result, top=1.5)
    result.widths = result.widths[:2]
    with pytest.raises(ValueError, match="3 poses but 2 widths"):
        sqo3d.plan_geometries(result)
