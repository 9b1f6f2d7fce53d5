#!/usr/bin/env bash
# Fuzzes sqgrasp's file readers with libFuzzer (clang-14, ASan + UBSan):
#   cloud_reader_fuzzer  the PCD/PLY readers (ReadPointCloud)
#   reach_map_fuzzer     the reachability map file (ReachabilityMap::Deserialize
#                        and the queries on every map it accepts)
#   robot_yaml_fuzzer    robot descriptions (RobotModel::FromYaml: the YAML, and
#                        the URDF with the bundled UR5 YAML)
#
#   scripts/fuzz.sh [SECONDS]    fuzz for SECONDS in all (default 60), split
#                                evenly between the fuzzers (at least 1 s each)
#
# Configures and builds build-fuzz/ (only the fuzz targets, -j2). Each fuzzer
# NAME_fuzzer gets its own corpus build-fuzz/fuzz/NAME_fuzzer/corpus, seeded
# from sqgrasp/fuzz/seeds/NAME/, and its dictionary sqgrasp/fuzz/NAME.dict; it runs at most 2 s
# an input and 2 GB of memory, and prints
#   fuzz: NAME_fuzzer: N executions in S s, no finding
# or the path of the input that crashed. Every fuzzer runs even after a
# finding; the script then exits non-zero. The corpora are kept between runs;
# findings go to build-fuzz/fuzz/NAME_fuzzer/findings/.
set -euo pipefail

readonly SECONDS_TO_RUN="${1:-60}"
if ! [[ "${SECONDS_TO_RUN}" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz.sh: SECONDS must be a positive whole number, got '${SECONDS_TO_RUN}'." >&2
  exit 2
fi

cd "$(dirname "${BASH_SOURCE[0]}")/.."
readonly BUILD_DIR=build-fuzz
# The fuzzer NAME_fuzzer reads sqgrasp/fuzz/seeds/NAME/ and sqgrasp/fuzz/NAME.dict.
readonly NAMES=(cloud_reader reach_map robot_yaml)

for tool in clang-14 clang++-14; do
  if ! command -v "${tool}" >/dev/null 2>&1; then
    echo "fuzz.sh: ${tool} not found; install clang-14 and libclang-rt-14-dev" \
         "(scripts/install-deps.sh)." >&2
    exit 2
  fi
done

mkdir -p "${BUILD_DIR}/fuzz"
readonly BUILD_LOG="${BUILD_DIR}/fuzz/build.log"
targets=()
for name in "${NAMES[@]}"; do targets+=("${name}_fuzzer"); done
echo "fuzz.sh: building ${targets[*]} in ${BUILD_DIR}/bin (log: ${BUILD_LOG})" >&2
if ! { cmake -S . -B "${BUILD_DIR}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
         -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
         -DSQGRASP_BUILD_FUZZERS=ON -DBUILD_TESTING=OFF -DSQGRASP_BUILD_BENCHMARKS=OFF &&
       cmake --build "${BUILD_DIR}" --target "${targets[@]}" -j2; } >"${BUILD_LOG}" 2>&1; then
  tail -n 30 "${BUILD_LOG}" >&2
  echo "fuzz.sh: building the fuzzers failed; see ${BUILD_LOG}." >&2
  exit 1
fi

# Leaks are findings too; a UBSan report stops the run (built with
# -fno-sanitize-recover), so it leaves a crash input like any other.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# Runs fuzzer NAME_fuzzer for SECONDS; prints its line; non-zero on a finding.
fuzz_one() {
  local name="$1" seconds="$2"
  local fuzzer="${name}_fuzzer"
  local dir="${BUILD_DIR}/fuzz/${fuzzer}"
  local corpus="${dir}/corpus" findings="${dir}/findings" log="${dir}/fuzz.log"
  mkdir -p "${corpus}" "${findings}"
  cp sqgrasp/fuzz/seeds/"${name}"/* "${corpus}/"
  echo "fuzz.sh: fuzzing ${fuzzer} for ${seconds} s (log: ${log})" >&2
  local status=0
  "${BUILD_DIR}/bin/${fuzzer}" -max_total_time="${seconds}" -rss_limit_mb=2048 -timeout=2 \
    -dict="sqgrasp/fuzz/${name}.dict" -print_final_stats=1 -artifact_prefix="${findings}/" \
    "${corpus}" >"${log}" 2>&1 || status=$?

  local executions elapsed finding
  executions=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "${log}" | tail -n 1)
  elapsed=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "${log}" | tail -n 1)
  finding=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "${log}" | tail -n 1)

  if (( status != 0 )) || [[ -n "${finding}" ]]; then
    grep -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|SUMMARY:|deadly signal|terminate called|check failed' \
      "${log}" | head -n 5 >&2 || true
    echo "fuzz: ${fuzzer}: FINDING after ${executions:-?} executions: ${finding:-no input saved}" \
         "(exit ${status}; full log: ${log})" >&2
    return 1
  fi
  if [[ -z "${executions}" ]]; then
    echo "fuzz: ${fuzzer}: could not read libFuzzer's final stats; see ${log}." >&2
    return 1
  fi
  echo "fuzz: ${fuzzer}: ${executions} executions in ${elapsed:-${seconds}} s, no finding"
}

# An even split; the first fuzzers get the remainder's seconds.
readonly SHARE=$(( SECONDS_TO_RUN / ${#NAMES[@]} ))
readonly REMAINDER=$(( SECONDS_TO_RUN % ${#NAMES[@]} ))
failed=0
for i in "${!NAMES[@]}"; do
  seconds=$(( SHARE + (i < REMAINDER ? 1 : 0) ))
  (( seconds >= 1 )) || seconds=1
  fuzz_one "${NAMES[$i]}" "${seconds}" || failed=1
done
exit "${failed}"
