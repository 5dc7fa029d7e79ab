#!/usr/bin/env bash
# End-to-end: the command line solves an example, writes a value file, and rejects bad input
# with a message naming the argument.
set -euo pipefail
cli="$1"
sanitized="${2:-0}"  # 1 in the sanitizer build: skip the slower end-to-end resume check
dir=$(mktemp -d)
# The compute command prints its first line after installing its Ctrl-C handler.
wait_for_start() {
  for _ in $(seq 200); do grep -q "zone, grid" "$1" 2>/dev/null && return 0; sleep 0.1; done
  echo "the solve did not start"; exit 1
}
trap 'rm -rf "$dir"' EXIT
"$cli" solve single_integrator --points 41,41 --horizon 0.5 --quiet --out "$dir/si.h5" | tee "$dir/log"
grep -q "reached horizon" "$dir/log"
test -s "$dir/si.h5"
test ! -e "$dir/si.h5.tmp"
"$cli" plot "$dir/si.h5" --axes x,y --out "$dir/si.png"
test -s "$dir/si.png"
if "$cli" plot "$dir/si.h5" --axes x,z --out "$dir/bad.png" 2>"$dir/err"; then
  echo "expected failure for an unknown axis"; exit 1
fi
grep -q "no axis named 'z'" "$dir/err"
if "$cli" solve dubins3d --points 10,10 --out "$dir/x.h5" 2>"$dir/err"; then
  echo "expected failure for a wrong number of --points"; exit 1
fi
grep -q -- "--points" "$dir/err"
if "$cli" solve air3d --scheme eno9 --out "$dir/x.h5" 2>"$dir/err"; then
  echo "expected failure for an unknown scheme"; exit 1
fi
grep -q "eno9" "$dir/err"
test ! -e "$dir/x.h5"
# A tiny turn zone end to end: compute (fused, sweep), volume, plot; a bad key names file and line.
cp "$(dirname "$0")/data/tiny_turn.toml" "$dir/tiny.toml"
"$cli" compute "$dir/tiny.toml" --baseline --quiet --out "$dir/tiny.h5" >"$dir/log" 2>&1
grep -q "wrote" "$dir/log"
"$cli" compute "$dir/tiny.toml" --method sweep --collision-times 3 --quiet --out "$dir/tiny_sweep.h5" \
  >"$dir/log" 2>&1
grep -q "zone: 3 solve(s)" "$dir/log" || { echo "the sweep did not run its 3 solves"; exit 1; }
"$cli" volume "$dir/tiny.h5" "$dir/tiny_sweep.h5" | tee "$dir/vol"
grep -q "tiny.h5 .*%.*%.*%" "$dir/vol"
"$cli" plot "$dir/tiny.h5" --axes x_R,y_R --at psi_E=0,psi_C=0,v_E=5,v_C=5 --out "$dir/tiny.svg"
test -s "$dir/tiny.svg"
# verify and falsify end to end: the table, a CSV row per trial or state, pictures. The tiny
# zone's 1 s are too short for the turn: verify and calibrate take a coarser grid and 4 s.
sed 's/^horizon = 1.0$/horizon = 4.0/; s/points = 9/points = 5/; s/points = 6/points = 4/' \
  "$dir/tiny.toml" >"$dir/done.toml"
"$cli" compute "$dir/done.toml" --baseline --quiet --out "$dir/done.h5" >/dev/null 2>&1
"$cli" verify "$dir/done.h5" --trials 24 --headings 2 --ego-speeds 2 --contender-speeds 1 \
  --quiet --csv "$dir/trials.csv" --plot "$dir/vplots" >"$dir/ver"
grep -q "TP .* TN .* FP .* FN" "$dir/ver"
test "$(wc -l <"$dir/trials.csv")" -eq 25
head -1 "$dir/trials.csv" | grep -q "^trial,x_R,y_R,psi_E,psi_C,v_E,v_C,zone_value,"
test -s "$dir/vplots/slice_1.png" && test -s "$dir/vplots/slice_1.svg"
"$cli" falsify "$dir/tiny.h5" --dataset baseline --states 6 --evaluations 200 --quiet \
  --csv "$dir/states.csv" --counterexamples "$dir/ce.csv" --paths "$dir/paths.csv" \
  --plot "$dir/fplots" >"$dir/fal"
grep -q "6 states searched" "$dir/fal"
test "$(wc -l <"$dir/states.csv")" -eq 7
head -1 "$dir/ce.csv" | grep -q "^state,x_R,y_R,psi_E,psi_C,v_E,v_C,zone_value,value,"
"$cli" tightness "$dir/tiny.h5" --dataset baseline --states 5 --evaluations 200 --quiet \
  --csv "$dir/inside.csv" >"$dir/tight"
grep -q "5 states drawn from the baseline" "$dir/tight"
grep -q "a collision found along a path inside the grid's box from [0-9]* of 5 (" "$dir/tight"
test "$(wc -l <"$dir/inside.csv")" -eq 6
head -1 "$dir/inside.csv" | grep -q "^state,x_R,y_R,psi_E,psi_C,v_E,v_C,zone_value,raw_value,witnessed,"
# query: values and verdicts at the states of a CSV, the columns found by name.
printf 'v_C,v_E,psi_C,psi_E,y_R,x_R\n3,4,0.5,0.2,1,2\n3,4,0.5,0.2,1,900\n' >"$dir/states.csv"
"$cli" query "$dir/tiny.h5" "$dir/states.csv" --dataset both >"$dir/answers.csv"
head -1 "$dir/answers.csv" | grep -q "^x_R,y_R,psi_E,psi_C,v_E,v_C,value,verdict,baseline_value,"
grep -q "^2,1,0.2,0.5,4,3,[-0-9.e]*,\(inside\|outside\)," "$dir/answers.csv"
grep -q "^900,1,0.2,0.5,4,3,,off_grid,,off_grid$" "$dir/answers.csv"
# export: a compact zone, rounded towards the inside, that the other commands read.
"$cli" export "$dir/tiny.h5" --bits 8 --out "$dir/tiny8.h5" >"$dir/export.log"
grep -q "value: .* 0 lost, 0 values raised" "$dir/export.log"
grep -q "baseline: .* 0 lost, 0 values raised" "$dir/export.log"
"$cli" query "$dir/tiny8.h5" "$dir/states.csv" | grep -q ",off_grid$"
"$cli" volume "$dir/tiny8.h5" | grep -q "tiny8.h5 .*%"
if "$cli" export "$dir/tiny.h5" --bits 12 --out "$dir/x.h5" 2>"$dir/err"; then
  echo "expected failure for 12 bits"; exit 1
fi
grep -q "bits = 12 must be 8 or 16" "$dir/err"
# scene: every object at every step of a CommonRoad scenario, a table and a picture.
road="$(dirname "$0")/data/two_lane_road.xml"
"$cli" scene "$dir/tiny.h5" "$road" --out "$dir/scene.csv" --draw 2 --draw-dir "$dir/pics" \
  >"$dir/scene.log"
grep -q "3 objects x 4 steps = 10 rows" "$dir/scene.log"
test "$(wc -l <"$dir/scene.csv")" -eq 11
head -1 "$dir/scene.csv" | grep -q ",x_R,y_R,psi_E,psi_C,v_E,v_C,value,baseline_value,class,off_grid_axis$"
test -s "$dir/pics/two_lane_road_step2.png"
if "$cli" scene "$dir/tiny.h5" "$road" --draw 9 >/dev/null 2>"$dir/err"; then
  echo "expected failure for a step the ego is not on record at"; exit 1
fi
grep -q -- "--draw: step 9" "$dir/err"
"$cli" scene "$dir/tiny.h5" "$road" --draw 2 --view 20 --format svg --draw-dir "$dir/pics" \
  --out - >/dev/null
test -s "$dir/pics/two_lane_road_step2.svg"
if "$cli" scene "$dir/tiny.h5" "$road" --view -1 >/dev/null 2>"$dir/err"; then
  echo "expected failure for a negative view"; exit 1
fi
grep -q -- "--view = -1 must be 0 (the zone's box) or a half-width" "$dir/err"
if "$cli" scene "$dir/tiny.h5" "$dir/states.csv" 2>"$dir/err"; then
  echo "expected failure for a file that is not CommonRoad XML"; exit 1
fi
grep -q "states.csv: cannot read as XML" "$dir/err"
# frames and filter: simulated detections of the scene's objects, recall and precision.
"$cli" frames --from "$road" --out "$dir/frames.jsonl" --miss-rate 0 --range 1e4 --false-alarms 0 \
  --detector-noise 0 | grep -q "4 frames, 10 ground-truth objects, 10 detections"
"$cli" filter "$dir/tiny.h5" "$dir/frames.jsonl" >"$dir/filter.log"
grep -q "^all  *10  *10  *0  *100.0 %  *100.0 %$" "$dir/filter.log"
grep -q "^in the baseline zone " "$dir/filter.log"
if "$cli" frames --from "$road" --out "$dir/x.jsonl" --miss-rate 2 2>"$dir/err"; then
  echo "expected failure for a miss rate above 1"; exit 1
fi
grep -q "miss_rate = 2 must be in \[0, 1\]" "$dir/err"
test ! -e "$dir/x.jsonl"
printf '{"format": "hjzones-frames", "version": 1, "source": "", "detector": ""}\n{"step": 0}\n' \
  >"$dir/bad.jsonl"
if "$cli" filter "$dir/tiny.h5" "$dir/bad.jsonl" 2>"$dir/err"; then
  echo "expected failure for a frame without its fields"; exit 1
fi
grep -q "bad.jsonl:2: time: is missing" "$dir/err"
# calibrate: rounds, the verdict, a file holding the margin that volume and verify read (not
# under the sanitizers: 50 s there, and tests/verification_test.cpp runs the same calibration
# code under them).
if [ "$sanitized" != 1 ]; then
  "$cli" calibrate "$dir/done.h5" --out "$dir/tiny_cal.h5" --trials 24 --states 6 --confirm-states 6 \
    --quiet >"$dir/cal" || test $? -eq 1  # 1: not confirmed on the disjoint set (a verdict, not a failure)
  grep -q "round 1: margin 0.00 m" "$dir/cal"
  if grep -q "calibrated margin" "$dir/cal"; then
    test ! -e "$dir/tiny_cal.h5.rounds.csv"  # the finished rounds are dropped once written
    "$cli" volume "$dir/tiny_cal.h5" | grep -q "tiny_cal.h5 .*%"
    "$cli" verify "$dir/tiny_cal.h5" --trials 24 --headings 2 --ego-speeds 2 --contender-speeds 1 \
      --quiet | grep -q "TP .* TN .* FP .* FN"
  fi
  # the baseline's own margin: its attribute, the zone's values untouched
  "$cli" calibrate "$dir/done.h5" --dataset baseline --out "$dir/tiny_calb.h5" --trials 24 \
    --states 6 --confirm-states 6 --quiet >"$dir/calb" || test $? -eq 1
  grep -q "calibrating the baseline's value margin" "$dir/calb"
  if grep -q "calibrated margin" "$dir/calb"; then
    h5diff "$dir/done.h5" "$dir/tiny_calb.h5" /value /value
    grep -q "baseline_value_margin" "$dir/calb"
  fi
fi
if "$cli" calibrate "$dir/tiny.h5" --out "$dir/x.h5" --fit-seed 3 --confirm-seed 3 2>"$dir/err"; then
  echo "expected failure for equal seeds"; exit 1
fi
grep -q "confirm_seed" "$dir/err"
# --resume with no round finished before starts at round 1 (and says so).
"$cli" calibrate "$dir/done.h5" --out "$dir/y.h5" --trials 24 --states 6 --confirm-states 6 \
  --max-rounds 1 --quiet --resume >"$dir/res" 2>&1 || true
grep -q "no round finished before" "$dir/res"
if "$cli" verify "$dir/tiny_sweep.h5" --dataset baseline --quiet 2>"$dir/err"; then
  echo "expected failure for a missing baseline"; exit 1
fi
grep -q "holds no baseline" "$dir/err"
if "$cli" falsify "$dir/tiny.h5" --dataset both --quiet 2>"$dir/err"; then
  echo "expected failure for an unknown dataset"; exit 1
fi
grep -q '"both"' "$dir/err"
# --accuracy replaces the scenario's solver; the file records what ran.
"$cli" compute "$dir/tiny.toml" --accuracy low --quiet --out "$dir/tiny_low.h5" >"$dir/log" 2>&1
grep -q "upwind1 + RK1" "$dir/log"
if "$cli" compute "$dir/tiny.toml" --accuracy best --out "$dir/x.h5" 2>"$dir/err"; then
  echo "expected failure for an unknown preset"; exit 1
fi
grep -q "best" "$dir/err"
# bench: one table row per grid, scheme and thread count, and the scaling plot.
"$cli" bench "$dir/tiny.toml" --fractions 0.5,1 --threads 1,2 --accuracy low --steps 3 \
  --plot "$dir/scaling.png" >"$dir/bench"
test "$(grep -c '^| 9x.* upwind1 + RK1 |' "$dir/bench")" -eq 4
test -s "$dir/scaling.png"
# bench --dissipation: a row per flux, then their ratio of time per step (a positive number).
"$cli" bench "$dir/tiny.toml" --fractions 1 --threads 1 --accuracy low --steps 3 \
  --dissipation godunov,global >"$dir/bench_flux"
test "$(grep -c '^| 9x.* upwind1 + RK1 | \(godunov\|global\) | 1 |' "$dir/bench_flux")" -eq 2
grep -q '^| 9x.* upwind1 + RK1 | 1 | global | [0-9]*\.[0-9][0-9] |$' "$dir/bench_flux"
if "$cli" bench "$dir/tiny.toml" --steps 2 2>"$dir/err"; then
  echo "expected failure for --steps 2"; exit 1
fi
grep -q -- "--steps must be >= 3" "$dir/err"
printf '[scenario]\nmaneuver = "turn"\nhorizon = 1.0\nbogus = 3\n' >"$dir/bad.toml"
if "$cli" compute "$dir/bad.toml" --out "$dir/bad.h5" 2>"$dir/err"; then
  echo "expected failure for an unknown key"; exit 1
fi
grep -q "bad.toml:4" "$dir/err" && grep -q "scenario.bogus" "$dir/err"
test ! -e "$dir/bad.h5"

# Ctrl-C during a zone computation leaves a checkpoint; --resume finishes it with the same
# zone and baseline as an uninterrupted run (compared with h5diff, bit for bit).
if [ "$sanitized" != 1 ]; then
  sed 's/points = 9/points = 31/; s/horizon = 1.0/horizon = 3.0/' "$dir/tiny.toml" >"$dir/mid.toml"
  "$cli" compute "$dir/mid.toml" --baseline --quiet --out "$dir/mid_full.h5" >/dev/null
  "$cli" compute "$dir/mid.toml" --baseline --quiet --out "$dir/mid.h5" >"$dir/int" 2>&1 &
  pid=$!
  wait_for_start "$dir/int"
  sleep 0.3
  kill -INT "$pid"
  rc=0
  wait "$pid" || rc=$?
  if [ "$rc" -eq 130 ]; then
    test -s "$dir/mid.h5.checkpoint" && test ! -e "$dir/mid.h5"
    "$cli" compute "$dir/mid.toml" --baseline --quiet --resume --out "$dir/mid.h5" >"$dir/res"
    grep -q "resuming from" "$dir/res"
    test ! -e "$dir/mid.h5.checkpoint"
  else
    echo "note: the solve finished before SIGINT (rc $rc); resume not exercised"; cat "$dir/int"
  fi
  h5diff "$dir/mid_full.h5" "$dir/mid.h5" /value /value
  h5diff "$dir/mid_full.h5" "$dir/mid.h5" /baseline /baseline
  # a checkpoint of another scenario is refused
  "$cli" compute "$dir/mid.toml" --quiet --out "$dir/other.h5" >"$dir/other" 2>&1 &
  pid=$!
  wait_for_start "$dir/other"
  kill -INT "$pid"
  wait "$pid" || true
  if [ -e "$dir/other.h5.checkpoint" ]; then
    if "$cli" compute "$dir/tiny.toml" --quiet --resume --out "$dir/other.h5" 2>"$dir/err"; then
      echo "expected a foreign checkpoint to be refused"; exit 1
    fi
    grep -q "different 'scenario'" "$dir/err"
  fi
fi

# Ctrl-C: the solve stops at the end of a step, exits 130 and writes nothing. The signal is sent
# once the handler is in (the step line; a background job starts with SIGINT ignored, so one sent
# earlier would be lost and the solve would run its whole horizon).
"$cli" solve air3d --points 151,151,151 --horizon 50 --out "$dir/int.h5" >"$dir/int" 2>&1 &
pid=$!
for _ in $(seq 600); do grep -q "about .* steps" "$dir/int" 2>/dev/null && break; sleep 0.1; done
sleep 0.5
kill -INT "$pid"
rc=0
wait "$pid" || rc=$?
test "$rc" -eq 130 || { echo "expected exit 130 after SIGINT, got $rc"; cat "$dir/int"; exit 1; }
grep -q "interrupted" "$dir/int"
test ! -e "$dir/int.h5" && test ! -e "$dir/int.h5.tmp"
echo "cli_test: ok"
