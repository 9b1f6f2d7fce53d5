"""sqgrasp.sim: the clutter-removal simulator as an environment, against sqgrasp-sim."""

import json
import subprocess

import numpy as np
import pytest

import sqgrasp
import sqgrasp.sim as sim

pytestmark = pytest.mark.skipif(not sim.HAS_SIM, reason="sqgrasp was built without the simulator")

ENDS = {"cleared", "no_grasp", "consecutive_failures", "attempt_limit", "simulation_unstable"}
OUTCOMES = {"success", "collision_at_pregrasp", "missed", "slipped"}


def top_down_at_highest_cluster(observation):
    """A tiny planner: straight down onto the highest object, across its narrow side.

    The returns above the table (world z > 1 cm) within 3 cm (horizontally) of
    the highest one form the cluster; the hand closes across its narrower
    horizontal extent, 2 cm below its top, pre-shaped to its width.
    """
    cloud = observation.cloud
    X_WC = observation.camera_pose
    points_W = cloud.points @ X_WC[:3, :3].T + X_WC[:3, 3]
    points_W = points_W[points_W[:, 2] > 0.01]
    if len(points_W) == 0:
        return []
    top = points_W[np.argmax(points_W[:, 2])]
    cluster = points_W[np.linalg.norm(points_W[:, :2] - top[:2], axis=1) < 0.03]
    centre = cluster[:, :2].mean(axis=0)
    spread = np.cov((cluster[:, :2] - centre).T) if len(cluster) > 2 else np.eye(2)
    narrow = np.linalg.eigh(spread)[1][:, 0]
    closing = np.array([narrow[0], narrow[1], 0.0])
    approach = np.array([0.0, 0.0, -1.0])
    X_WG = np.eye(4)
    X_WG[:3, 0] = np.cross(closing, approach)
    X_WG[:3, 1] = closing
    X_WG[:3, 2] = approach
    X_WG[:3, 3] = [centre[0], centre[1], max(top[2] - 0.02, 0.01)]
    width_m = float(np.ptp((cluster[:, :2] - centre) @ narrow)) + 0.01
    return [(X_WG, min(width_m, 0.08), 1.0)]


def check_document(doc, rounds, seed):
    """The totals of a RESULTS.json document add up over its rounds."""
    assert doc["schema"] == "sqgrasp-sim/1"
    assert doc["rounds_run"] == rounds == len(doc["rounds"])
    attempts = [a for r in doc["rounds"] for a in r["attempts"]]
    successes = sum(a["outcome"] == "success" for a in attempts)
    totals = doc["totals"]
    assert totals["attempts"] == len(attempts)
    assert totals["successes"] == successes
    assert totals["objects_placed"] == sum(len(r["objects"]) for r in doc["rounds"])
    assert totals["objects_removed"] == sum(r["removed"] for r in doc["rounds"])
    if attempts:
        assert doc["gsr"] == pytest.approx(successes / len(attempts))
    assert doc["dr"] == pytest.approx(totals["objects_removed"] / totals["objects_placed"])
    assert doc["gsr_ci95"][0] <= doc["gsr"] <= doc["gsr_ci95"][1]
    no_grasp = sum(r["end"] == "no_grasp" for r in doc["rounds"])
    # The arm's outcomes are always present; a free hand never has them.
    expected_outcomes = {"unreachable": 0, "arm_collision": 0}
    for a in attempts:
        expected_outcomes[a["outcome"]] = expected_outcomes.get(a["outcome"], 0) + 1
    if no_grasp:
        expected_outcomes["no_grasp"] = no_grasp
    assert doc["outcomes"] == expected_outcomes
    for r, round_doc in enumerate(doc["rounds"]):
        assert round_doc["round"] == r
        assert round_doc["seed"] == sim.round_seed(seed, r)
        assert round_doc["end"] in ENDS
        assert round_doc["removed"] == sum(a["outcome"] == "success" for a in round_doc["attempts"])
        for a in round_doc["attempts"]:
            assert a["outcome"] in OUTCOMES
            assert a["target"]


def without_timing(doc):
    """The document without wall time and planning times."""
    doc = json.loads(json.dumps(doc))
    del doc["wall_time_s"]
    del doc["planning_ms"]
    for round_doc in doc["rounds"]:
        for a in round_doc["attempts"]:
            del a["planning_ms"]
    return doc


def test_two_round_pile_with_a_tiny_python_planner(tmp_path):
    env = sim.ClutterRemoval(scenario="pile", objects="primitives", seed=2)
    calls = []

    def planner(observation):
        calls.append(observation)
        return top_down_at_highest_cluster(observation)

    done = []
    doc = env.run(planner, rounds=2, progress=lambda k, n: done.append((k, n)))
    check_document(doc, 2, seed=2)
    assert doc["planner"] == "python"
    assert doc["scenario"] == "pile"
    assert doc["objects_dir"] == "primitives"
    assert done == [(1, 2), (2, 2)]
    views = sum(len(r["attempts"]) for r in doc["rounds"]) + doc["outcomes"].get("no_grasp", 0)
    assert len(calls) == views
    assert doc["totals"]["successes"] >= 1  # the tiny planner clears something
    # The widths went to the record (pre-shaped grasps).
    for round_doc in doc["rounds"]:
        for a in round_doc["attempts"]:
            assert 0.0 < a["grasp"]["width_m"] <= 0.08
            assert a["grasp"]["score"] == 1.0
    env.write_results(tmp_path / "RESULTS.json")
    assert json.loads((tmp_path / "RESULTS.json").read_text()) == doc
    with pytest.raises(ValueError, match="does not exist"):
        env.write_results(tmp_path / "missing" / "RESULTS.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["RESULTS.json"]  # no temporary left


def test_run_with_the_builtin_planner_equals_sqgrasp_sim(tmp_path, bin_dir):
    out = tmp_path / "RESULTS.json"
    subprocess.run(
        [str(bin_dir / "sqgrasp-sim"), "--rounds", "2", "--scenario", "packed", "--objects",
         "primitives", "--seed", "3", "--friction", "0.9", "-o", str(out)],
        check=True, capture_output=True, timeout=300,
    )
    cli = json.loads(out.read_text())
    env = sim.ClutterRemoval(scenario="packed", objects="primitives", seed=3, sliding_friction=0.9)
    doc = env.run("sqgrasp", rounds=2)
    assert doc["planner"] == "sqgrasp"
    assert doc["physics"]["sliding_friction"] == 0.9
    assert without_timing(doc) == without_timing(cli)
    check_document(doc, 2, seed=3)
    assert doc["totals"]["attempts"] >= 2


def test_an_arm_run_equals_sqgrasp_sim_with_robot(tmp_path, bin_dir):
    out = tmp_path / "RESULTS.json"
    subprocess.run(
        [str(bin_dir / "sqgrasp-sim"), "--rounds", "1", "--objects", "primitives", "--seed", "4",
         "--robot", "ur5", "-o", str(out)],
        check=True, capture_output=True, timeout=300,
    )
    cli = json.loads(out.read_text())
    env = sim.ClutterRemoval(objects="primitives", seed=4, robot="ur5")
    assert env.options.physics.arm["robot"] == "ur5"
    assert env.options.physics.arm["X_WB"][0, 3] == pytest.approx(-0.5)
    doc = env.run("sqgrasp", rounds=1)
    assert doc["planner"] == "sqgrasp+ik-filter"
    assert doc["physics"]["arm"]["robot"] == "ur5"
    assert without_timing(doc) == without_timing(cli)
    check_document(doc, 1, seed=4)
    agnostic = env.run("sqgrasp", rounds=1, robot_filter=False)
    assert agnostic["planner"] == "sqgrasp"
    with pytest.raises(ValueError, match="kuka"):
        sim.ClutterRemoval(objects="primitives", robot="kuka")
    with pytest.raises(ValueError, match="below the table"):
        base = np.eye(4)
        base[2, 3] = -0.3
        sim.ClutterRemoval(objects="primitives", robot="ur5", robot_base=base)
    with pytest.raises(ValueError, match="arm-aware"):
        sim.ClutterRemoval(objects="primitives").run(
            "sqgrasp",
            rounds=1,
            reach=sqgrasp.ReachabilityMap.build(sqgrasp.Robot.load("ur5"), resolution_m=0.2),
        )


def test_stepping_by_hand_records_what_run_records():
    env = sim.ClutterRemoval(scenario="packed", objects="primitives", seed=4)
    doc = env.run("baseline", rounds=1)
    planner = sim.builtin_planner("baseline")
    info = env.reset()
    assert info["round"] == 0
    assert info["seed"] == sim.round_seed(4, 0) == doc["rounds"][0]["seed"]
    assert info["objects"] == doc["rounds"][0]["objects"]
    outcomes = []
    while not env.done:
        observation = env.observe()
        grasps = planner(observation)
        if not grasps:
            env.no_grasp()
            break
        # The recorded widths of the baseline are its nominal 8 cm; without a
        # width the hand opens fully, as in the run.
        outcome = env.execute(grasps[0]["X_WG"])
        assert outcome.result in OUTCOMES
        assert outcome.success == (outcome.result == "success")
        assert outcome.reason
        outcomes.append((outcome.result, outcome.object))
    want = [(a["outcome"], a["target"]) for a in doc["rounds"][0]["attempts"]]
    assert outcomes == want
    assert env.end_reason == doc["rounds"][0]["end"]
    assert env.round["removed"] == doc["rounds"][0]["removed"]
    # The next reset() is round 1 of the run; reset(seed=S) is round 0 of run S.
    assert env.reset()["seed"] == sim.round_seed(4, 1)
    assert env.reset(seed=9)["seed"] == sim.round_seed(9, 0)
    assert env.reset(round_index=5)["seed"] == sim.round_seed(9, 5)


def test_observe_gives_an_organised_cloud_consistent_with_depth_and_intrinsics():
    env = sim.ClutterRemoval(scenario="packed", objects="primitives", seed=1)
    env.reset()
    obs = env.observe()
    camera = obs.intrinsics
    assert (camera.width, camera.height, camera.fx, camera.fy) == (640, 480, 540.0, 540.0)
    np.testing.assert_array_equal(obs.K, camera.K)
    depth = obs.depth
    assert depth.shape == (480, 640) and depth.dtype == np.float32
    assert not depth.flags.writeable
    cloud = obs.cloud
    assert isinstance(cloud, sqgrasp.PointCloud)
    assert cloud.organised and (cloud.width, cloud.height) == (640, 480)
    returns = np.flatnonzero(depth.ravel() > 0)
    np.testing.assert_array_equal(cloud.source_indices, returns)
    v, u = np.divmod(returns, 640)
    z = depth.ravel()[returns]
    expected = np.stack([(u - camera.cx) / camera.fx * z, (v - camera.cy) / camera.fy * z, z], 1)
    np.testing.assert_allclose(cloud.points, expected, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(cloud.sensor_origin, [0, 0, 0])
    # The camera: a rigid X_WC 0.6 m from the workspace centre, looking at it.
    X_WC = obs.camera_pose
    np.testing.assert_allclose(X_WC[:3, :3].T @ X_WC[:3, :3], np.eye(3), atol=1e-9)
    centre = np.array([0.0, 0.0, 0.05])
    to_centre = centre - X_WC[:3, 3]
    assert np.linalg.norm(to_centre) == pytest.approx(0.6)
    np.testing.assert_allclose(X_WC[:3, 2], to_centre / 0.6, atol=1e-9)
    # Returns in W lie on the table (z ~ 0) or on objects above it.
    points_W = cloud.points @ X_WC[:3, :3].T + X_WC[:3, 3]
    assert points_W[:, 2].min() > -0.02
    assert points_W[:, 2].max() > 0.03
    labels = obs.labels
    np.testing.assert_array_equal(labels.ravel() == -2, depth.ravel() == 0)
    # Observing again before an attempt gives the same view.
    np.testing.assert_array_equal(env.observe().depth, depth)


def test_bad_input_raises_value_error(tmp_path):
    with pytest.raises(ValueError, match="scenario 'heap' is unknown, use packed or pile"):
        sim.ClutterRemoval(scenario="heap", objects="primitives")
    with pytest.raises(ValueError, match="nowhere"):
        sim.ClutterRemoval(objects=str(tmp_path / "nowhere"))
    with pytest.raises(ValueError, match="objects is required"):
        sim.ClutterRemoval()
    with pytest.raises(ValueError, match="objects_per_round is 0"):
        sim.ClutterRemoval(objects="primitives", objects_per_round=0)
    with pytest.raises(ValueError, match="finger_force_n is -1"):
        sim.ClutterRemoval(objects="primitives", finger_force_n=-1.0)
    with pytest.raises(ValueError, match="seed must be an integer"):
        sim.ClutterRemoval(objects="primitives", seed=-1)
    with pytest.raises(TypeError, match="no option 'frction'.*sliding_friction"):
        sim.ClutterRemoval(objects="primitives", frction=1.0)
    with pytest.raises(ValueError, match="leaves no object of 'primitives'"):
        sim.ClutterRemoval(objects="primitives", max_object_width_m=0.001)

    env = sim.ClutterRemoval(objects="primitives", seed=5)
    with pytest.raises(ValueError, match="no round is running; call reset"):
        env.observe()
    with pytest.raises(ValueError, match="no round is running; call reset"):
        env.execute(np.eye(4))
    env.reset()
    sheared = np.eye(4)
    sheared[0, 1] = 0.5
    with pytest.raises(ValueError, match="X_WG is not a rigid transform"):
        env.execute(sheared)
    with pytest.raises(ValueError, match="X_WG must be a 4 x 4"):
        env.execute(np.eye(3))
    with pytest.raises(ValueError, match="pre-shape width_m is -0.01"):
        env.execute(np.eye(4), width=-0.01)
    assert env.round["attempts"] == 0  # a refused grasp is no attempt
    env.no_grasp()
    assert env.done and env.end_reason == "no_grasp"
    with pytest.raises(ValueError, match=r"round 0 is over \(no_grasp\); call reset"):
        env.execute(np.eye(4))
    with pytest.raises(ValueError, match="is over"):
        env.observe()
    with pytest.raises(ValueError, match="round_index is -1"):
        env.reset(round_index=-1)

    with pytest.raises(ValueError, match="planner 'vgn' is unknown, use sqgrasp or baseline"):
        env.run("vgn", rounds=1)
    with pytest.raises(ValueError, match="rounds is 0"):
        env.run("baseline", rounds=0)
    with pytest.raises(ValueError, match="write_results.*call run"):
        env.write_results(tmp_path / "R.json")
    with pytest.raises(ValueError, match="grasp 0 \\(X_WG\\) is not a rigid transform"):
        env.run(lambda observation: [sheared], rounds=1)
    with pytest.raises(ValueError, match="without 'X_WG'"):
        env.run(lambda observation: [{"width_m": 0.05}], rounds=1)
    with pytest.raises(ValueError, match="returned a float"):
        env.run(lambda observation: 1.5, rounds=1)
    with pytest.raises(ValueError, match="returned a str"):
        env.run(lambda observation: "xyz", rounds=1)

    def failing(observation):
        raise RuntimeError("the network is not loaded")

    with pytest.raises(RuntimeError, match="the network is not loaded"):
        env.run(failing, rounds=1)


def test_properties_read_from_another_thread_while_rounds_start():
    import threading

    env = sim.ClutterRemoval(scenario="pile", objects="primitives", seed=5)
    stop = threading.Event()
    seen = []
    errors = []

    def read():
        try:
            while not stop.is_set():
                seen.append((env.round_index, tuple(env.remaining_objects), env.done))
        except Exception as error:  # noqa: BLE001 - the test reports any failure
            errors.append(error)

    reader = threading.Thread(target=read)
    reader.start()
    try:
        for r in range(8):
            info = env.reset(round_index=r)
            assert env.round_index == r and len(env.remaining_objects) == len(info["objects"])
    finally:
        stop.set()
        reader.join()
    assert not errors and seen
    assert all(len(names) <= 5 for _, names, _ in seen)
