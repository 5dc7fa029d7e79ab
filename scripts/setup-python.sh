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

# The hjzones package too, built and installed by pip as scripts/install-python.sh does (with the
# pybind11 that pyproject.toml asks for, which reads numpy 2's arrays), so that scripts can use both;
# with CMake's compiler names, so that ccache serves the library's objects (install-python.sh).
install_hjzones() {
  CC="${CC:-cc}" CXX="${CXX:-c++}" "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    --config-settings=build-dir="$root/build/python-package" "$root"
  echo "setup-python: hjzones installed into $venv"
}

if have_pins; then
  echo "setup-python: ${pins[*]} already in $venv"
  install_hjzones
  exit 0
fi
"$venv/bin/python" -m pip install --upgrade --quiet pip
"$venv/bin/python" -m pip install --quiet "${pins[@]}"
have_pins || { echo "setup-python: pinned versions missing after install" >&2; exit 1; }
echo "setup-python: installed ${pins[*]} into $venv"
install_hjzones
echo "run: $venv/bin/python scripts/compare_crime.py SCENARIO.xml TABLE.csv --out JOINED.csv"
