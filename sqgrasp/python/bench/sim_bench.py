#!/usr/bin/python3
"""sqgrasp.sim.ClutterRemoval.run() against sqgrasp-sim: wall and CPU time, same results.

Runs the same benchmark (default: 100 packed rounds, the YCB set, the built-in
sqgrasp planner, seed 1) through the CLI and through the Python module, either
at the same time (--together: both see the same machine load) or one after the
other, then prints both times, their ratio, and whether the two RESULTS.json
agree in everything but the timing fields.

    PYTHONPATH=build/python /usr/bin/python3 sqgrasp/python/bench/sim_bench.py \\
        --bin-dir build/bin --objects ../shared/data/ycb --rounds 100 --together
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time


def without_timing(doc):
    doc = json.loads(json.dumps(doc))
    for key in ("wall_time_s", "planning_ms"):
        doc.pop(key, None)
    for round_doc in doc["rounds"]:
        for attempt in round_doc["attempts"]:
            attempt.pop("planning_ms", None)
    return doc


def cpu_s(usage):
    return usage.ru_utime + usage.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin-dir", required=True, help="where sqgrasp-sim is")
    parser.add_argument("--objects", default="../shared/data/ycb")
    parser.add_argument("--scenario", default="packed")
    parser.add_argument("--planner", default="sqgrasp")
    parser.add_argument("--rounds", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--together", action="store_true", help="run both at the same time")
    parser.add_argument("--out-dir", default=None, help="keep both RESULTS.json there")
    args = parser.parse_args()

    import sqgrasp.sim as sim

    out_dir = args.out_dir or tempfile.mkdtemp(prefix="sqgrasp-bench-")
    os.makedirs(out_dir, exist_ok=True)
    cli_json = os.path.join(out_dir, "cli.json")
    py_json = os.path.join(out_dir, "python.json")
    command = [
        os.path.join(args.bin_dir, "sqgrasp-sim"), "--scenario", args.scenario, "--rounds",
        str(args.rounds), "--objects", args.objects, "--planner", args.planner, "--seed",
        str(args.seed), "-o", cli_json,
    ]

    def start_cli():
        return time.perf_counter(), subprocess.Popen(command, stderr=subprocess.DEVNULL)

    def finish_cli(started):
        start, process = started
        _, status, usage = os.wait4(process.pid, 0)
        process.returncode = os.waitstatus_to_exitcode(status)
        if process.returncode != 0:
            sys.exit(f"sqgrasp-sim failed with {process.returncode}")
        return time.perf_counter() - start, cpu_s(usage)

    def run_python():
        start = time.perf_counter()
        before = cpu_s(resource.getrusage(resource.RUSAGE_SELF))
        env = sim.ClutterRemoval(scenario=args.scenario, objects=args.objects, seed=args.seed)
        doc = env.run(args.planner, rounds=args.rounds)
        env.write_results(py_json)
        after = cpu_s(resource.getrusage(resource.RUSAGE_SELF))
        return doc, time.perf_counter() - start, after - before

    if args.together:
        cli = start_cli()
        doc, py_wall, py_cpu = run_python()
        cli_wall, cli_cpu = finish_cli(cli)
    else:
        cli_wall, cli_cpu = finish_cli(start_cli())
        doc, py_wall, py_cpu = run_python()
    with open(cli_json, encoding="utf-8") as f:
        cli_doc = json.load(f)

    same = without_timing(doc) == without_timing(cli_doc)
    print(f"{args.rounds} {args.scenario} rounds, {args.planner} planner, seed {args.seed}, "
          f"{'together' if args.together else 'one after the other'}")
    print(f"  sqgrasp-sim   : wall_time_s {cli_doc['wall_time_s']:.1f} s, process {cli_wall:.1f} s "
          f"wall, {cli_cpu:.1f} s CPU")
    print(f"  sqgrasp.sim   : wall_time_s {doc['wall_time_s']:.1f} s, call {py_wall:.1f} s "
          f"wall, {py_cpu:.1f} s CPU")
    print(f"  ratio Python / CLI: wall_time_s {doc['wall_time_s'] / cli_doc['wall_time_s']:.3f}, "
          f"end to end {py_wall / cli_wall:.3f}, CPU {py_cpu / cli_cpu:.3f}")
    print(f"  GSR {doc['gsr']:.3f} DR {doc['dr']:.3f} ({doc['totals']['attempts']} attempts); "
          f"RESULTS equal but timing: {same}")
    print(f"  documents in {out_dir}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
