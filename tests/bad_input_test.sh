#!/usr/bin/env bash
# Bad input end to end: every case must end in a message naming the file, key, argument or path
# and the violated constraint, a non-zero exit that is not a crash, and every existing file as
# it was. The numbers are those of the reliability table in docs/reliability.md.
set -euo pipefail
cli="$1"
sanitized="${2:-0}"  # 1 in the sanitizer build: skip the slower interrupt-and-resume cases
source "$(dirname "$0")/bad_input_lib.sh"
at="psi_E=0,v_E=5,v_C=5"
record "$dir/tiny.h5" "$dir/tiny.toml"

# 1. --at: non-finite, malformed, repeated, plotted axis.
for bad in psi_C=nan psi_C=inf psi_C=-inf; do
  expect_error "1 $bad" "is not a finite number" \
    "$cli" plot "$dir/tiny.h5" --axes x_R,y_R --at "$at,$bad" --out "$dir/p.png"
done
expect_error "1 0.5abc" "'0.5abc' is not a finite number" \
  "$cli" plot "$dir/tiny.h5" --axes x_R,y_R --at "psi_E=0.5abc,v_E=5,v_C=5,psi_C=0" --out "$dir/p.png"
expect_error "1 twice" "axis 'psi_C' is given twice" \
  "$cli" plot "$dir/tiny.h5" --axes x_R,y_R --at "$at,psi_C=0,psi_C=1" --out "$dir/p.png"
expect_error "1 plotted" "axis 'x_R' is plotted" \
  "$cli" plot "$dir/tiny.h5" --axes x_R,y_R --at "$at,psi_C=0,x_R=1" --out "$dir/p.png"
test ! -e "$dir/p.png" || fail "1: a picture was written"

# 2. A write that fails for lack of space (a file-size limit, SIGXFSZ ignored: EFBIG like
# ENOSPC) ends in an error, not a crash at exit, and the old file stays.
cp "$dir/tiny.h5" "$dir/full.h5"
record "$dir/full.h5"
expect_error "2 disk full" "full.h5" bash -c "trap '' XFSZ; ulimit -f 16; exec \"\$0\" solve \
  single_integrator --points 201,201 --horizon 0.05 --quiet --out '$dir/full.h5'" "$cli"
unchanged "2 disk full"
test ! -e "$dir/full.h5.tmp" || fail "2: the temporary file was left behind"

# 3. An output that is an input, or a device, is refused; both stay as they were.
record "$dir/tiny.toml" /dev/null
expect_error "3 out = scenario" "is the input file" \
  "$cli" compute "$dir/tiny.toml" --quiet --out "$dir/tiny.toml"
expect_error "3 out = scenario by another name" "is the input file" \
  "$cli" compute "$dir/tiny.toml" --quiet --out "$dir/../$(basename "$dir")/tiny.toml"
expect_error "3 out = device" "not a regular file" \
  "$cli" compute "$dir/tiny.toml" --quiet --out /dev/null
expect_error "3 plot out = input" "is the input file" \
  "$cli" plot "$dir/tiny.h5" --axes x_R,y_R --at "$at,psi_C=0" --out "$dir/tiny.h5"
unchanged "3"
test -c /dev/null || fail "3: /dev/null is no longer a character device"

# 4. Bounds of +-1e20 overflow the target: an error, no file. NaN in a file is reported.
sed 's/^\[grid.x_R\]$/[grid.x_R]\nlower = -1e20\nupper = 1e20/' "$dir/tiny.toml" >"$dir/huge_box.toml"
expect_error "4 +-1e20" "non-finite" "$cli" compute "$dir/huge_box.toml" --quiet --out "$dir/nan.h5"
test ! -e "$dir/nan.h5" || fail "4: a zone was written"
cp "$dir/tiny.h5" "$dir/nan.h5"
/usr/bin/python3 -c "
import h5py, numpy as np, sys
with h5py.File(sys.argv[1], 'r+') as f:
    v = f['value'][...]; v.flat[7] = np.nan; f['value'][...] = v" "$dir/nan.h5"
expect_error "4 volume NaN" "dataset 'value' holds 1 non-finite" "$cli" volume "$dir/nan.h5"
grep -q "nan%" "$dir/stdout" || fail "4: volume does not print NaN"
expect_error "4 plot NaN" "holds 1 non-finite" \
  "$cli" plot "$dir/nan.h5" --axes x_R,y_R --at "$at,psi_C=0" --out "$dir/nan.png"

# 5. --threads is bounded and validated the same way by every command.
for t in 100000 -1; do
  expect_error "5 solve $t" "must be an integer in \[0, 1024\]" \
    "$cli" solve single_integrator --threads "$t" --out "$dir/t.h5"
  expect_error "5 compute $t" "must be an integer in \[0, 1024\]" \
    "$cli" compute "$dir/tiny.toml" --threads "$t" --out "$dir/t.h5"
  expect_error "5 demo $t" "must be an integer in \[0, 1024\]" "$cli" demo --threads "$t"
  expect_error "5 bench $t" "must be in \[1, 1024\]" "$cli" bench "$dir/tiny.toml" --threads "$t"
done
printf '[solver]\nthreads = 100000\n' | cat "$dir/tiny.toml" - >"$dir/threads.toml"
expect_error "5 solver.threads" "solver.threads" "$cli" compute "$dir/threads.toml" --out "$dir/t.h5"

# 6. Grids that cannot fit are refused at once, with the figure.
sed '0,/points = 9/s//points = 2147483647/' "$dir/tiny.toml" >"$dir/long_axis.toml"
expect_error "6 2^31-1 points" "GiB of memory, more than this machine's" \
  "$cli" compute "$dir/long_axis.toml" --quiet --out "$dir/t.h5"
sed 's/points = [0-9]*/points = 1000/' "$dir/tiny.toml" >"$dir/wide.toml"
expect_error "6 1000^6 points" "GiB of memory, more than this machine's" \
  "$cli" compute "$dir/wide.toml" --quiet --out "$dir/t.h5"
expect_error "6 solve 2^31-1" "GiB of memory" \
  "$cli" solve dubins3d --points 2147483647,1000,1000 --out "$dir/t.h5"
# The planned peak bounds the measured one (a grid whose arrays dominate the process: 9.6 MB
# each, five of them at most with the baseline and its checkpoint).
if [ "$sanitized" != 1 ]; then  # (ASan's shadow memory is not in the plan)
  sed 's/points = 9$/points = 31/; s/points = 6$/points = 10/; s/points = 3$/points = 5/' \
    "$dir/tiny.toml" >"$dir/planned.toml"
  "$cli" compute "$dir/planned.toml" --baseline --quiet --out "$dir/planned.h5" >"$dir/plan" 2>&1
  planned=$(sed -n 's/.*peak memory at most \([0-9.]*\) MiB.*/\1/p' "$dir/plan")
  measured=$(sed -n 's/.*total .* peak memory \([0-9.]*\) MiB.*/\1/p' "$dir/plan")
  awk -v p="$planned" -v m="$measured" 'BEGIN { exit !(p != "" && m != "" && m <= p && m > 40) }' ||
    fail "6: measured peak ${measured} MiB, planned at most ${planned} MiB"
fi
# A small file that declares a huge dataset: refused before reading it.
/usr/bin/python3 -c "
import h5py, numpy as np, sys
with h5py.File(sys.argv[1], 'w') as f:
    for k, v in [('format', 'hjzones-value'), ('axis_names', ['a', 'b', 'c', 'd']),
                 ('axis_units', ['m'] * 4)]:
        f.attrs[k] = v
    f.attrs['format_version'] = np.int64(1); f.attrs['rank'] = np.int64(4)
    f.attrs['lower'] = np.zeros(4); f.attrs['upper'] = np.ones(4)
    f.attrs['points'] = np.full(4, 1000, dtype=np.int64)
    f.attrs['periodic'] = np.zeros(4, dtype=np.uint8); f.attrs['time'] = 1.0
    f.create_dataset('value', shape=(1000,) * 4, dtype='f4', chunks=(1, 1, 100, 1000))
" "$dir/declared.h5"
test "$(stat -c %s "$dir/declared.h5")" -lt 100000 || fail "6: the declared file is not small"
expect_error "6 volume of a declared 4 TB dataset" "GiB" "$cli" volume "$dir/declared.h5"
expect_error "6 plot of a declared 4 TB dataset" "GiB" \
  "$cli" plot "$dir/declared.h5" --axes a,b --at c=0,d=0 --out "$dir/d.png"

# 7. --out in a missing directory, onto a directory, or where no file can be created: refused
# before the first step (no plan line printed).
for out in "$dir/missing/z.h5" "$dir" /proc/self/z.h5; do
  expect_error "7 --out $out" "--out '$out'" "$cli" compute "$dir/tiny.toml" --quiet --out "$out"
  grep -q "plan:" "$dir/stdout" && fail "7 --out $out: refused only after the plan"
done
expect_error "7 solve --out dir" "is a directory" "$cli" solve single_integrator --out "$dir"

# 8. Runaway solves: refused with the step estimate; --step-limit asks for a long one.
printf '[scenario]\nmaneuver = "turn"\nhorizon = 1e300\n' >"$dir/forever.toml"
expect_error "8 horizon 1e300" "step_limit = 100000" \
  "$cli" compute "$dir/forever.toml" --quiet --out "$dir/t.h5"
printf '[contender]\nspeed_max = 1e9\n' | cat "$dir/tiny.toml" - >"$dir/fast.toml"
expect_error "8 speed 1e9" "step_limit" "$cli" compute "$dir/fast.toml" --quiet --out "$dir/t.h5"
printf '[contender]\nsteer_max = 1.5707963267948963\n' | cat "$dir/tiny.toml" - >"$dir/steer.toml"
expect_error "8 steering pi/2-" "step_limit" "$cli" compute "$dir/steer.toml" --quiet --out "$dir/t.h5"
expect_error "8 --cfl 1e-300" "step_limit" "$cli" solve air3d --cfl 1e-300 --out "$dir/t.h5"
expect_error "8 --cfl 0.95" "cfl = 0.95 with scheme = eno2 and rk_order = 2 must be at most 0.9" \
  "$cli" solve air3d --cfl 0.95 --out "$dir/t.h5"
expect_error "8 --rk 1" "rk_order = 1 (forward Euler) with scheme = eno2 is unstable" \
  "$cli" solve air3d --rk 1 --out "$dir/t.h5"
printf '[solver]\ncfl = 1.0\n' | cat "$dir/tiny.toml" - >"$dir/cfl1.toml"
expect_error "8 solver.cfl 1" "field 'solver'" "$cli" compute "$dir/cfl1.toml" --quiet --out "$dir/t.h5"
expect_error "8 --step-limit 5" "more than step_limit = 5" \
  "$cli" compute "$dir/tiny.toml" --quiet --step-limit 5 --out "$dir/t.h5"
"$cli" compute "$dir/tiny.toml" --quiet --step-limit 1000 --out "$dir/t.h5" >/dev/null ||
  fail "8: a raised --step-limit did not run"

# 9. Leftover temporaries are removed; SIGTERM stops like Ctrl-C, with a checkpoint to resume.
touch "$dir/tmpd.h5.tmp" "$dir/tmpd.h5.checkpoint.tmp"
"$cli" compute "$dir/tiny.toml" --quiet --out "$dir/tmpd.h5" >/dev/null 2>"$dir/stderr"
test ! -e "$dir/tmpd.h5.tmp" && test ! -e "$dir/tmpd.h5.checkpoint.tmp" ||
  fail "9: leftover temporaries stay"
grep -q "removed .*tmpd.h5.checkpoint.tmp" "$dir/stderr" || fail "9: the removal is not reported"
# wait_for TEST...: up to 60 s for the test to pass.
wait_for() { for _ in $(seq 600); do "$@" && return 0; sleep 0.1; done; return 1; }
if [ "$sanitized" != 1 ]; then
  # Many cheap steps (CFL 0.01: about 1100), so that the solve is still running below.
  sed 's/points = 9/points = 21/' "$dir/tiny.toml" >"$dir/mid.toml"
  printf '[solver]\ncfl = 0.01\n' >>"$dir/mid.toml"
  "$cli" compute "$dir/mid.toml" --quiet --checkpoint-every 0.05 --out "$dir/term.h5" \
    >"$dir/term" 2>&1 &
  pid=$!
  # A checkpoint that cannot be written (its temporary path is taken) warns; the computation
  # goes on, and the next checkpoint is written again.
  wait_for test -s "$dir/term.h5.checkpoint" || fail "9: no periodic checkpoint"
  wait_for mkdir "$dir/term.h5.checkpoint.tmp" 2>/dev/null || fail "9: cannot take the temporary path"
  wait_for grep -q "checkpoint not written, the computation goes on" "$dir/term" ||
    fail "9: no warning for the failed checkpoint"
  rm -rf "$dir/term.h5.checkpoint.tmp"
  kill -TERM "$pid"
  rc=0
  wait "$pid" || rc=$?
  if [ "$rc" -eq 143 ]; then
    test -s "$dir/term.h5.checkpoint" || fail "9: SIGTERM left no checkpoint"
    test ! -e "$dir/term.h5" || fail "9: SIGTERM wrote the zone"
    # 10, 11: a tampered checkpoint is refused with a message naming what is wrong.
    cp "$dir/term.h5.checkpoint" "$dir/t1.h5.checkpoint"
    cp "$dir/term.h5.checkpoint" "$dir/t2.h5.checkpoint"
    /usr/bin/python3 -c "
import h5py, sys
with h5py.File(sys.argv[1], 'r+') as f: f.attrs['time'] = f.attrs['time'] * 0.5
with h5py.File(sys.argv[2], 'r+') as f: f.attrs['checkpoint_sweep_index'] = 'x1'
" "$dir/t1.h5.checkpoint" "$dir/t2.h5.checkpoint"
    expect_error "11 checkpoint time edited" "checksum" \
      "$cli" compute "$dir/mid.toml" --quiet --resume --out "$dir/t1.h5"
    expect_error "10 checkpoint index edited" "checkpoint" \
      "$cli" compute "$dir/mid.toml" --quiet --resume --out "$dir/t2.h5"
    grep -q "stoi" "$dir/stderr" && fail "10: the message is 'stoi'"
    # (tests/cli_test.sh checks that a resumed zone equals an uninterrupted one bit for bit)
    "$cli" compute "$dir/mid.toml" --quiet --resume --out "$dir/term.h5" >"$dir/res" 2>&1 ||
      fail "9: resume after SIGTERM failed"
    grep -q "resuming from" "$dir/res" && test -s "$dir/term.h5" || fail "9: not resumed"
  else
    fail "9: exit $rc after SIGTERM, expected 143"; cat "$dir/term"
  fi
fi

# 10. Messages that name the problem.
expect_error "10 directory as scenario" "is a directory" "$cli" compute "$dir" --out "$dir/t.h5"
expect_error "10 unknown subcommand" "unknown subcommand 'frobnicate'" "$cli" frobnicate
expect_error "10 range message" "'-1' must be a finite number >= 0" \
  "$cli" compute "$dir/tiny.toml" --checkpoint-every -1 --out "$dir/t.h5"
grep -q "1797693" "$dir/stderr" && fail "10: DBL_MAX printed in full"
expect_error "10 memory limit range" "--memory-per-rank" \
  "$cli" compute "$dir/tiny.toml" --memory-per-rank -5 --out "$dir/t.h5"
expect_error "10 memory limit below the plan" "more than the limit of 1.0 MiB per rank" \
  "$cli" compute "$dir/tiny.toml" --memory-per-rank 1 --out "$dir/mem.h5"
test ! -e "$dir/mem.h5" || fail "10: a refused plan wrote its output"

# 11. Duplicate axis names in a file are an error.
cp "$dir/tiny.h5" "$dir/dup.h5"
/usr/bin/python3 -c "
import h5py, sys
with h5py.File(sys.argv[1], 'r+') as f:
    n = list(f.attrs['axis_names']); n[1] = n[0]; f.attrs['axis_names'] = n" "$dir/dup.h5"
expect_error "11 duplicate axis names" "x_R" "$cli" volume "$dir/dup.h5"

unchanged "final"  # tiny.h5 and tiny.toml, used by every case
finish bad_input_test
