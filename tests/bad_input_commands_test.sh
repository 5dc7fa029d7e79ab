#!/usr/bin/env bash
# Bad input to the commands that read zones, scenes and frames or check zones (query, export,
# scene, frames, filter, verify, falsify, tightness, calibrate), by the classes of
# docs/reliability.md's second table: the same rules as bad_input_test.sh (a message naming what is wrong, a non-zero
# exit that is not a crash, every existing file as it was).
set -euo pipefail
cli="$1"
sanitized="${2:-0}"  # 1 in the sanitizer build: skip the interrupt case
source "$(dirname "$0")/bad_input_lib.sh"
road="$(dirname "$0")/data/two_lane_road.xml"
axes="x_R,y_R,psi_E,psi_C,v_E,v_C"
# A turn that can complete (horizon 4 s; a coarser grid, to be quick under the sanitizers), and
# the same grid with another collision radius.
sed 's/^horizon = 1.0$/horizon = 4.0/; s/points = 9/points = 5/; s/points = 6/points = 4/' \
  "$dir/tiny.toml" >"$dir/t4.toml"
sed 's/^horizon = 4.0$/horizon = 4.0\n[collision]\nradius = 5.0/' "$dir/t4.toml" >"$dir/t4b.toml"
for s in t4 t4b; do "$cli" compute "$dir/$s.toml" --baseline --quiet --out "$dir/$s.h5" >/dev/null; done
"$cli" frames --from "$road" --out "$dir/frames.jsonl" >/dev/null
record "$dir/tiny.h5" "$dir/t4.h5" "$dir/frames.jsonl"
lattice=(--trials 24 --headings 2 --ego-speeds 2 --contender-speeds 1 --quiet)

# 1. A periodic coordinate far beyond its range is off the grid (it held no angle); within 2^20
# periods it wraps: psi_C = 0.5 + 2000 pi gives the value at 0.5.
printf '%s\n1,1,0,1e25,5,5\n1,1,0,3e18,5,5\n1,1,0,0.5,5,5\n' "$axes" >"$dir/far.csv"
awk 'BEGIN { printf "1,1,0,%.17g,5,5\n", 0.5 + 2000 * atan2(0, -1) }' >>"$dir/far.csv"
"$cli" query "$dir/tiny.h5" "$dir/far.csv" >"$dir/far.out" || fail "1 query of far headings: exit $?"
awk -F, 'NR == 2 || NR == 3 { if ($8 != "off_grid") exit 1 }
         NR == 4 { v = $7 } NR == 5 { d = $7 - v; if (d * d > 1e-10) exit 1 }' "$dir/far.out" ||
  fail "1 far headings: $(cat "$dir/far.out")"

# 2. Numbers that would make nonsense of a result are refused.
for m in nan -inf inf; do
  expect_error "2 query --margin $m" "must be a finite number" \
    "$cli" query "$dir/tiny.h5" "$dir/far.csv" --margin "$m"
done
expect_error "2 scene --margin nan" "must be a finite number" \
  "$cli" scene "$dir/tiny.h5" "$road" --margin nan
expect_error "2 filter --margin nan" "must be a finite number" \
  "$cli" filter "$dir/tiny.h5" "$dir/frames.jsonl" --margin nan
expect_error "2 export --scale 1e300" "must be in \[1e-6, 1e6\] m" \
  "$cli" export "$dir/tiny.h5" --out "$dir/e.h5" --scale 1e300
expect_error "2 scene --view 1e300" "half-width in \[0.5, 100000\] m" \
  "$cli" scene "$dir/tiny.h5" "$road" --draw 2 --draw-dir "$dir" --view 1e300
sed 's/^horizon = 1.0$/horizon = 1.0\n[collision]\nvalue_margin = 3.4e38/' "$dir/tiny.toml" \
  >"$dir/huge_margin.toml"
expect_error "2 value_margin 3.4e38" "value_margin" \
  "$cli" compute "$dir/huge_margin.toml" --quiet --out "$dir/hm.h5"
cp "$dir/tiny.h5" "$dir/typed.h5"
/usr/bin/python3 -c "
import h5py, sys
with h5py.File(sys.argv[1], 'r+') as f: f.attrs['value_margin'] = 2.5" "$dir/typed.h5"
expect_error "2 value_margin of type float" "attribute 'value_margin' is not a string" \
  "$cli" volume "$dir/typed.h5"
# A verification that simulates nothing says so and fails (the turn cannot complete in 1 s).
expect_error "2 verify simulating nothing" "no run was simulated" \
  "$cli" verify "$dir/tiny.h5" "${lattice[@]}"
expect_error "2 calibrate simulating nothing" "simulated no run" \
  "$cli" calibrate "$dir/tiny.h5" --out "$dir/c.h5" --trials 24 --states 6 --quiet
# --resume takes only the trials of this very run.
"$cli" verify "$dir/t4.h5" "${lattice[@]}" --csv "$dir/trials.csv" >/dev/null
record "$dir/trials.csv"
expect_error "2 resume, other dataset" "another zone file or dataset" \
  "$cli" verify "$dir/t4.h5" "${lattice[@]}" --dataset baseline --csv "$dir/trials.csv" --resume
expect_error "2 resume, other zone" "another zone file or dataset" \
  "$cli" verify "$dir/t4b.h5" "${lattice[@]}" --csv "$dir/trials.csv" --resume
expect_error "2 resume, other profiles" "simulated again differs" \
  "$cli" verify "$dir/t4.h5" "${lattice[@]}" --profiles 0 --csv "$dir/trials.csv" --resume
unchanged "2 resume"
"$cli" verify "$dir/t4.h5" "${lattice[@]}" --csv "$dir/trials.csv" --resume >"$dir/resumed" ||
  fail "2 resume of the same run: exit $?"
grep -q "resuming: 24 trials" "$dir/resumed" || fail "2 the same run is not resumed"

# 3. Nothing is replaced by a failed run, and one run's outputs are distinct files.
"$cli" export "$dir/tiny.h5" --out "$dir/compact.h5" >/dev/null
record "$dir/compact.h5"
expect_error "3 export growing the zone" "codes of scale 1000 m grow the '" \
  "$cli" export "$dir/tiny.h5" --out "$dir/compact.h5" --bits 8 --scale 1000
unchanged "3 export"
test ! -e "$dir/compact.h5.tmp" || fail "3 export left its temporary file"
expect_error "3 falsify, one file twice" "name the same file" \
  "$cli" falsify "$dir/t4.h5" --states 6 --evaluations 200 --quiet --csv "$dir/x.csv" \
  --counterexamples "$dir/x.csv"
record "$dir/t4.h5"
expect_error "3 tightness --csv = the zone file" "is the input file" \
  "$cli" tightness "$dir/t4.h5" --states 6 --evaluations 200 --quiet --csv "$dir/t4.h5"
unchanged "3 tightness"
mkdir -p "$dir/pictures"
expect_error "3 verify --csv in the --plot folder" "lies in the --plot folder" \
  "$cli" verify "$dir/t4.h5" "${lattice[@]}" --csv "$dir/pictures/slice_1.png" --plot "$dir/pictures"
expect_error "3 scene --out = a picture" "name the same file" \
  "$cli" scene "$dir/tiny.h5" "$road" --out "$dir/pictures/two_lane_road_step2.png" --draw 2 \
  --draw-dir "$dir/pictures"

# 4. Output that cannot be written to standard output fails the command.
for command in "volume $dir/tiny.h5" "query $dir/tiny.h5 $dir/far.csv" "scene $dir/tiny.h5 $road" \
  "filter $dir/tiny.h5 $dir/frames.jsonl" "--version"; do
  # shellcheck disable=SC2086  # the words of $command are the arguments
  expect_error "4 $command >/dev/full" "writing to standard output failed" \
    bash -c "exec \"\$0\" \"\$@\" >/dev/full" "$cli" $command
  # shellcheck disable=SC2086
  expect_error "4 $command >&-" "standard output is closed" \
    bash -c "exec \"\$0\" \"\$@\" >&-" "$cli" $command
done

# 5. Inputs without line ends are refused after a bounded line.
expect_error "5 query /dev/zero" "a line longer than" "$cli" query "$dir/tiny.h5" /dev/zero
expect_error "5 filter /dev/zero" "a line longer than" "$cli" filter "$dir/tiny.h5" /dev/zero
expect_error "5 verify --resume /dev/zero" "a line longer than" \
  "$cli" verify "$dir/t4.h5" "${lattice[@]}" --csv /dev/zero --resume
{ echo "$axes"; head -c 2000000 /dev/zero | tr '\0' '1'; echo; } >"$dir/long_line.csv"
expect_error "5 a 2 MB line" "long_line.csv:2: a line longer than" \
  "$cli" query "$dir/tiny.h5" "$dir/long_line.csv"

# 6. Messages that name the problem.
expect_error "6 directory as CommonRoad scenario" "is a directory" "$cli" scene "$dir/tiny.h5" "$dir"
expect_error "6 directory as states" "is a directory" "$cli" query "$dir/tiny.h5" "$dir"
expect_error "6 --ego -1" "'-1' must be an integer in \[1," "$cli" scene "$dir/tiny.h5" "$road" --ego -1
grep -q "1797693" "$dir/stderr" && fail "6 --ego: DBL_MAX printed in full"
{ head -1 "$dir/frames.jsonl"; sed -n 2p "$dir/frames.jsonl" | sed 's/"time":[^,]*/"time":1e400/'; } \
  >"$dir/overflow.jsonl"
expect_error "6 JSON number overflow" "overflow.jsonl:2: not JSON" \
  "$cli" filter "$dir/tiny.h5" "$dir/overflow.jsonl"
expect_error "6 --max-margin reached" "exceeds max_margin = 0.50 m" \
  "$cli" calibrate "$dir/t4.h5" --out "$dir/c.h5" --trials 24 --states 6 --quiet --max-margin 0.5
if [ "$sanitized" != 1 ]; then
  # SIGTERM in the first round: nothing to resume, and --resume says so and starts again.
  "$cli" calibrate "$dir/t4.h5" --out "$dir/term.h5" --quiet >"$dir/cal" 2>"$dir/cal.err" &
  pid=$!
  for _ in $(seq 100); do grep -q "calibrating" "$dir/cal" && break; sleep 0.1; done
  kill -TERM "$pid"
  rc=0
  wait "$pid" || rc=$?
  test "$rc" -eq 143 || fail "6 calibrate SIGTERM: exit $rc"
  grep -q "interrupted in the first round; no round finished" "$dir/cal.err" ||
    fail "6 calibrate SIGTERM: $(cat "$dir/cal.err")"
  "$cli" calibrate "$dir/t4.h5" --out "$dir/term.h5" --trials 24 --states 6 --confirm-states 6 \
    --max-rounds 1 --quiet --resume >"$dir/cal" 2>&1 || true
  grep -q "no round finished before" "$dir/cal" || fail "6 calibrate --resume: $(cat "$dir/cal")"
fi

unchanged "final"
finish bad_input_commands_test
