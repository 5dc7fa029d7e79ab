#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan) in build-fuzz/ and runs each on
# a copy of its seed corpus (fuzz/corpus/TARGET) for SECONDS_PER_TARGET seconds, one target at a
# time. Prints per target the executions and whether it found a crash, leak, timeout or
# out-of-memory; exits non-zero if any target did. docs/fuzzing.md explains the targets.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET]      (default 30)
#
# HDF5 1.10 itself crashes, hangs and leaks on many damaged files. For fuzz_value_file, a failure
# whose every relevant stack starts inside HDF5 (scripts/fuzz_triage.py) is counted and kept in
# build-fuzz/fuzz-artifacts/fuzz_value_file/hdf5/, and the target goes on fuzzing for the rest of
# its time; HJZONES_FUZZ_STRICT=1 makes those failures fail the run too.
#
# A failing input is kept in build-fuzz/fuzz-artifacts/TARGET/, the runs' output in
# build-fuzz/fuzz-logs/. HJZONES_FUZZ_TARGETS="fuzz_scenario ..." runs only those targets,
# HJZONES_FUZZ_JOBS sets the build's parallelism (default 2); ASAN_OPTIONS, UBSAN_OPTIONS and
# LSAN_OPTIONS add to (and override) the defaults below.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: scripts/fuzz.sh [SECONDS_PER_TARGET]  (a positive integer, default 30)" >&2
  exit 2
fi
all_targets="fuzz_scenario fuzz_value_file fuzz_arguments"
# shellcheck disable=SC2206  # HJZONES_FUZZ_TARGETS: some of the targets, separated by spaces
targets=(${HJZONES_FUZZ_TARGETS:-$all_targets})
for target in "${targets[@]}"; do
  [[ " $all_targets " == *" $target "* ]] || { echo "fuzz: no target '$target'" >&2; exit 2; }
done
hdf5_targets=" fuzz_value_file "  # targets whose failures inside HDF5 are counted, not fatal
strict="${HJZONES_FUZZ_STRICT:-0}"
build="build-fuzz"

echo "== fuzz build (clang, libFuzzer + ASan + UBSan, -march=x86-64) in $build"
cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="-O1" -DHJZONES_FUZZ=ON -DHJZONES_WERROR=ON \
  -DHJZONES_ARCH=x86-64 -DHJZONES_BUILD_TESTS=OFF -DHJZONES_BUILD_BENCHMARKS=OFF
cmake --build "$build" --parallel "${HJZONES_FUZZ_JOBS:-2}" --target "${targets[@]}"

# Leaks are errors (fontconfig's process-lifetime caches excepted); every UBSan report aborts.
export ASAN_OPTIONS="detect_leaks=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$PWD/.ci/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"

work="$(mktemp -d "${TMPDIR:-/tmp}/hjzones-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
# fuzz_value_file's temporary input files (one per process) go there too, and go with it, also
# those of a process that crashed.
mkdir -p "$work/tmp"
logs="$build/fuzz-logs"
rm -rf "$logs"
mkdir -p "$logs"
summary=()
failed=0

# Runs "$@" (a fuzz target with its options) for the seconds left; sets rc and adds the run's
# executions (libFuzzer's final stats) to `executions`.
run_once() {
  local log=$1
  shift
  rc=0
  "$@" >"$log" 2>&1 || rc=$?
  local n
  n="$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)"
  executions=$((executions + ${n:-0}))
}

for target in "${targets[@]}"; do
  corpus="$work/$target"
  cp -r "fuzz/corpus/$target" "$corpus"  # the fuzzer adds inputs to it; the seeds stay as they are
  artifacts="$build/fuzz-artifacts/$target"
  rm -rf "$artifacts"
  mkdir -p "$artifacts"
  echo "== $target: ${seconds} s on $(find "$corpus" -type f | wc -l) seeds"
  deadline=$((SECONDS + seconds))
  executions=0
  runs=0
  in_hdf5=0
  result="ok"
  while left=$((deadline - SECONDS)) && [ "$left" -ge 1 ]; do
    runs=$((runs + 1))
    log="$logs/$target.$runs.log"
    run_once "$log" env TMPDIR="$work/tmp" "$build/fuzz/$target" -max_total_time="$left" \
      -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus"
    [ "$rc" -ne 0 ] || break
    artifact="$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)"
    verdict="$(python3 scripts/fuzz_triage.py "$log")"
    # Run the input once more, alone, when the report cannot tell: an RSS out-of-memory report
    # has no stack (mostly ASan's shadow of memory HDF5 allocates and frees; with a higher limit
    # a 1 s timeout, checked every second, shows where the time goes), and a stray access by
    # HDF5 may land in memory that hjzones freed (alone, the heap is laid out differently;
    # memory that hjzones handed to HDF5 stays the same).
    rerun=()
    if [[ "$verdict" == *"out-of-memory (used"* ]]; then
      rerun=(-timeout=1 -rss_limit_mb=4096)
    elif [[ "$verdict" == other:* && "$verdict" == *libhdf5* ]]; then
      rerun=(-timeout=3 -rss_limit_mb=2048)
    fi
    if [ "${#rerun[@]}" -gt 0 ] && [ -f "$artifact" ]; then
      TMPDIR="$work/tmp" "$build/fuzz/$target" "${rerun[@]}" "$artifact" >"$log.rerun" 2>&1 || true
      verdict="$(python3 scripts/fuzz_triage.py "$log.rerun") (run again alone)"
    fi
    if [[ "$hdf5_targets" == *" $target "* && "$strict" == 0 && "$verdict" == hdf5:* &&
      -f "$artifact" && "$runs" -lt 100 ]]; then
      in_hdf5=$((in_hdf5 + 1))
      mkdir -p "$artifacts/hdf5"
      mv "$artifact" "$artifacts/hdf5/"
      rm -f "$corpus/$(basename "$artifact" | sed 's/^[a-z-]*-//')"  # if it is a corpus input
      echo "   inside HDF5, not counted as a failure: ${verdict#hdf5: }"
      continue
    fi
    failed=1
    result="FAILED (exit $rc): ${verdict} -> ${artifact:-no input saved}"
    echo "-- $target: last lines of $log"
    tail -n 60 "$log"
    break
  done
  if [ "$result" = ok ] && [ "$in_hdf5" -gt 0 ]; then
    result="ok ($in_hdf5 failures inside HDF5: $artifacts/hdf5/)"
  fi
  summary+=("$(printf '%-16s %5s s %12s executions  %s' "$target" "$seconds" "$executions" \
    "$result")")
done

echo "== fuzz summary"
printf '%s\n' "${summary[@]}"
if [ "$failed" -ne 0 ]; then
  echo "fuzz: a target failed; reproduce with $build/fuzz/TARGET FILE (docs/fuzzing.md)" >&2
  exit 1
fi
echo "fuzz: no crash, leak, timeout or out-of-memory (outside HDF5)"
