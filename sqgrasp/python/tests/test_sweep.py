"""The Dask sweep example (examples/dask/sweep.py) on a LocalCluster of 2
worker processes: its merged RESULTS.json is the single-process run's (but
for the measured times) and its merged map is the single build's, byte for
byte."""

import json
import subprocess
import sys

import pytest

SIM_ARGS = ["--objects", "primitives", "--planner", "baseline", "--objects-per-round", "3",
            "--seed", "2"]
REACH_ARGS = ["--robot", "ur5", "--resolution", "0.25", "--threads", "1"]


def _without_times(doc):
    """The document without what is measured, not simulated: wall and planning times."""
    doc = dict(doc)
    del doc["wall_time_s"]
    del doc["planning_ms"]
    rounds = []
    for round_ in doc["rounds"]:
        round_ = dict(round_)
        round_["attempts"] = [{k: v for k, v in a.items() if k != "planning_ms"}
                              for a in round_["attempts"]]
        rounds.append(round_)
    doc["rounds"] = rounds
    return doc


def _sweep(source_dir, bin_dir, out, *extra):
    return subprocess.run(
        [sys.executable, str(source_dir / "examples" / "dask" / "sweep.py"),
         "--bin-dir", str(bin_dir), "--out", str(out), *extra],
        capture_output=True, text=True, timeout=300, check=False)


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory, source_dir, bin_dir):
    """A tiny sweep: 4 rounds in 2 shards and a coarse UR5 map in 2 shards."""
    out = tmp_path_factory.mktemp("sweep")
    done = _sweep(source_dir, bin_dir, out, "--rounds", "4", "--shards", "2", "--workers", "2",
                  "--sim-args", " ".join(SIM_ARGS), "--reach-shards", "2",
                  "--reach-args", " ".join(REACH_ARGS))
    assert done.returncode == 0, done.stderr
    assert "merged from 2 shards" in done.stderr
    return out


def test_merged_results_are_the_single_process_run(sweep_dir, bin_dir, tmp_path):
    single = tmp_path / "single.json"
    subprocess.run([str(bin_dir / "sqgrasp-sim"), *SIM_ARGS, "--rounds", "4", "-o", str(single)],
                   check=True, capture_output=True)
    merged = json.loads((sweep_dir / "RESULTS.json").read_text())
    whole = json.loads(single.read_text())
    assert merged["rounds_run"] == 4
    assert [r["round"] for r in merged["rounds"]] == [0, 1, 2, 3]
    assert "shard" not in merged
    assert _without_times(merged) == _without_times(whole)
    # The merged wall time is the shards' summed.
    shards = [json.loads((sweep_dir / "shards" / f"sim_{i}_of_2.json").read_text())
              for i in range(2)]
    assert [s["shard"]["index"] for s in shards] == [0, 1]
    assert merged["wall_time_s"] == pytest.approx(sum(s["wall_time_s"] for s in shards))


def test_merged_map_is_the_single_build_byte_for_byte(sweep_dir, bin_dir, tmp_path):
    single = tmp_path / "single.map"
    subprocess.run([str(bin_dir / "sqgrasp"), "reach", "build", *REACH_ARGS, "-o", str(single)],
                   check=True, capture_output=True)
    merged = (sweep_dir / "reach.map").read_bytes()
    assert merged[:8] == b"SQGRMAP\0"
    assert merged == single.read_bytes()
    for i in range(2):
        assert (sweep_dir / "shards" / f"reach_{i}_of_2.map").read_bytes()[:8] == b"SQGRSHD\0"


def test_bad_arguments_and_a_failing_shard(source_dir, bin_dir, tmp_path):
    done = _sweep(source_dir, bin_dir, tmp_path / "a", "--rounds", "2", "--shards", "3")
    assert done.returncode == 2
    assert "--shards 3: pass 0 to 2" in done.stderr
    done = _sweep(source_dir, tmp_path, tmp_path / "b")
    assert done.returncode == 2
    assert "has no sqgrasp" in done.stderr
    # A shard that fails (an unknown planner) fails the sweep with its message.
    done = _sweep(source_dir, bin_dir, tmp_path / "c", "--rounds", "2", "--shards", "2",
                  "--workers", "1", "--sim-args", "--objects primitives --planner magic",
                  "--reach-shards", "0")
    assert done.returncode == 1
    assert "--planner 'magic' is unknown" in done.stderr
    assert not (tmp_path / "c" / "RESULTS.json").exists()
