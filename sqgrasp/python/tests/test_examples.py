"""The examples in examples/python run as documented (docs/python.md)."""

import json
import os
import subprocess
import sys



def _run(source_dir, script, *args, timeout=300):
    env = dict(os.environ)
    completed = subprocess.run([sys.executable, str(source_dir / "examples" / "python" / script),
                                *map(str, args)], capture_output=True, text=True, env=env,
                               timeout=timeout)
    assert completed.returncode == 0, completed.stderr
    return completed.stdout


def test_plan_pcd(source_dir, shared_data, tmp_path):
    out = tmp_path / "grasps.json"
    text = _run(source_dir, "plan_pcd.py", shared_data / "mosd" / "learn" / "learn3.pcd",
                "-o", out)
    document = json.loads(out.read_text())
    assert document["schema"] == "sqgrasp/1"
    assert f"{len(document['grasps'])} grasps" in text
    assert "#1 object" in text


def test_plan_depth_from_an_array(source_dir, shared_data):
    text = _run(source_dir, "plan_depth.py", "--from-pcd",
                shared_data / "mosd" / "learn" / "learn3.pcd")
    assert "640 x 480 depth image" in text
    assert "best grasp X_CG" in text


def test_plan_depth_refuses_missing_arguments(source_dir):
    completed = subprocess.run([sys.executable,
                                str(source_dir / "examples" / "python" / "plan_depth.py")],
                               capture_output=True, text=True)
    assert completed.returncode == 2 and "--from-pcd" in completed.stderr


def test_reach_filter(source_dir, shared_data, tmp_path):
    map_path = tmp_path / "ur5.sqrm"
    text = _run(source_dir, "reach_filter.py", shared_data / "mosd" / "learn" / "learn3.pcd",
                "--map", map_path)
    assert map_path.is_file()
    assert "UR5 in the loop:" in text and "free hand:" in text
    # A second run loads the saved map and finds the same grasps.
    again = _run(source_dir, "reach_filter.py", shared_data / "mosd" / "learn" / "learn3.pcd",
                 "--map", map_path)
    assert again.splitlines()[1:] == text.splitlines()[1:]


def test_clear_table(source_dir):
    text = _run(source_dir, "clear_table.py", "--rounds", "1", "--objects", "primitives")
    lines = text.splitlines()
    assert lines[0].startswith("round 0: ") and any(l.startswith("round 0 ended: ") for l in lines)
    assert lines[-1].startswith("1 rounds: GSR ")
