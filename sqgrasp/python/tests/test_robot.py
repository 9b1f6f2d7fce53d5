"""Robots, IK, reachability maps and base placement from Python, against the CLI."""

import json
import math
import pathlib
import pickle
import subprocess

import numpy as np
import pytest

import sqgrasp

# A coarse map: 10^3 voxels, built in well under a second.
COARSE = dict(resolution_m=0.2, radius_m=1.0)


def run_cli(bin_dir, *args):
    result = subprocess.run([str(bin_dir / "sqgrasp"), *map(str, args)], capture_output=True,
                            text=True, timeout=300)
    return result


def quaternion_wxyz(R):
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    trace = np.trace(R)
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    return q


def pose_args(X):
    return [*X[:3, 3], *quaternion_wxyz(X[:3, :3])]


def random_in_limits(robot, count, seed):
    rng = np.random.default_rng(seed)
    lower = np.maximum(robot.lower, -math.pi)
    upper = np.minimum(robot.upper, math.pi)
    return rng.uniform(lower, upper, size=(count, robot.dof))


@pytest.fixture(scope="module")
def ur5():
    return sqgrasp.Robot.load("ur5")


@pytest.fixture(scope="module")
def panda():
    return sqgrasp.Robot.load("panda")


@pytest.fixture(scope="module")
def ur5_map(ur5):
    return sqgrasp.ReachabilityMap.build(ur5, **COARSE)


@pytest.fixture(scope="module")
def kdl_robot(tmp_path_factory):
    """The bundled UR5 with `ik: solver: kdl`, written beside its URDF."""
    yaml_text, urdf_text = sqgrasp.Robot.bundled_files("ur5")
    folder = tmp_path_factory.mktemp("kdl_robot")
    (folder / "ur5.urdf").write_text(urdf_text)
    lines, skip = [], False
    for line in yaml_text.splitlines():
        if line.startswith("ik:"):
            lines += ["ik:", "  solver: kdl", "  restarts: 20", "  seed: 1"]
            skip = True
            continue
        if skip and line.startswith("  "):
            continue
        skip = False
        lines.append(line)
    path = folder / "ur5_kdl.yaml"
    path.write_text("\n".join(lines) + "\n")
    return sqgrasp.Robot.load(str(path))


# --- Robot ---------------------------------------------------------------


def test_bundled_robots_and_properties(ur5, panda):
    assert sqgrasp.bundled_robot_names() == ["ur5", "ur5e", "panda"]
    assert sqgrasp.Robot.bundled_robot_names() == sqgrasp.bundled_robot_names()
    assert (ur5.name, ur5.dof, ur5.ik_solver) == ("ur5", 6, "ur")
    assert (panda.name, panda.dof, panda.ik_solver) == ("panda", 7, "panda")
    assert ur5.lower.shape == (6,) and ur5.upper.shape == (6,)
    assert np.all(ur5.lower < ur5.upper)
    np.testing.assert_allclose(panda.upper[0], 2.8973, atol=1e-4)
    np.testing.assert_array_equal(ur5.tool_offset, np.eye(4))
    # UR5: a2 + a3 = 0.81725 m of arm plus the wrist offsets.
    assert 0.9 < ur5.max_reach_m < 1.5
    assert ur5.floor is not None and ur5.floor.normal[2] == pytest.approx(1.0)
    assert ur5.collision_margin_m == pytest.approx(0.01)
    assert repr(ur5) == "Robot('ur5', dof=6, ik_solver='ur')"


def test_fk_of_the_zero_configuration_matches_the_dh_table(ur5):
    # Standard DH of the UR5 at q = 0: the flange at (a2 + a3, -(d4 + d6), d1 - d5).
    X = ur5.fk(np.zeros(6))
    assert X.shape == (4, 4)
    np.testing.assert_allclose(X[:3, 3], [-0.425 - 0.39225, -0.10915 - 0.0823,
                                          0.089159 - 0.09465], atol=1e-9)
    np.testing.assert_allclose(X[3], [0, 0, 0, 1])


def test_fk_batched_equals_one_by_one(ur5, panda):
    for robot in (ur5, panda):
        q = random_in_limits(robot, 20, 1)
        batch = robot.fk(q)
        assert batch.shape == (20, 4, 4)
        for i in range(20):
            np.testing.assert_array_equal(batch[i], robot.fk(q[i]))


def test_ik_returns_every_solution_and_each_reaches_the_pose(ur5, panda):
    for robot, minimum in ((ur5, 2), (panda, 1)):
        for q in random_in_limits(robot, 10, 2):
            X = robot.fk(q)
            solutions = robot.ik(X)
            assert solutions.ndim == 2 and solutions.shape[1] == robot.dof
            assert len(solutions) >= minimum
            for s in solutions:
                np.testing.assert_allclose(robot.fk(s), X, atol=1e-7)
                assert np.all(s >= robot.lower - 1e-12) and np.all(s <= robot.upper + 1e-12)
    # UR: the generating configuration is among the (up to 8) branches.
    q = np.array([0.3, -1.1, 1.4, -0.6, 0.9, 0.2])
    solutions = ur5.ik(ur5.fk(q))
    assert len(solutions) <= 8
    assert np.min(np.abs(solutions - q).max(axis=1)) < 1e-7


def test_ik_of_an_unreachable_pose_is_empty(ur5):
    X = np.eye(4)
    X[:3, 3] = [3.0, 0.0, 0.0]
    assert ur5.ik(X).shape == (0, 6)
    assert ur5.collision_free_ik(X) is None


def test_ik_batch_equals_ik_and_flat_layout(ur5, panda):
    # 600 poses: more than one sub-range (256) when threaded.
    count = 600
    for robot in (ur5, panda):
        X = robot.fk(random_in_limits(robot, count, 3))
        X[7, :3, 3] = [3.0, 0.0, 0.0]  # unreachable: no solution
        one_by_one = [robot.ik(x) for x in X]
        assert len(one_by_one[7]) == 0
        for threads in (1, 0, 3):
            batch = robot.ik_batch(X, num_threads=threads)
            assert isinstance(batch, list) and len(batch) == count
            for a, b in zip(batch, one_by_one):
                assert a.shape == b.shape
                np.testing.assert_array_equal(a, b)
        solutions, offsets = robot.ik_batch(X, flat=True)
        assert offsets.shape == (count + 1,) and offsets[0] == 0
        assert offsets[-1] == len(solutions) == sum(len(s) for s in one_by_one)
        for i in range(count):
            np.testing.assert_array_equal(solutions[offsets[i]:offsets[i + 1]], one_by_one[i])
    assert len(ur5.ik_batch(np.eye(4))) == 1
    assert ur5.ik_batch(np.zeros((0, 4, 4))) == []


def test_kdl_robot_solves_with_and_without_seed(kdl_robot, ur5):
    assert kdl_robot.ik_solver == "kdl" and kdl_robot.name == "ur5"
    q = np.array([0.3, -1.1, 1.4, -0.6, 0.9, 0.2])
    X = kdl_robot.fk(q)
    np.testing.assert_allclose(X, ur5.fk(q), atol=1e-9)
    solutions = kdl_robot.ik(X)
    assert len(solutions) >= 1
    np.testing.assert_allclose(kdl_robot.fk(solutions[0]), X, atol=1e-6)
    seeded = kdl_robot.ik(X, seed=q)
    np.testing.assert_allclose(seeded[0], q, atol=1e-6)
    assert len(kdl_robot.ik_batch(X[None])) == 1


def test_collision_checks(ur5):
    # Folded onto itself: the forearm back through the upper arm.
    assert ur5.in_self_collision(np.array([0, -1.57, 3.1, 0, 0, 0]))
    assert ur5.in_collision(np.array([0, -1.57, 3.1, 0, 0, 0]))
    free = np.array([0.0, -1.57, 1.2, -1.2, -1.57, 0.0])
    assert not ur5.in_self_collision(free) and not ur5.in_collision(free)
    # Reaching down through the floor (z = 0 in B) collides with it, not with itself.
    down = np.array([0.0, 0.6, 0.5, 0.0, 0.0, 0.0])
    assert ur5.fk(down)[2, 3] < -0.1
    assert not ur5.in_self_collision(down) and ur5.in_collision(down)
    # An obstacle plane above the arm (z <= 0.05 is free) makes the free pose collide.
    ceiling = sqgrasp.Plane([0, 0, -1], 0.05)
    assert ur5.in_collision(free, [ceiling])
    batch = ur5.in_collision(np.stack([free, down]))
    assert batch.dtype == bool and batch.tolist() == [False, True]
    assert ur5.in_self_collision(np.stack([free, down])).tolist() == [False, False]


def test_collision_free_ik_is_an_ik_solution_free_of_collision(ur5):
    X = ur5.fk(np.array([0.0, -1.57, 1.2, -1.2, -1.57, 0.0]))
    q = ur5.collision_free_ik(X)
    assert q.shape == (6,)
    np.testing.assert_allclose(ur5.fk(q), X, atol=1e-7)
    assert not ur5.in_collision(q)
    # A plane every solution crosses (the arm must stay below z = -1): none.
    assert ur5.collision_free_ik(X, [sqgrasp.Plane([0, 0, -1], -1.0)]) is None


def test_robot_bad_input_raises_value_error_naming_the_argument(ur5, tmp_path):
    with pytest.raises(ValueError, match=r"q must be a \(6,\) array.*got shape \(5,\)"):
        ur5.fk(np.zeros(5))
    with pytest.raises(ValueError, match=r"q must be.*got shape \(3, 7\)"):
        ur5.fk(np.zeros((3, 7)))
    with pytest.raises(ValueError, match="q row 1 is not finite"):
        ur5.fk(np.array([np.zeros(6), [0, 0, np.nan, 0, 0, 0]]))
    with pytest.raises(ValueError, match="X_BT must be a 4 x 4"):
        ur5.ik(np.eye(3))
    with pytest.raises(ValueError, match="X_BT is not a rigid transform"):
        ur5.ik(2 * np.eye(4))
    with pytest.raises(ValueError, match=r"seed must be a \(6,\) array"):
        ur5.ik(np.eye(4), seed=np.zeros(7))
    bad = np.stack([np.eye(4)] * 3)
    bad[2, 0, 0] = np.inf
    with pytest.raises(ValueError, match=r"X\[2\] has a non-finite entry"):
        ur5.ik_batch(bad)
    with pytest.raises(ValueError, match="num_threads"):
        ur5.ik_batch(np.stack([np.eye(4)]), num_threads=-1)
    with pytest.raises(ValueError, match=r"q must be a \(6,\)"):
        ur5.in_self_collision([1, 2])
    with pytest.raises(ValueError, match=r"q must be"):
        ur5.in_collision("nonsense")
    with pytest.raises(ValueError, match="X_BT"):
        ur5.collision_free_ik(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="robot 'nope'"):
        sqgrasp.Robot.load("nope")
    (tmp_path / "bad.yaml").write_text("name: x\n")
    with pytest.raises(ValueError, match="bad.yaml"):
        sqgrasp.Robot.load(str(tmp_path / "bad.yaml"))
    with pytest.raises(ValueError):
        sqgrasp.Robot.bundled_files("nope")


# --- ReachabilityMap -----------------------------------------------------


def test_options_defaults_are_the_clis():
    o = sqgrasp.ReachMapOptions()
    assert (o.resolution_m, o.radius_m, o.azimuth_samples, o.elevation_samples,
            o.roll_samples, o.num_threads) == (0.08, 1.0, 10, 5, 1, 0)
    assert o.poses_per_sphere == 50
    assert sqgrasp.ReachMapOptions(roll_samples=2).poses_per_sphere == 100
    with pytest.raises(TypeError, match="no option 'resolution'"):
        sqgrasp.ReachMapOptions(resolution=0.1)
    with pytest.raises(ValueError, match="resolution_m"):
        sqgrasp.ReachMapOptions(resolution_m=0.0).validate()


@pytest.mark.parametrize("robot_name,cli_args,kwargs", [
    ("ur5", [], {}),
    ("panda", ["--poses-per-sphere", "10", "--rolls", "2", "--no-self-collision"],
     dict(azimuth_samples=2, roll_samples=2, check_collision=False)),
])
def test_saved_map_is_byte_identical_to_the_clis(bin_dir, tmp_path, robot_name, cli_args,
                                                 kwargs):
    cli_map = tmp_path / "cli.map"
    result = run_cli(bin_dir, "reach", "build", "--robot", robot_name, "--resolution", 0.2,
                     "--radius", 1.0, "--threads", 1, *cli_args, "-o", cli_map)
    assert result.returncode == 0, result.stderr
    robot = sqgrasp.Robot.load(robot_name)
    built = sqgrasp.ReachabilityMap.build(robot, **COARSE, **kwargs)
    py_map = tmp_path / "py.map"
    built.save(str(py_map))
    assert py_map.read_bytes() == cli_map.read_bytes()
    assert built.to_bytes() == cli_map.read_bytes()
    # The atomic writer leaves no temporary file behind.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cli.map", "py.map"]
    # Properties agree with `reach info`.
    info = json.loads(run_cli(bin_dir, "reach", "info", cli_map).stdout)
    assert built.robot == info["robot"] == robot_name
    assert built.cells_per_axis == info["cells_per_axis"] == 10
    assert built.num_voxels == info["spheres"] == 1000
    assert built.num_reachable_poses == info["reachable_poses"] > 0
    assert built.dof == info["joints"] == robot.dof
    assert built.self_collision_checked == info["self_collision_checked"]
    assert built.histogram().tolist() == [b["spheres"] for b in info["ri_histogram"]]
    assert built.options.poses_per_sphere == info["poses_per_sphere"]


def test_build_with_an_options_object_and_thread_counts_agree(ur5, ur5_map):
    options = sqgrasp.ReachMapOptions(**COARSE, num_threads=1)
    assert sqgrasp.ReachabilityMap.build(ur5, options).to_bytes() == ur5_map.to_bytes()
    # Keywords override the options object.
    finer = sqgrasp.ReachabilityMap.build(ur5, options, resolution_m=0.25)
    assert finer.options.resolution_m == 0.25 and finer.cells_per_axis == 8
    with pytest.raises(TypeError, match="options must be a ReachMapOptions"):
        sqgrasp.ReachabilityMap.build(ur5, options=3)
    with pytest.raises(TypeError, match="no option 'resolution'"):
        sqgrasp.ReachabilityMap.build(ur5, resolution=0.2)
    with pytest.raises(ValueError, match="ReachMapOptions: resolution_m is -1"):
        sqgrasp.ReachabilityMap.build(ur5, resolution_m=-1.0)


def test_round_trips(ur5_map, tmp_path):
    data = ur5_map.to_bytes()
    assert data[:7] == b"SQGRMAP"
    assert sqgrasp.ReachabilityMap.from_bytes(data).to_bytes() == data
    assert pickle.loads(pickle.dumps(ur5_map)).to_bytes() == data
    path = tmp_path / "m.map"
    ur5_map.save(str(path))
    assert sqgrasp.ReachabilityMap.load(str(path)).to_bytes() == data
    assert "ReachabilityMap(robot='ur5'" in repr(ur5_map)


def test_query_agrees_with_the_cli(bin_dir, ur5, ur5_map, tmp_path):
    path = tmp_path / "ur5.map"
    ur5_map.save(str(path))
    poses = list(ur5.fk(random_in_limits(ur5, 5, 7)))
    far = np.eye(4)
    far[:3, 3] = [0.95, 0.95, -0.95]
    poses.append(far)
    ri = ur5_map.query(np.stack(poses))
    assert ri.shape == (6,) and ri.dtype == np.float64
    for X, value in zip(poses, ri):
        result = run_cli(bin_dir, "reach", "query", path, *pose_args(X))
        assert result.returncode == 0, result.stderr
        expected = json.loads(result.stdout)
        assert value == pytest.approx(expected["reachability"], abs=1e-9)
        assert ur5_map.query(X) == value
        seed = ur5_map.nearest_seed(X)
        if expected["seed"] is None:
            assert seed is None
        else:
            assert seed[0] == expected["seed"]["pose_index"]
            np.testing.assert_allclose(seed[1], expected["seed"]["joints_rad"], atol=1e-6)
    assert ri.max() > 0


def test_reachability_and_grids(ur5_map):
    centers = ur5_map.voxel_centers()
    grid = ur5_map.ri_grid()
    n = ur5_map.cells_per_axis
    assert centers.shape == (n, n, n, 3) and grid.shape == (n, n, n)
    np.testing.assert_allclose(centers[0, 0, 0], [-0.9, -0.9, -0.9])
    np.testing.assert_allclose(centers[3, 1, 0], [-0.3, -0.7, -0.9])
    np.testing.assert_array_equal(ur5_map.reachability(centers.reshape(-1, 3)), grid.reshape(-1))
    assert ur5_map.reachability([0.0, 0.0, 5.0]) == 0.0
    assert ur5_map.reachability(np.array([[np.nan, 0, 0]]))[0] == 0.0
    counts, _ = np.histogram(np.minimum(grid, 99.999), bins=10, range=(0, 100))
    assert counts.tolist() == ur5_map.histogram().tolist()
    centers_p, poses, joints = ur5_map.reachable_poses()
    assert len(centers_p) == len(poses) == len(joints) == ur5_map.num_reachable_poses
    assert joints.shape[1] == 6 and poses.shape[1:] == (4, 4)


def test_every_stored_pose_is_pose_reachable_and_its_joints_reach_it(ur5, ur5_map):
    _, poses, joints = ur5_map.reachable_poses()
    assert ur5_map.pose_reachable(poses).all()
    assert ur5_map.pose_reachable(poses, num_threads=0).all()
    np.testing.assert_allclose(ur5.fk(joints[::97]), poses[::97], atol=1e-5)
    assert ur5_map.query(poses).min() > 0
    far = np.eye(4)
    far[:3, 3] = [0.95, 0.95, -0.95]
    assert ur5_map.pose_reachable(far) is False
    mixed = ur5_map.pose_reachable(np.stack([poses[0], far]))
    assert mixed.dtype == bool and mixed.tolist() == [True, False]


def test_vectorised_query_threads_agree(ur5_map):
    rng = np.random.default_rng(5)
    poses = np.tile(np.eye(4), (200000, 1, 1))
    poses[:, :3, 3] = rng.uniform(-1.1, 1.1, size=(200000, 3))
    one = ur5_map.query(poses)
    np.testing.assert_array_equal(one, ur5_map.query(poses, num_threads=0))
    np.testing.assert_array_equal(one, ur5_map.reachability(poses[:, :3, 3]))


def test_map_bad_input(ur5_map, bin_dir, tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_bytes(b"garbage\n")
    cli = run_cli(bin_dir, "reach", "info", bad)
    assert cli.returncode != 0
    with pytest.raises(ValueError) as error:
        sqgrasp.ReachabilityMap.load(str(bad))
    assert "no SQGRMAP header" in str(error.value) and str(error.value) in cli.stderr
    truncated = ur5_map.to_bytes()[:-20]
    with pytest.raises(ValueError, match="<bytes>"):
        sqgrasp.ReachabilityMap.from_bytes(truncated)
    with pytest.raises(ValueError, match="mine.map"):
        sqgrasp.ReachabilityMap.from_bytes(truncated, "mine.map")
    with pytest.raises(ValueError, match="missing.map"):
        sqgrasp.ReachabilityMap.load(str(tmp_path / "missing.map"))
    with pytest.raises(ValueError, match="ReachabilityMap.save"):
        ur5_map.save(str(tmp_path / "no_such_dir" / "m.map"))
    with pytest.raises(ValueError, match=r"poses must be an \(N, 4, 4\) array.*\(3, 4\)"):
        ur5_map.query(np.zeros((3, 4)))
    poses = np.tile(np.eye(4), (5, 1, 1))
    poses[3, 0, 1] = 0.5
    with pytest.raises(ValueError, match=r"poses\[3\] is not a rigid transform"):
        ur5_map.query(poses)
    poses[3] = np.eye(4)
    poses[1, 2, 3] = np.nan
    with pytest.raises(ValueError, match=r"poses\[1\] has a non-finite entry"):
        ur5_map.pose_reachable(poses)
    with pytest.raises(ValueError, match="num_threads"):
        ur5_map.query(np.eye(4), num_threads=-2)
    with pytest.raises(ValueError, match=r"points must be an \(N, 3\)"):
        ur5_map.reachability(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="pose"):
        ur5_map.nearest_seed(np.zeros((4, 4)))


# --- Base placement ------------------------------------------------------


def test_base_placement_agrees_with_the_cli(bin_dir, ur5, ur5_map, tmp_path):
    # Tasks: tool poses of collision-free configurations, moved 0.6 m along
    # x in the world frame.
    X_BT = ur5.fk(np.array([[0.0, -1.57, 1.2, -1.2, -1.57, 0.0],
                            [0.5, -1.2, 1.4, -1.6, -1.57, 0.3],
                            [-0.4, -1.0, 1.0, -1.5, -1.57, 0.0]]))
    tasks = X_BT.copy()
    tasks[:, 0, 3] += 0.6
    map_path = tmp_path / "ur5.map"
    ur5_map.save(str(map_path))
    tasks_path = tmp_path / "tasks.json"
    tasks_path.write_text(json.dumps({"poses": [
        {"position_m": list(X[:3, 3]), "orientation_wxyz": quaternion_wxyz(X[:3, :3])}
        for X in tasks]}))
    args = ["--resolution", 0.1, "--yaw-samples", 12, "--top", 5]
    result = run_cli(bin_dir, "reach", "base", map_path, "--tasks", tasks_path, *args)
    assert result.returncode == 0, result.stderr
    expected = json.loads(result.stdout)["placements"]
    placements = sqgrasp.rank_base_placements(ur5_map, ur5, tasks, resolution_m=0.1,
                                              yaw_samples=12, top=5)
    assert len(placements) == len(expected) == 5
    for p, e in zip(placements, expected):
        assert isinstance(p, sqgrasp.BasePlacement)
        assert p.pose.shape == (4, 4)
        np.testing.assert_allclose(p.pose[:3, 3], e["position_m"], atol=1e-9)
        q = np.array(quaternion_wxyz(p.pose[:3, :3]))  # q and -q are one rotation
        assert abs(abs(q @ np.array(e["orientation_wxyz"])) - 1.0) < 1e-9
        assert p.yaw_rad == pytest.approx(e["yaw_rad"], abs=1e-12)
        assert p.ik_reachable == e["ik_reachable"]
        assert p.map_reachable == e["map_reachable"]
        assert p.mean_ri == pytest.approx(e["mean_ri"], abs=1e-9)
        np.testing.assert_allclose(p.task_ri, e["task_ri"], atol=1e-9)
        assert p.task_reached.tolist() == e["task_reached"]
    best = placements[0]
    assert best.ik_reachable == 3
    # The best base, moved back, puts the tasks where its IK reaches them.
    X_BW = np.linalg.inv(best.pose)
    for X in tasks:
        assert ur5.collision_free_ik(X_BW @ X) is not None


def test_base_placement_options_and_bad_input(ur5, panda, ur5_map):
    o = sqgrasp.BasePlacementOptions()
    assert (o.floor_z_m, o.resolution_m, o.yaw_samples, o.verify_candidates, o.top,
            o.num_threads) == (0.0, 0.05, 36, 64, 10, 0)
    task = ur5.fk(np.array([0.0, -1.57, 1.2, -1.2, -1.57, 0.0]))
    unverified = sqgrasp.rank_base_placements(
        ur5_map, ur5, task[None], sqgrasp.BasePlacementOptions(resolution_m=0.2, yaw_samples=4),
        verify_candidates=0, top=2)
    assert len(unverified) == 2
    assert unverified[0].ik_reachable is None and unverified[0].task_reached is None
    with pytest.raises(ValueError, match="the map is for ur5, the robot is panda"):
        sqgrasp.rank_base_placements(ur5_map, panda, task[None])
    with pytest.raises(ValueError, match="no task poses"):
        sqgrasp.rank_base_placements(ur5_map, ur5, np.zeros((0, 4, 4)))
    with pytest.raises(ValueError, match="BasePlacementOptions: yaw_samples is 0"):
        sqgrasp.rank_base_placements(ur5_map, ur5, task, yaw_samples=0)
    with pytest.raises(ValueError, match=r"task_poses\[0\] is not a rigid transform"):
        sqgrasp.rank_base_placements(ur5_map, ur5, np.zeros((1, 4, 4)))
    with pytest.raises(TypeError, match="no option 'yaw'"):
        sqgrasp.rank_base_placements(ur5_map, ur5, task, yaw=3)


def test_help_shows_docstrings():
    for obj in (sqgrasp.Robot.load, sqgrasp.Robot.ik, sqgrasp.Robot.ik_batch,
                sqgrasp.ReachabilityMap.build, sqgrasp.ReachabilityMap.query,
                sqgrasp.rank_base_placements):
        assert obj.__doc__ and len(obj.__doc__) > 40
    assert pathlib.Path(sqgrasp._robot.__file__).name == "_robot.py"
