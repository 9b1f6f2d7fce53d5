#!/usr/bin/python3
"""Planner.plan from Python against the same C++ call, side by side in one run.

  PYTHONPATH=build/python /usr/bin/python3 sqgrasp/python/bench/plan_bench.py \
      SCENE.pcd [SCENE.pcd ...] [--reps 30] [--threads 1] [-o plan_bench.json]

For each scene the two calls alternate (Python Planner.plan, then one
Planner::Plan() timed inside C++ on the same cloud), so machine noise hits
both alike; the medians and their ratio are printed and written as JSON.
Also times the zero-copy path: an (N, 3) float64 array instead of the
PointCloud.
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np

import sqgrasp
from sqgrasp import _sqgrasp


def bench_scene(path, reps, threads):
    cloud = sqgrasp.read_point_cloud(path)
    points = np.ascontiguousarray(cloud.points)
    planner = sqgrasp.Planner(num_threads=threads)
    py_cloud, py_array, cpp = [], [], []
    grasps = None
    for _ in range(2):  # warm-up
        planner.plan(cloud)
    for _ in range(reps):
        start = time.perf_counter()
        result = planner.plan(cloud)
        py_cloud.append((time.perf_counter() - start) * 1e3)
        start = time.perf_counter()
        planner.plan(points, sensor_origin=cloud.sensor_origin)
        py_array.append((time.perf_counter() - start) * 1e3)
        ms, n = _sqgrasp._time_plan_cpp(planner._planner, cloud)
        cpp.append(ms)
        grasps = len(result)
        assert n == grasps
    med = statistics.median
    return {
        "scene": path,
        "points": len(cloud),
        "grasps": grasps,
        "threads": threads,
        "reps": reps,
        "python_plan_ms_median": med(py_cloud),
        "python_plan_array_ms_median": med(py_array),
        "cpp_plan_ms_median": med(cpp),
        "ratio_python_over_cpp": med(py_cloud) / med(cpp),
        "ratio_python_array_over_cpp": med(py_array) / med(cpp),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--reps", type=int, default=30)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("-o", "--output")
    args = parser.parse_args()
    rows = [bench_scene(s, args.reps, args.threads) for s in args.scenes]
    for r in rows:
        print(f"{r['scene']}: python {r['python_plan_ms_median']:.2f} ms, array "
              f"{r['python_plan_array_ms_median']:.2f} ms, C++ {r['cpp_plan_ms_median']:.2f} ms, "
              f"ratio {r['ratio_python_over_cpp']:.3f}", file=sys.stderr)
    text = json.dumps({"benchmark": "python_plan", "results": rows}, indent=2) + "\n"
    if args.output:
        with open(args.output, "w") as out:
            out.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
