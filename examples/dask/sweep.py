#!/usr/bin/env python3
"""A sweep on a Dask cluster: the shards of an sqgrasp-sim run and of a
reachability map as Dask tasks, then their merges.

Each task runs one shard through the command-line tools (`sqgrasp-sim
--shard I/N`, `sqgrasp reach build --shard I/N`) in a subprocess, so the
workers need the binaries, not the Python module. When every shard is done,
`sqgrasp-sim merge` and `sqgrasp reach merge` write the results of the whole
sweep: RESULTS.json, the same as one `sqgrasp-sim` run but for wall_time_s
(the shards' summed) and the planning times (measured, so they differ from
run to run), and a map byte for byte the one of a single `reach build`
(docs/sim.md, "Sweeps on a cluster").

This script starts a LocalCluster (Debian: python3-distributed) of worker
processes on this machine; for a real cluster pass --scheduler ADDRESS of a
running `dask scheduler` whose workers see the same --out directory and
--bin-dir.

    python3 examples/dask/sweep.py --bin-dir build/bin --out sweep \\
        --rounds 100 --shards 8 --workers 2 \\
        --sim-args "--scenario packed --objects ../shared/data/ycb" \\
        --reach-shards 8 --reach-args "--robot ur5e --resolution 0.05"

Writes OUT/RESULTS.json and OUT/reach.map, and the shards' files and logs in
OUT/shards/. Exits with 2 for bad arguments, 1 when a shard or a merge fails
(its stderr is printed).
"""

import argparse
import pathlib
import shlex
import subprocess
import sys


class ShardFailed(RuntimeError):
    """A command of the sweep exited with an error; the message has its stderr."""


def run_command(command, cwd, log_path=None):
    """Runs `command` (a list of words) in `cwd`; returns its stderr.

    Raises ShardFailed with the command and the last lines of its stderr when
    it exits with anything but 0. The stderr is also written to `log_path`
    when given.
    """
    done = subprocess.run(command, cwd=cwd, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True, check=False)
    if log_path is not None:
        pathlib.Path(log_path).write_text(done.stderr)
    if done.returncode != 0:
        tail = "\n".join(done.stderr.strip().splitlines()[-5:])
        raise ShardFailed(f"{shlex.join(command)} exited with {done.returncode}: {tail}")
    return done.stderr


def sim_shard(bin_dir, out_dir, cwd, index, count, rounds, sim_args):
    """One Dask task: shard `index` of `count` of the sqgrasp-sim run.

    Returns the path of the shard's RESULTS.json.
    """
    output = pathlib.Path(out_dir) / "shards" / f"sim_{index}_of_{count}.json"
    command = [str(pathlib.Path(bin_dir) / "sqgrasp-sim"), *sim_args,
               "--rounds", str(rounds), "--shard", f"{index}/{count}", "-o", str(output)]
    run_command(command, cwd, output.with_suffix(".log"))
    return str(output)


def reach_shard(bin_dir, out_dir, cwd, index, count, reach_args):
    """One Dask task: shard `index` of `count` of the reachability map.

    Returns the path of the shard file.
    """
    output = pathlib.Path(out_dir) / "shards" / f"reach_{index}_of_{count}.map"
    command = [str(pathlib.Path(bin_dir) / "sqgrasp"), "reach", "build", *reach_args,
               "--shard", f"{index}/{count}", "-o", str(output)]
    run_command(command, cwd, output.with_suffix(".log"))
    return str(output)


def parse_args(argv):
    """The command line of the sweep."""
    parser = argparse.ArgumentParser(
        description="Run the shards of an sqgrasp-sim sweep and of a reachability map as "
                    "Dask tasks, then merge them.")
    parser.add_argument("--bin-dir", required=True,
                        help="directory with the sqgrasp and sqgrasp-sim binaries")
    parser.add_argument("--out", required=True, help="output directory (created)")
    parser.add_argument("--rounds", type=int, default=100, help="rounds of the simulated run")
    parser.add_argument("--shards", type=int, default=2,
                        help="shards of the simulated run (0: no simulation)")
    parser.add_argument("--sim-args", default="--objects primitives",
                        help="further sqgrasp-sim options, one string (e.g. '--scenario pile')")
    parser.add_argument("--reach-shards", type=int, default=2,
                        help="shards of the reachability map (0: no map)")
    parser.add_argument("--reach-args", default="--robot ur5e --resolution 0.1 --threads 1",
                        help="further `sqgrasp reach build` options, one string")
    parser.add_argument("--workers", type=int, default=2,
                        help="worker processes of the LocalCluster (one thread each)")
    parser.add_argument("--scheduler", default=None,
                        help="address of a running Dask scheduler instead of a LocalCluster")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds {args.rounds}: pass at least 1")
    if args.shards < 0 or args.shards > args.rounds:
        parser.error(f"--shards {args.shards}: pass 0 to {args.rounds} (at most one per round)")
    if args.reach_shards < 0:
        parser.error(f"--reach-shards {args.reach_shards}: pass 0 or more")
    if args.shards == 0 and args.reach_shards == 0:
        parser.error("--shards and --reach-shards are both 0: nothing to do")
    if args.workers < 1:
        parser.error(f"--workers {args.workers}: pass at least 1")
    for name in ("sqgrasp", "sqgrasp-sim"):
        if not (pathlib.Path(args.bin_dir) / name).is_file():
            parser.error(f"--bin-dir {args.bin_dir} has no {name}; pass the build's bin directory")
    return args


def sweep(args):
    """Runs the shards on the cluster and merges them; returns the outputs' paths."""
    # Imported here so that --help works without Dask.
    from dask.distributed import Client, LocalCluster

    out_dir = pathlib.Path(args.out).resolve()
    (out_dir / "shards").mkdir(parents=True, exist_ok=True)
    bin_dir = str(pathlib.Path(args.bin_dir).resolve())
    cwd = str(pathlib.Path.cwd())  # relative paths in the options (e.g. --objects) mean here
    sim_args = shlex.split(args.sim_args)
    reach_args = shlex.split(args.reach_args)
    cluster = None
    if args.scheduler is None:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
    client = Client(args.scheduler if cluster is None else cluster)
    try:
        # Every shard a task; pure=False: run each even if its arguments repeat.
        sim_tasks = [client.submit(sim_shard, bin_dir, str(out_dir), cwd, i, args.shards,
                                   args.rounds, sim_args, pure=False)
                     for i in range(args.shards)]
        reach_tasks = [client.submit(reach_shard, bin_dir, str(out_dir), cwd, i,
                                     args.reach_shards, reach_args, pure=False)
                       for i in range(args.reach_shards)]
        sim_parts = client.gather(sim_tasks)
        reach_parts = client.gather(reach_tasks)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    outputs = {}
    if sim_parts:
        outputs["results"] = str(out_dir / "RESULTS.json")
        print(run_command([str(pathlib.Path(bin_dir) / "sqgrasp-sim"), "merge",
                           "-o", outputs["results"], *sim_parts], cwd).strip(), file=sys.stderr)
    if reach_parts:
        outputs["map"] = str(out_dir / "reach.map")
        print(run_command([str(pathlib.Path(bin_dir) / "sqgrasp"), "reach", "merge",
                           "-o", outputs["map"], *reach_parts], cwd).strip(), file=sys.stderr)
    return outputs


def main(argv=None):
    """Entry point: parse, sweep, report."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        outputs = sweep(args)
    except Exception as error:  # pylint: disable=broad-except
        # A ShardFailed comes back through Dask's serialisation, possibly as
        # another class of the same name: report whatever failed.
        print(f"sweep.py: {type(error).__name__}: {error}", file=sys.stderr)
        return 1
    for name, path in outputs.items():
        print(f"sweep.py: {name}: {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
