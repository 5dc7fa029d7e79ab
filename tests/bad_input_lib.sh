# The helpers and the fixture of the bad-input scripts (sourced; `cli` is the command line): a
# scratch folder, expect_error, record / unchanged, and a tiny turn zone with its baseline
# ($dir/tiny.toml, $dir/tiny.h5; horizon 1 s, too short for the turn to complete).
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failures=0
cases=0  # expect_error calls: the refusals tried
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_error CASE PATTERN COMMAND...: non-zero exit without a signal, PATTERN in stderr.
expect_error() {
  local name="$1" pattern="$2" rc=0
  shift 2
  cases=$((cases + 1))
  "$@" >"$dir/stdout" 2>"$dir/stderr" || rc=$?
  if [ "$rc" -eq 0 ]; then
    fail "$name: exit 0"
  elif [ "$rc" -ge 128 ]; then
    fail "$name: killed by signal $((rc - 128))"; cat "$dir/stderr"
  elif ! grep -q -- "$pattern" "$dir/stderr"; then
    fail "$name: stderr lacks '$pattern':"; cat "$dir/stderr"
  fi
}
# unchanged FILE...: each file's checksum is the one recorded by `record`.
record() { sha256sum "$@" >"$dir/sums"; }
unchanged() { sha256sum --quiet -c "$dir/sums" || fail "$1: an existing file changed"; }

cp "$(dirname "${BASH_SOURCE[0]}")/data/tiny_turn.toml" "$dir/tiny.toml"
"$cli" compute "$dir/tiny.toml" --baseline --quiet --out "$dir/tiny.h5" >/dev/null

# finish NAME: the verdict over every case.
finish() {
  if [ "$failures" -ne 0 ]; then
    echo "$1: $failures failed"
    exit 1
  fi
  echo "$1: ok ($cases refusals tried)"
}
