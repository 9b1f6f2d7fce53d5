"""Planner from Python: arrays in ranking order, and to_json() equal to `sqgrasp plan`."""

import json
import subprocess
import threading

import numpy as np
import pytest

import sqgrasp


def _without_timing(document):
    """The sqgrasp/1 document without its wall times (they differ run to run)."""
    document = dict(document)
    document.pop("timing_ms")
    for obj in document["objects"]:
        if obj.get("fit"):
            obj["fit"] = {k: v for k, v in obj["fit"].items() if k != "time_ms"}
    return document


def _cli_plan(bin_dir, tmp_path, scene, *args):
    out = tmp_path / "cli.json"
    subprocess.run([str(bin_dir / "sqgrasp"), "plan", str(scene), "-o", str(out), *args],
                   check=True, capture_output=True)
    return json.loads(out.read_text())


@pytest.fixture(scope="module")
def scene(shared_data):
    return shared_data / "mosd" / "learn" / "learn3.pcd"


@pytest.fixture(scope="module")
def cloud(scene):
    return sqgrasp.read_point_cloud(str(scene))


def test_default_plan_equals_cli(bin_dir, tmp_path, scene, cloud):
    # Without the wall-time budget, so that a loaded machine cannot cut one
    # of the two plans short (the budget's own test is below).
    result = sqgrasp.Planner(grasp_budget_ms=0).plan(cloud)
    ours = json.loads(result.to_json())
    assert ours["frame"] == "camera" and len(ours["grasps"]) > 0
    assert ours["timing_ms"]["grasp_budget"] is None
    assert all(obj["hypotheses_skipped"] == 0 for obj in ours["objects"])
    cli = _cli_plan(bin_dir, tmp_path, scene, "--grasp-budget-ms", "0")
    assert _without_timing(ours) == _without_timing(cli)


def test_grasp_budget_and_new_grasp_options(cloud):
    planner = sqgrasp.Planner()
    assert planner.options.grasp_budget_ms == 50.0
    grasp = planner.options.grasp
    assert grasp.exact_collision is True
    assert grasp.free_space_margin_m == pytest.approx(0.01)
    assert (grasp.extra_heights, grasp.sampled_headings) == (3, 12)
    document = json.loads(planner.plan(cloud).to_json())
    assert document["timing_ms"]["grasp_budget"] == 50.0
    # A budget of a nanosecond: only the base approaches are tried, the tilted
    # ones are skipped, and an object left without a grasp says why.
    tight = sqgrasp.Planner(grasp_budget_ms=1e-6).plan(cloud)
    skipped = [obj.num_skipped for obj in tight.objects]
    assert sum(skipped) > 0
    assert [o["hypotheses_skipped"] for o in json.loads(tight.to_json())["objects"]] == skipped
    for obj in tight.objects:
        if obj.num_grasps == 0 and obj.num_skipped > 0:
            assert "time budget ran out" in obj.no_grasp_reason
    with pytest.raises(ValueError, match="grasp_budget_ms"):
        sqgrasp.Planner(grasp_budget_ms=-1)
    options = sqgrasp.PlannerOptions()
    options.grasp.exact_collision = False
    options.grasp.free_space_margin_m = -1.0
    assert len(sqgrasp.Planner(options, grasp_budget_ms=0).plan(cloud)) > 0


def test_options_and_world_frame_equal_cli(bin_dir, tmp_path, scene, cloud):
    pose_words = ["0.5", "-0.2", "0.8", "0", "1", "0", "0"]
    X_WC = np.eye(4)
    X_WC[:3, :3] = np.diag([1.0, -1.0, -1.0])  # the quaternion (w, x, y, z) = (0, 1, 0, 0)
    X_WC[:3, 3] = [0.5, -0.2, 0.8]
    planner = sqgrasp.Planner(gripper="robotiq-2f85", top_per_object=3, friction=0.4,
                              grasp_budget_ms=0)
    result = planner.plan(cloud, camera_pose=X_WC)
    assert result.frame == "world"
    ours = json.loads(result.to_json(top_overall=4))
    cli = _cli_plan(bin_dir, tmp_path, scene, "--gripper", "robotiq-2f85", "--top", "3",
                    "--friction", "0.4", "--camera-pose", *pose_words, "--top-overall", "4",
                    "--grasp-budget-ms", "0")
    assert _without_timing(ours) == _without_timing(cli)


def test_robot_filter_equals_cli(bin_dir, tmp_path, scene, cloud):
    # A UR5 on the table top beside the objects, in the camera frame (x right,
    # y down, z forward): its base z axis is the camera's -y (up).
    base_words = ["0.0", "0.3", "1.0", "0.7071067811865476", "0.7071067811865476", "0", "0"]
    X_WB = np.eye(4)
    X_WB[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    X_WB[:3, 3] = [0.0, 0.3, 1.0]
    result = sqgrasp.Planner(robot="ur5", robot_base=X_WB, grasp_budget_ms=0).plan(cloud)
    cli = _cli_plan(bin_dir, tmp_path, scene, "--robot", "ur5", "--robot-base", *base_words,
                    "--grasp-budget-ms", "0")
    assert _without_timing(json.loads(result.to_json())) == _without_timing(cli)


def test_arrays_follow_the_ranking(cloud):
    result = sqgrasp.Planner().plan(cloud)
    document = json.loads(result.to_json())
    m = len(document["grasps"])
    assert result.poses.shape == (m, 4, 4) and result.pregrasp_poses.shape == (m, 4, 4)
    assert result.widths.shape == result.scores.shape == result.object_ids.shape == (m,)
    for k, grasp in enumerate(document["grasps"]):
        np.testing.assert_allclose(result.poses[k][:3, 3], grasp["position_m"], atol=1e-12)
        np.testing.assert_allclose(result.poses[k][:3, 2], grasp["approach"], atol=1e-12)
        np.testing.assert_allclose(result.pregrasp_poses[k][:3, 3], grasp["pregrasp_position_m"],
                                   atol=1e-12)
        assert result.widths[k] == pytest.approx(grasp["width_m"])
        assert result.scores[k] == pytest.approx(grasp["score"])
        assert result.object_ids[k] == grasp["object_id"]
    assert np.all(np.diff(result.scores) <= 1e-12)
    objects = result.objects
    assert [o.id for o in objects] == [o["id"] for o in document["objects"]]
    assert [o.num_grasps for o in objects] == [o["num_grasps"] for o in document["objects"]]
    assert sum(o.num_grasps > 0 for o in objects) >= 1
    for o, d in zip(objects, document["objects"]):
        assert (o.superquadric is None) == (d["superquadric"] is None)
        if o.superquadric is not None:
            np.testing.assert_allclose(o.superquadric.center, d["superquadric"]["position_m"],
                                       atol=1e-12)
            np.testing.assert_allclose(o.superquadric.semi_axes_m,
                                       d["superquadric"]["semi_axes_m"], atol=1e-12)
    assert result.table is not None


def test_zero_copy_array_input_matches_cloud_input(cloud):
    planner = sqgrasp.Planner(grasp_budget_ms=0)  # two plans compared: no wall-time cut
    points = np.ascontiguousarray(cloud.points)
    from_array = planner.plan(points, sensor_origin=cloud.sensor_origin)
    unorganised = sqgrasp.PointCloud.from_points(points, sensor_origin=cloud.sensor_origin)
    from_cloud = planner.plan(unorganised)
    assert _without_timing(json.loads(from_array.to_json())) == \
        _without_timing(json.loads(from_cloud.to_json()))


def test_plan_releases_the_gil(cloud):
    planner = sqgrasp.Planner(num_threads=1)
    ticks = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            ticks[0] += 1

    spinner = threading.Thread(target=spin)
    spinner.start()
    try:
        # Up to 10 plans: on a loaded machine (ctest -j2 on 2 cores) the
        # spinner may not get a core during a few of them.
        during = []
        for _ in range(10):
            before = ticks[0]
            planner.plan(cloud)
            during.append(ticks[0] - before)
            if during[-1] > 0:
                break
    finally:
        stop.set()
        spinner.join()
    # With the GIL held for the whole plan, the spinner could not run at all.
    assert max(during) > 0


def test_planner_leaves_the_callers_options_alone(cloud):
    options = sqgrasp.PlannerOptions()
    sqgrasp.Planner(options, gripper="pr2", top_per_object=2, friction=0.3, score="thesis")
    with pytest.raises(ValueError):
        sqgrasp.Planner(options, friction=-1.0)
    assert options.gripper.name == "franka" and options.top_per_object == 5
    assert options.grasp.friction_coefficient == 0.5 and options.grasp.formula == "normalized"


def test_plan_from_several_threads(cloud):
    planner = sqgrasp.Planner(num_threads=1, grasp_budget_ms=0)  # compared: no wall-time cut
    expected = _without_timing(json.loads(planner.plan(cloud).to_json()))
    results = [None] * 3

    def work(k):
        results[k] = _without_timing(json.loads(planner.plan(cloud).to_json()))

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(r == expected for r in results)


def test_fit_scene_equals_cli(bin_dir, tmp_path, scene, cloud):
    ours = json.loads(sqgrasp.fit_scene(cloud).to_json())
    out = tmp_path / "fit.json"
    subprocess.run([str(bin_dir / "sqgrasp"), "fit", str(scene), "-o", str(out)], check=True,
                   capture_output=True)
    assert _without_timing(ours) == _without_timing(json.loads(out.read_text()))


def test_model_based_split_and_merge_options(shared_data):
    # region_growing_rgb_tutorial.pcd: a cluttered scan whose segments the
    # model-based split and merge both change (docs/perception.md).
    cloud = sqgrasp.read_point_cloud(str(shared_data / "scans" / "region_growing_rgb_tutorial.pcd"))
    plain = sqgrasp.fit_scene(cloud, model_split=False, model_merge=False)
    assert plain.num_splits == 0 and plain.num_merges == 0
    merged = sqgrasp.fit_scene(cloud, model_split=False)
    assert merged.num_merges >= 1 and merged.num_splits == 0
    assert len(merged.objects) == len(plain.objects) - merged.num_merges
    both = sqgrasp.fit_scene(cloud)
    assert len(both.objects) == len(plain.objects) + both.num_splits - both.num_merges
    options = sqgrasp.SceneOptions()
    assert options.model_merge and options.merge_min_explained == 0.5
    with pytest.raises(ValueError, match="merge_min_explained"):
        sqgrasp.fit_scene(cloud, merge_min_explained=0.0)


def test_to_html_is_a_page(cloud):
    page = sqgrasp.Planner().plan(cloud).to_html(title="learn3")
    assert page.startswith("<!DOCTYPE html>") and "learn3" in page


def test_bad_input_raises_value_error(cloud):
    with pytest.raises(ValueError, match="unknown gripper|franka"):
        sqgrasp.Planner(gripper="no-such-hand")
    with pytest.raises(ValueError, match="top_per_object"):
        sqgrasp.Planner(top_per_object=-1)
    with pytest.raises(ValueError, match="normalized or thesis"):
        sqgrasp.Planner(score="best")
    with pytest.raises(ValueError, match="friction"):
        sqgrasp.Planner(friction=-1.0)
    with pytest.raises(ValueError, match="robot_base"):
        sqgrasp.Planner(robot="ur5")
    with pytest.raises(ValueError, match="need robot"):
        sqgrasp.Planner(robot_base=np.eye(4))
    planner = sqgrasp.Planner()
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        planner.plan(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="camera_pose"):
        planner.plan(cloud, camera_pose=np.ones((4, 4)))
    with pytest.raises(ValueError, match="top_overall"):
        planner.plan(cloud).to_json(top_overall=-2)
    with pytest.raises(TypeError):
        sqgrasp.Planner(no_such_option=1)
    with pytest.raises(ValueError, match="num_threads is 2.5"):
        sqgrasp.Planner(num_threads=2.5)
    with pytest.raises(ValueError, match="sensor_origin"):
        planner.plan(np.zeros((20, 3)), sensor_origin=[0, 0])
    with pytest.raises(ValueError, match="max_fit_points"):
        sqgrasp.fit_scene(cloud, max_fit_points=-5)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        sqgrasp.fit_scene(np.zeros((4, 4)))
