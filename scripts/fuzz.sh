#!/usr/bin/env bash
# Fuzzes the PCD/PLY readers with libFuzzer (clang-14, ASan + UBSan).
#
#   scripts/fuzz.sh [SECONDS]    fuzz for SECONDS (default 60)
#
# Configures and builds build-fuzz/ (only the fuzz target, -j2), seeds the
# corpus build-fuzz/fuzz/corpus from fuzz/seeds/, runs the fuzzer with
# fuzz/cloud.dict, at most 2 s an input and 2 GB of memory, and prints
#   fuzz: N executions in S s, no finding
# or exits non-zero with the path of the input that crashed. The corpus is
# kept between runs; findings go to build-fuzz/fuzz/findings/.
set -euo pipefail

readonly SECONDS_TO_RUN="${1:-60}"
if ! [[ "${SECONDS_TO_RUN}" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz.sh: SECONDS must be a positive whole number, got '${SECONDS_TO_RUN}'." >&2
  exit 2
fi

cd "$(dirname "${BASH_SOURCE[0]}")/.."
readonly BUILD_DIR=build-fuzz
readonly FUZZER="${BUILD_DIR}/bin/cloud_reader_fuzzer"
readonly CORPUS="${BUILD_DIR}/fuzz/corpus"
readonly FINDINGS="${BUILD_DIR}/fuzz/findings"
readonly LOG="${BUILD_DIR}/fuzz/fuzz.log"

for tool in clang-14 clang++-14; do
  if ! command -v "${tool}" >/dev/null 2>&1; then
    echo "fuzz.sh: ${tool} not found; install clang-14 and libclang-rt-14-dev" \
         "(scripts/install-deps.sh)." >&2
    exit 2
  fi
done

mkdir -p "${BUILD_DIR}/fuzz"
readonly BUILD_LOG="${BUILD_DIR}/fuzz/build.log"
echo "fuzz.sh: building ${FUZZER} (log: ${BUILD_LOG})" >&2
if ! { cmake -S . -B "${BUILD_DIR}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
         -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
         -DSQGRASP_BUILD_FUZZERS=ON -DBUILD_TESTING=OFF -DSQGRASP_BUILD_BENCHMARKS=OFF &&
       cmake --build "${BUILD_DIR}" --target cloud_reader_fuzzer -j2; } >"${BUILD_LOG}" 2>&1; then
  tail -n 30 "${BUILD_LOG}" >&2
  echo "fuzz.sh: building the fuzzer failed; see ${BUILD_LOG}." >&2
  exit 1
fi

mkdir -p "${CORPUS}" "${FINDINGS}"
cp fuzz/seeds/* "${CORPUS}/"

# Leaks are findings too; a UBSan report stops the run (built with
# -fno-sanitize-recover), so it leaves a crash input like any other.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

echo "fuzz.sh: fuzzing for ${SECONDS_TO_RUN} s (log: ${LOG})" >&2
status=0
"${FUZZER}" -max_total_time="${SECONDS_TO_RUN}" -rss_limit_mb=2048 -timeout=2 \
  -dict=fuzz/cloud.dict -print_final_stats=1 -artifact_prefix="${FINDINGS}/" \
  "${CORPUS}" >"${LOG}" 2>&1 || status=$?

executions=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "${LOG}" | tail -n 1)
elapsed=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "${LOG}" | tail -n 1)
finding=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "${LOG}" | tail -n 1)

if (( status != 0 )) || [[ -n "${finding}" ]]; then
  grep -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|SUMMARY:|deadly signal|terminate called' \
    "${LOG}" | head -n 5 >&2 || true
  echo "fuzz: FINDING after ${executions:-?} executions: ${finding:-no input saved}" \
       "(exit ${status}; full log: ${LOG})" >&2
  exit 1
fi
if [[ -z "${executions}" ]]; then
  echo "fuzz: could not read libFuzzer's final stats; see ${LOG}." >&2
  exit 1
fi
echo "fuzz: ${executions} executions in ${elapsed:-${SECONDS_TO_RUN}} s, no finding"
