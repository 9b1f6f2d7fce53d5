#!/bin/bash
# A sweep on a Slurm cluster: a job array whose task I of N runs shard I/N
# of an sqgrasp-sim run and of a reachability map, and a merge job that
# starts when every task has succeeded (afterok). docs/sim.md, "Sweeps on a
# cluster"; docs/robots.md, "Building a map in shards".
#
# Submit from a login node (not with sbatch: this file submits itself):
#
#   SHARDS=16 ROUNDS=200 OUT=$PWD/sweep SQGRASP_BIN=/opt/sqgrasp/bin \
#     SIM_ARGS="--scenario packed --objects $PWD/../shared/data/ycb" \
#     REACH_ARGS="--robot ur5e --resolution 0.05" \
#     bash examples/slurm/sweep.sbatch
#
# OUT must be on a file system every node sees. The results are
# OUT/RESULTS.json (the unsharded run's document, but for wall_time_s, the
# shards' summed, and the measured planning times) and OUT/reach.map (byte
# for byte the map of one `sqgrasp reach build`); the shards' files are in
# OUT/shards/, the logs in OUT/logs/. SHARDS may not exceed ROUNDS. Leave
# REACH_ARGS empty (REACH_ARGS=) to skip the map, SIM_ARGS empty to skip the
# simulation.
#
# The #SBATCH lines hold for both jobs; the array range and the dependency
# are given on the command line below.
#SBATCH --job-name=sqgrasp-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=08:00:00

set -euo pipefail

SHARDS=${SHARDS:-8}
ROUNDS=${ROUNDS:-100}
OUT=${OUT:-$PWD/sweep}
SQGRASP_BIN=${SQGRASP_BIN:-/usr/local/bin}  # where `cmake --install` puts the binaries
SIM_ARGS=${SIM_ARGS-"--scenario packed --objects primitives"}
REACH_ARGS=${REACH_ARGS-"--robot ur5e --resolution 0.05"}
export SHARDS ROUNDS OUT SQGRASP_BIN SIM_ARGS REACH_ARGS

if [[ -z "${SLURM_JOB_ID:-}" ]]; then
  # On the login node: submit the array, then the merge after it.
  mkdir -p "$OUT/shards" "$OUT/logs"
  array=$(sbatch --parsable --export=ALL --array="0-$((SHARDS - 1))" \
    --output="$OUT/logs/shard_%a.log" "$0")
  merge=$(sbatch --parsable --export=ALL,SWEEP_STAGE=merge --dependency="afterok:${array}" \
    --job-name=sqgrasp-merge --cpus-per-task=1 --output="$OUT/logs/merge.log" "$0")
  echo "sweep: shards in job array ${array}, merge in job ${merge}; results in $OUT"
  exit 0
fi

if [[ "${SWEEP_STAGE:-shard}" == merge ]]; then
  # Every shard succeeded: merge them. A missing or foreign shard file makes
  # the merge exit with 2 and say which.
  if [[ -n "$SIM_ARGS" ]]; then
    "$SQGRASP_BIN/sqgrasp-sim" merge -o "$OUT/RESULTS.json" --plot "$OUT/success.png" \
      "$OUT"/shards/sim_*_of_"$SHARDS".json
  fi
  if [[ -n "$REACH_ARGS" ]]; then
    "$SQGRASP_BIN/sqgrasp" reach merge -o "$OUT/reach.map" "$OUT"/shards/reach_*_of_"$SHARDS".map
  fi
  exit 0
fi

# Array task I of N (SLURM_ARRAY_TASK_COUNT is Slurm >= 18.08; SHARDS else).
I=$SLURM_ARRAY_TASK_ID
N=${SLURM_ARRAY_TASK_COUNT:-$SHARDS}
if [[ -n "$SIM_ARGS" ]]; then
  # shellcheck disable=SC2086  # SIM_ARGS is a list of words
  "$SQGRASP_BIN/sqgrasp-sim" $SIM_ARGS --rounds "$ROUNDS" --shard "$I/$N" \
    -o "$OUT/shards/sim_${I}_of_${N}.json"
fi
if [[ -n "$REACH_ARGS" ]]; then
  # shellcheck disable=SC2086
  "$SQGRASP_BIN/sqgrasp" reach build $REACH_ARGS --threads "${SLURM_CPUS_PER_TASK:-0}" \
    --shard "$I/$N" -o "$OUT/shards/reach_${I}_of_${N}.map"
fi
