#!/usr/bin/env bash
# hjzones compute under mpirun: the lane change and emergency stop demos (a shortened horizon,
# their grids as shipped; the turn's zone is compared on 2 and 4 ranks in mpi_zones_test.cpp) on
# 3 ranks write the zone and baseline of one process bit for bit, and so does the emergency stop
# with a short first axis on 4 ranks (2 x 2 blocks); SIGTERM to the job leaves one checkpoint per
# rank, from which the same number of ranks resumes to the same file (on 2 and on 2 x 2 ranks);
# verify, falsify, tightness and calibrate on 3 ranks write the files of one process; a resume on another
# number of ranks, a command that runs as one process, and more ranks than the first two axes
# hold are refused with a message.
set -euo pipefail
cli="$1"
mpiexec="$2"
scenarios="$3"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Open MPI refuses to run as root unless told (CI containers); ranks may outnumber the cores.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none
run() { "$mpiexec" --oversubscribe -np "$@"; }

for demo in lane_change_demo emergency_stop_demo; do
  sed 's/^horizon = .*/horizon = 0.15/' "$scenarios/$demo.toml" >"$dir/$demo.toml"
  "$cli" compute "$dir/$demo.toml" --baseline --threads 1 --quiet --out "$dir/one.h5" >/dev/null 2>&1
  run 3 "$cli" compute "$dir/$demo.toml" --baseline --threads 1 --quiet --out "$dir/three.h5" \
    >"$dir/log" 2>&1 || { cat "$dir/log"; exit 1; }
  grep -q "per rank of 3 (" "$dir/log"
  h5diff "$dir/one.h5" "$dir/three.h5" /value /value
  h5diff "$dir/one.h5" "$dir/three.h5" /baseline /baseline
  echo "$demo: 3 ranks = 1 process"
done
# y_E of 3 nodes on 4 ranks: y_C is cut too, into 2 x 2 blocks.
sed 's/^horizon = .*/horizon = 0.15/; /^\[grid.y_E\]/,/^points/ s/^points = .*/points = 3/' \
  "$scenarios/emergency_stop_demo.toml" >"$dir/short.toml"
"$cli" compute "$dir/short.toml" --baseline --threads 1 --quiet --out "$dir/one.h5" >/dev/null 2>&1
run 4 "$cli" compute "$dir/short.toml" --baseline --threads 1 --quiet --out "$dir/four.h5" \
  >"$dir/log" 2>&1 || { cat "$dir/log"; exit 1; }
grep -q "per rank of 4 (2 x 2 ranges of y_E x y_C)" "$dir/log" || { cat "$dir/log"; exit 1; }
h5diff "$dir/one.h5" "$dir/four.h5" /value /value
h5diff "$dir/one.h5" "$dir/four.h5" /baseline /baseline
echo "emergency stop with 3 y_E nodes: 2 x 2 ranks = 1 process"

# The instruments on 3 ranks (each simulates every third trial or searched state): the files of
# one process, byte for byte; a calibration's margin and its file the one process's. The zone:
# the emergency stop demo on a 1.5 s horizon without its margins, which misses some collisions.
sed 's/^horizon = .*/horizon = 1.5/; s/^value_margin = .*/value_margin = 0.0/' \
  "$scenarios/emergency_stop_demo.toml" >"$dir/raw.toml"
"$cli" compute "$dir/raw.toml" --threads 1 --quiet --out "$dir/raw.h5" >/dev/null 2>&1
zone="$dir/raw.h5"
"$cli" verify "$zone" --trials 300 --threads 1 --quiet --csv "$dir/v1.csv" >"$dir/log"
grep -q "FN .* ([1-9][0-9]* false negatives" "$dir/log" || { cat "$dir/log"; exit 1; }
run 3 "$cli" verify "$zone" --trials 300 --threads 1 --quiet --csv "$dir/v3.csv" >"$dir/log" 2>&1 ||
  { cat "$dir/log"; exit 1; }
cmp "$dir/v1.csv" "$dir/v3.csv"
falsify=(--states 9 --evaluations 200 --threads 1 --quiet)
"$cli" falsify "$zone" "${falsify[@]}" --csv "$dir/f1.csv" --counterexamples "$dir/c1.csv" \
  --paths "$dir/p1.csv" >/dev/null
test "$(wc -l <"$dir/c1.csv")" -gt 1  # counterexamples to gather
run 3 "$cli" falsify "$zone" "${falsify[@]}" --csv "$dir/f3.csv" --counterexamples "$dir/c3.csv" \
  --paths "$dir/p3.csv" >"$dir/log" 2>&1 || { cat "$dir/log"; exit 1; }
for f in f c p; do cmp "$dir/${f}1.csv" "$dir/${f}3.csv"; done
"$cli" tightness "$zone" "${falsify[@]}" --csv "$dir/t1.csv" >/dev/null
run 3 "$cli" tightness "$zone" "${falsify[@]}" --csv "$dir/t3.csv" >"$dir/log" 2>&1 ||
  { cat "$dir/log"; exit 1; }
cmp "$dir/t1.csv" "$dir/t3.csv"
calibrate=(--trials 120 --states 6 --confirm-states 6 --threads 1 --quiet)
"$cli" calibrate "$zone" "${calibrate[@]}" --out "$dir/cal1.h5" >"$dir/cal1.log" 2>&1 || true
run 3 "$cli" calibrate "$zone" "${calibrate[@]}" --out "$dir/cal3.h5" >"$dir/cal3.log" 2>&1 || true
grep "calibrated margin" "$dir/cal1.log" >"$dir/m1" || { cat "$dir/cal1.log"; exit 1; }
grep -q "round 2" "$dir/cal1.log" || { cat "$dir/cal1.log"; exit 1; }  # a margin was needed
grep "calibrated margin" "$dir/cal3.log" >"$dir/m3" || { cat "$dir/cal3.log"; exit 1; }
cmp "$dir/m1" "$dir/m3"
h5diff "$dir/cal1.h5" "$dir/cal3.h5" /value /value
echo "verify, falsify, tightness, calibrate: 3 ranks = 1 process"
# Interrupted on 3 ranks, the finished trials of all of them in the file; resumed on 2: the file
# of one process.
"$cli" verify "$zone" --trials 6000 --threads 1 --quiet --csv "$dir/vfull.csv" >/dev/null
"$mpiexec" --oversubscribe -np 3 "$cli" verify "$zone" --trials 6000 --threads 1 --quiet \
  --csv "$dir/vpart.csv" >"$dir/int" 2>&1 &
pid=$!
sleep 2
kill -TERM "$pid"
wait "$pid" || true
if grep -q "continue with --resume" "$dir/int"; then
  run 2 "$cli" verify "$zone" --trials 6000 --threads 1 --quiet --csv "$dir/vpart.csv" --resume \
    >"$dir/res" 2>&1 || { cat "$dir/res"; exit 1; }
  # On a loaded machine no trial may have finished before the signal: the resume then starts
  # from none, and the file must still be the one process's.
  grep -q "resuming: [1-9]" "$dir/res" || echo "note: no trial had finished before SIGTERM"
  cmp "$dir/vfull.csv" "$dir/vpart.csv"
  echo "verify: interrupted on 3 ranks, resumed on 2 = 1 process"
else
  echo "note: the verification finished before SIGTERM; resume not exercised"; cat "$dir/int"
fi

# SIGTERM (a scheduler's pre-kill) to the job: every rank stops after the same step and leaves
# its checkpoint; the same 2 ranks resume to the uninterrupted file.
wait_for_start() {  # up to 2 minutes: the set-up is slow on a loaded machine
  for _ in $(seq 1200); do grep -q "plan:" "$1" 2>/dev/null && return 0; sleep 0.1; done
  echo "the solve did not start"; cat "$1"; exit 1
}
# interrupted_compute K SECONDS OUT ARGS...: `compute ARGS --out OUT` on K ranks, SIGTERM SECONDS
# after its plan line; succeeds when the job stopped with every rank's checkpoint and no OUT,
# fails (with a note) when it finished first.
interrupted_compute() {
  local ranks=$1 after=$2 out=$3 rc=0
  shift 3
  # mpiexec itself in the background (not the function run: $! would be a subshell's).
  "$mpiexec" --oversubscribe -np "$ranks" "$cli" compute "$@" --checkpoint-every 0 --out "$out" \
    >"$dir/int" 2>&1 &
  local pid=$!
  wait_for_start "$dir/int"
  sleep "$after"
  kill -TERM "$pid"
  wait "$pid" || rc=$?
  if [ "$rc" -eq 0 ] || [ -e "$out" ]; then
    echo "note: the job on $ranks ranks finished before SIGTERM (rc $rc); resume not exercised"
    cat "$dir/int"
    return 1
  fi
  for ((r = 0; r < ranks; r++)); do
    test -s "$out.checkpoint.rank${r}of$ranks" || { cat "$dir/int"; exit 1; }
  done
}
sed 's/^horizon = .*/horizon = 4.0/' "$scenarios/lane_change_demo.toml" >"$dir/long.toml"
"$cli" compute "$dir/long.toml" --threads 1 --quiet --out "$dir/long_one.h5" >/dev/null 2>&1
if interrupted_compute 2 1 "$dir/long.h5" "$dir/long.toml" --threads 1 --quiet; then
  # another number of ranks finds no checkpoint of its own
  if run 3 "$cli" compute "$dir/long.toml" --threads 1 --quiet --resume --out "$dir/long.h5" \
    >"$dir/err" 2>&1; then
    echo "expected a resume on 3 ranks of a 2-rank checkpoint to be refused"; exit 1
  fi
  grep -q "long.h5.checkpoint.rank0of3" "$dir/err"
  run 2 "$cli" compute "$dir/long.toml" --threads 1 --quiet --resume --out "$dir/long.h5" \
    >"$dir/res" 2>&1 || { cat "$dir/res"; exit 1; }
  grep -q "resuming from" "$dir/res"
  test ! -e "$dir/long.h5.checkpoint.rank0of2"
  test ! -e "$dir/long.h5.checkpoint.rank1of2"
fi
h5diff "$dir/long_one.h5" "$dir/long.h5" /value /value
# The same on 4 ranks cutting two axes (y_E of 3 nodes: 2 x 2 blocks), the baseline too.
sed 's/^horizon = .*/horizon = 4.0/' "$dir/short.toml" >"$dir/long_short.toml"
"$cli" compute "$dir/long_short.toml" --baseline --threads 1 --quiet --out "$dir/ls_one.h5" \
  >/dev/null 2>&1
if interrupted_compute 4 2 "$dir/ls.h5" "$dir/long_short.toml" --baseline --threads 1 --quiet; then
  run 4 "$cli" compute "$dir/long_short.toml" --baseline --threads 1 --quiet --resume \
    --out "$dir/ls.h5" >"$dir/res" 2>&1 || { cat "$dir/res"; exit 1; }
  grep -q "resuming from" "$dir/res"
  echo "compute: interrupted on 2 x 2 ranks, resumed = 1 process"
fi
h5diff "$dir/ls_one.h5" "$dir/ls.h5" /value /value
h5diff "$dir/ls_one.h5" "$dir/ls.h5" /baseline /baseline

# Refusals, each on every rank at once (the job ends, none waits for another).
if run 2 "$cli" volume "$dir/one.h5" >/dev/null 2>"$dir/err"; then
  echo "expected volume on 2 ranks to be refused"; exit 1
fi
grep -q "runs as one process" "$dir/err"
sed 's/^horizon = .*/horizon = 0.3/; /^\[grid.y_C\]/,/^points/ s/^points = .*/points = 3/' \
  "$scenarios/emergency_stop_demo.toml" >"$dir/stop.toml"
if run 7 "$cli" compute "$dir/stop.toml" --quiet --out "$dir/seven.h5" >"$dir/out" 2>"$dir/err"; then
  echo "expected 7 ranks on first axes of 5 x 3 nodes to be refused"; exit 1
fi
grep -q "first two axes have 5 x 3 nodes; 7 ranks" "$dir/err" || { cat "$dir/err"; exit 1; }
test ! -e "$dir/seven.h5"
echo "cli_mpi_test: ok"
