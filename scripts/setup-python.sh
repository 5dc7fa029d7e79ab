#!/usr/bin/env bash
# Creates the Python virtual environment for scripts/compare_crime.py, the comparison of hjzones
# zone membership with the criticality measures of commonroad-crime (TTC, THW, ...), and installs
# the pinned CommonRoad packages into it. The C++ build and the tests do not need it.
#
# Usage: scripts/setup-python.sh [VENV_DIR]   (default: .venv in the repository root)
# Idempotent: when VENV_DIR already holds the pinned versions, it installs nothing.
# Needs network access to PyPI the first time (commonroad-crime pulls in about 1 GB of wheels).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="${1:-$root/.venv}"
pins=(commonroad-io==2024.3 commonroad-crime==0.4.5)

if [ ! -x "$venv/bin/python" ]; then
  /usr/bin/python3 -m venv "$venv"
  echo "setup-python: created $venv"
fi

have_pins() {
  local pin name want got
  for pin in "${pins[@]}"; do
    name="${pin%%==*}"
    want="${pin##*==}"
    got="$("$venv/bin/python" -m pip show "$name" 2>/dev/null | sed -n 's/^Version: //p')"
    [ "$got" = "$want" ] || return 1
  done
}

# The hjzones module too, when it is built (scripts/install-python.sh), so that scripts can use both.
link_module() {
  if ls "$root"/build/python/hjzones*.so >/dev/null 2>&1; then
    bash "$root/scripts/install-python.sh" "$venv"
  else
    echo "setup-python: no built hjzones module in $root/build/python (build first: scripts/test.sh)"
  fi
}

if have_pins; then
  echo "setup-python: ${pins[*]} already in $venv"
  link_module
  exit 0
fi
"$venv/bin/python" -m pip install --upgrade --quiet pip
"$venv/bin/python" -m pip install --quiet "${pins[@]}"
have_pins || { echo "setup-python: pinned versions missing after install" >&2; exit 1; }
echo "setup-python: installed ${pins[*]} into $venv"
link_module
echo "run: $venv/bin/python scripts/compare_crime.py SCENARIO.xml TABLE.csv --out JOINED.csv"
