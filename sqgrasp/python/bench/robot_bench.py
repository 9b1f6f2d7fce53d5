#!/usr/bin/env python3
"""Throughput of sqgrasp's robot bindings, beside the C++ Google Benchmark.

Measures, on this machine, in one run:

  map_query          ReachabilityMap.query() of 10^6 random tool poses (RI of
                     the voxel holding each position; every pose checked to be
                     a rigid transform), 1 thread and all cores
  map_pose_reachable ReachabilityMap.pose_reachable() of the same poses
  map_reachability   ReachabilityMap.reachability() of their (N, 3) positions
  ik_<robot>         Robot.ik_batch() (one C++ loop, GIL released; list of
                     arrays and flat=True; 1 thread and all cores) and Robot.ik()
                     called once per pose from Python, on random reachable tool
                     poses (fk of random joint angles); robots ur5 (closed
                     form), panda (closed form, 36 q7 samples) and ur5_kdl
                     (the bundled UR5 with `ik: solver: kdl`, KDL's defaults)
  cpp                the matching rows of sqgrasp-bench-robot (Google
                     Benchmark, --benchmark_format=json, medians of 5), and
                     the ratio Python / C++ per call

Every figure is the median of --repetitions runs. The map is the UR5's in the
Reuleaux configuration (`sqgrasp reach build` defaults: 0.08 m voxels, 1 m,
50 poses per sphere, collisions checked), built first (its build time is
reported too) unless --map names one. Not a test: nothing is asserted.

Usage (from the project root, after building _sqgrasp and sqgrasp-bench-robot):

  PYTHONPATH=build/python /usr/bin/python3 sqgrasp/python/bench/robot_bench.py \
      --cpp-bench build/bin/sqgrasp-bench-robot -o robot_bench.json
"""

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import sqgrasp

TARGET_QUERY_POSES_PER_S = 1e7
TARGET_UR_IK_CALLS_PER_S = 1e5


def median_time_s(function, repetitions):
    """Median wall time of `repetitions` calls of function(), seconds, the
    wall times, and the median process CPU time (all threads)."""
    times, cpu = [], []
    for _ in range(repetitions):
        start, start_cpu = time.perf_counter(), time.process_time()
        function()
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(times), times, statistics.median(cpu)


def random_rotations(count, rng):
    """Uniformly random rotation matrices (count, 3, 3) from unit quaternions."""
    q = rng.normal(size=(count, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.empty((count, 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def random_poses(count, half_side_m, rng):
    poses = np.zeros((count, 4, 4))
    poses[:, :3, :3] = random_rotations(count, rng)
    poses[:, :3, 3] = rng.uniform(-half_side_m, half_side_m, size=(count, 3))
    poses[:, 3, 3] = 1.0
    return poses


def reachable_poses(robot, count, rng):
    """fk of random joint angles (within the limits, at most +-pi)."""
    lower = np.maximum(robot.lower, -math.pi)
    upper = np.minimum(robot.upper, math.pi)
    return robot.fk(rng.uniform(lower, upper, size=(count, robot.dof)))


def kdl_ur5(folder):
    """The bundled UR5 with its `ik:` block replaced by `solver: kdl` (defaults)."""
    yaml_text, urdf_text = sqgrasp.Robot.bundled_files("ur5")
    with open(os.path.join(folder, "ur5.urdf"), "w") as f:
        f.write(urdf_text)
    lines, skip = [], False
    for line in yaml_text.splitlines():
        if line.startswith("ik:"):
            lines += ["ik:", "  solver: kdl"]
            skip = True
            continue
        if skip and line.startswith("  "):
            continue
        skip = False
        lines.append(line)
    path = os.path.join(folder, "ur5_kdl.yaml")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return sqgrasp.Robot.load(path)


def bench_map(args, rng):
    result = {}
    if args.map:
        reach_map = sqgrasp.ReachabilityMap.load(args.map)
        result["map"] = {"source": args.map}
    else:
        start = time.perf_counter()
        reach_map = sqgrasp.ReachabilityMap.build(sqgrasp.Robot.load("ur5"))
        result["map"] = {"source": "ReachabilityMap.build(ur5), sqgrasp reach build defaults",
                         "build_s": time.perf_counter() - start}
    result["map"].update(robot=reach_map.robot, cells_per_axis=reach_map.cells_per_axis,
                         reachable_poses=reach_map.num_reachable_poses)
    count = args.poses
    half = reach_map.options.radius_m * 1.1
    poses = random_poses(count, half, rng)
    positions = np.ascontiguousarray(poses[:, :3, 3])
    reach_map.query(poses[:1000])  # warm up

    def rate(name, function, **extra):
        median_s, times, cpu_s = median_time_s(function, args.repetitions)
        result[name] = dict(poses=count, median_s=median_s, times_s=times,
                            poses_per_s=count / median_s, cpu_s=cpu_s,
                            poses_per_cpu_s=count / cpu_s, **extra)

    rate("map_query_1_thread", lambda: reach_map.query(poses, num_threads=1))
    rate("map_query_all_cores", lambda: reach_map.query(poses, num_threads=0))
    rate("map_pose_reachable_1_thread", lambda: reach_map.pose_reachable(poses, num_threads=1))
    rate("map_pose_reachable_all_cores",
         lambda: reach_map.pose_reachable(poses, num_threads=0))
    rate("map_reachability_points", lambda: reach_map.reachability(positions))
    # For scale: numpy alone touching the same 128 bytes per pose once.
    rate("numpy_sum_of_the_poses", lambda: poses.sum(axis=(1, 2)))
    result["map"]["note"] = ("query checks each pose is a rigid transform and reads its "
                             "translation; numpy_sum_of_the_poses is numpy merely reading the "
                             "same (N, 4, 4) array once, for scale")
    best = max(result["map_query_1_thread"]["poses_per_s"],
               result["map_query_all_cores"]["poses_per_s"])
    result["map_query_target"] = dict(target_poses_per_s=TARGET_QUERY_POSES_PER_S,
                                      best_poses_per_s=best,
                                      met=best >= TARGET_QUERY_POSES_PER_S,
                                      ratio=best / TARGET_QUERY_POSES_PER_S)
    return result


def bench_ik(robot, label, args, rng, batch_poses, single_poses):
    poses = reachable_poses(robot, 1024, rng)
    batch = np.ascontiguousarray(np.resize(poses, (batch_poses, 4, 4)))
    robot.ik_batch(poses[:16], num_threads=1)
    out = {"robot": robot.name, "ik_solver": robot.ik_solver}
    solutions = robot.ik_batch(poses, num_threads=1, flat=True)[1]
    out["mean_solutions_per_pose"] = float(solutions[-1]) / len(poses)
    out["solved_share"] = float(np.mean(np.diff(solutions) > 0))
    for name, kwargs in (("ik_batch_list_1_thread", dict(num_threads=1)),
                         ("ik_batch_flat_1_thread", dict(num_threads=1, flat=True)),
                         ("ik_batch_list_all_cores", dict(num_threads=0))):
        median_s, times, cpu_s = median_time_s(lambda: robot.ik_batch(batch, **kwargs),
                                               args.repetitions)
        out[name] = dict(calls=batch_poses, median_s=median_s, times_s=times,
                         calls_per_s=batch_poses / median_s, cpu_s=cpu_s,
                         calls_per_cpu_s=batch_poses / cpu_s)
    singles = [np.ascontiguousarray(p) for p in np.resize(poses, (single_poses, 4, 4))]

    def one_by_one():
        for X in singles:
            robot.ik(X)

    median_s, times, cpu_s = median_time_s(one_by_one, args.repetitions)
    out["ik_one_by_one"] = dict(calls=single_poses, median_s=median_s, times_s=times,
                                calls_per_s=single_poses / median_s, cpu_s=cpu_s,
                                calls_per_cpu_s=single_poses / cpu_s)
    print(f"  {label}: ik_batch {out['ik_batch_list_1_thread']['calls_per_s']:.3g} calls/s "
          f"(flat {out['ik_batch_flat_1_thread']['calls_per_s']:.3g}, all cores "
          f"{out['ik_batch_list_all_cores']['calls_per_s']:.3g}), one by one "
          f"{out['ik_one_by_one']['calls_per_s']:.3g} calls/s", file=sys.stderr)
    return out


CPP_ROWS = {
    "ur5": "BM_UrInverseKinematics/arm:0",
    "ur5_fk": "BM_UrForwardKinematics",
    "panda": "BM_PandaInverseKinematicsSweep/q7_samples:36",
    "ur5_kdl": "BM_KdlIk/arm:0",
    "reachability": "BM_Reachability",
}


def run_cpp(path, repetitions):
    """The matching Google Benchmark rows: name -> median real time per call, seconds."""
    pattern = "BM_UrInverseKinematics|BM_UrForwardKinematics|BM_PandaInverseKinematicsSweep|" \
              "BM_KdlIk/|BM_Reachability"
    command = [path, f"--benchmark_filter={pattern}", "--benchmark_format=json",
               f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=true"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    if done.returncode != 0:
        return {"error": done.stderr.strip()[-2000:], "command": command}
    report = json.loads(done.stdout)
    units = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    rows = {}
    for row in report["benchmarks"]:
        if row.get("aggregate_name") != "median":
            continue
        # "BM_X/arm:0/repeats:5" -> "BM_X/arm:0"
        name = "/".join(part for part in row["run_name"].split("/")
                        if not part.startswith("repeats:"))
        rows[name] = dict(real_time_s=row["real_time"] * units[row["time_unit"]],
                          cpu_time_s=row["cpu_time"] * units[row["time_unit"]],
                          **{k: v for k, v in row.items()
                             if k in ("solutions", "solved", "starts")})
        rows[name]["calls_per_s"] = 1.0 / rows[name]["real_time_s"]
        rows[name]["calls_per_cpu_s"] = 1.0 / rows[name]["cpu_time_s"]
    return {"command": command, "context": report.get("context", {}), "rows": rows}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", default="robot_bench.json", help="JSON to write")
    parser.add_argument("--cpp-bench", default=None,
                        help="sqgrasp-bench-robot (default: $SQGRASP_BIN_DIR/sqgrasp-bench-robot "
                             "when set; skipped when missing)")
    parser.add_argument("--map", default=None, help="a map file instead of building the UR5's")
    parser.add_argument("--poses", type=int, default=1_000_000, help="poses per map query")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--ik-batch", type=int, default=100_000, help="poses per ik_batch call")
    parser.add_argument("--ik-single", type=int, default=20_000, help="ik() calls per run")
    args = parser.parse_args()
    rng = np.random.default_rng(1)

    result = {"schema": "sqgrasp-python-robot-bench/1", "sqgrasp": sqgrasp.__version__,
              "python": platform.python_version(), "numpy": np.__version__,
              "cpus": os.cpu_count(), "load_average": os.getloadavg(),
              "repetitions": args.repetitions,
              "note": "wall-clock rates (calls_per_s) and process-CPU rates (calls_per_cpu_s, "
                      "all threads summed); on a shared machine the CPU rates are the steadier "
                      "figure for single-thread rows"}
    print("map queries ...", file=sys.stderr)
    result["map"] = bench_map(args, rng)
    m = result["map"]
    print(f"  query {m['map_query_1_thread']['poses_per_s']:.3g} poses/s (1 thread), "
          f"{m['map_query_all_cores']['poses_per_s']:.3g} (all cores); pose_reachable "
          f"{m['map_pose_reachable_1_thread']['poses_per_s']:.3g}", file=sys.stderr)

    print("IK ...", file=sys.stderr)
    with tempfile.TemporaryDirectory() as folder:
        robots = {"ur5": (sqgrasp.Robot.load("ur5"), args.ik_batch, args.ik_single),
                  "panda": (sqgrasp.Robot.load("panda"), args.ik_batch // 10,
                            args.ik_single // 10),
                  "ur5_kdl": (kdl_ur5(folder), max(args.ik_batch // 100, 64),
                              max(args.ik_single // 100, 64))}
        result["ik"] = {label: bench_ik(robot, label, args, rng, batch, single)
                        for label, (robot, batch, single) in robots.items()}
    ur = result["ik"]["ur5"]
    best_ur = max(ur["ik_batch_list_1_thread"]["calls_per_s"],
                  ur["ik_batch_flat_1_thread"]["calls_per_s"],
                  ur["ik_batch_list_all_cores"]["calls_per_s"])
    result["ik"]["ur5_target"] = dict(target_calls_per_s=TARGET_UR_IK_CALLS_PER_S,
                                      best_calls_per_s=best_ur,
                                      met=best_ur >= TARGET_UR_IK_CALLS_PER_S,
                                      one_by_one_met=ur["ik_one_by_one"]["calls_per_s"]
                                      >= TARGET_UR_IK_CALLS_PER_S)

    cpp_path = args.cpp_bench
    if cpp_path is None and os.environ.get("SQGRASP_BIN_DIR"):
        cpp_path = os.path.join(os.environ["SQGRASP_BIN_DIR"], "sqgrasp-bench-robot")
    if cpp_path and os.path.exists(cpp_path):
        print(f"C++ ({cpp_path}) ...", file=sys.stderr)
        cpp = run_cpp(cpp_path, args.repetitions)
        result["cpp"] = cpp
        rows = cpp.get("rows", {})
        ratios = {}
        for label in ("ur5", "panda", "ur5_kdl"):
            row = rows.get(CPP_ROWS[label])
            if not row:
                continue
            py = result["ik"][label]
            ratios[label] = {
                "cpp_row": CPP_ROWS[label], "cpp_calls_per_s": row["calls_per_s"],
                "python_batch_1_thread_over_cpp":
                    py["ik_batch_list_1_thread"]["calls_per_s"] / row["calls_per_s"],
                "python_batch_flat_1_thread_over_cpp":
                    py["ik_batch_flat_1_thread"]["calls_per_s"] / row["calls_per_s"],
                "python_one_by_one_over_cpp":
                    py["ik_one_by_one"]["calls_per_s"] / row["calls_per_s"],
                "cpu_time_python_batch_flat_over_cpp":
                    py["ik_batch_flat_1_thread"]["calls_per_cpu_s"] / row["calls_per_cpu_s"],
                "cpu_time_python_one_by_one_over_cpp":
                    py["ik_one_by_one"]["calls_per_cpu_s"] / row["calls_per_cpu_s"]}
        row = rows.get(CPP_ROWS["reachability"])
        if row:
            ratios["map_query"] = {
                "cpp_row": CPP_ROWS["reachability"], "cpp_calls_per_s": row["calls_per_s"],
                "python_query_1_thread_over_cpp":
                    m["map_query_1_thread"]["poses_per_s"] / row["calls_per_s"],
                "cpu_time_python_query_1_thread_over_cpp":
                    m["map_query_1_thread"]["poses_per_cpu_s"] / row["calls_per_cpu_s"]}
        result["python_over_cpp"] = ratios
    else:
        result["cpp"] = {"skipped": f"no sqgrasp-bench-robot at {cpp_path!r}"}

    result["load_average_after"] = os.getloadavg()
    with open(args.output, "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")
    print(f"wrote {args.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
