#!/usr/bin/env bash
# Installs the Python package `hjzones` the way a user does, `python -m pip install ".[test]"`,
# into a fresh virtual environment: pip builds it with scikit-build-core (pyproject.toml) and
# installs what it declares from PyPI (numpy; pytest and h5py for its tests). The C++ libraries
# come from Debian (scripts/install-deps.sh). Then checks that the environment imports its own
# copy.
#
# Usage: scripts/install-python.sh [VENV_DIR] [BUILD_DIR]   (defaults: build/venv, build/python-package)
# BUILD_DIR is scikit-build-core's build folder, kept between runs so that a rerun rebuilds only
# what changed. HJZONES_CMAKE_FLAGS (as for scripts/test.sh) is passed to its CMake too.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="$(realpath -m "${1:-$root/build/venv}")"
build="$(realpath -m "${2:-$root/build/python-package}")"
# A fresh environment each time: nothing of an earlier one (or of the system's site-packages)
# can stand in for what the package declares.
if [ -e "$venv" ] && [ ! -f "$venv/pyvenv.cfg" ]; then
  echo "install-python: $venv exists and is not a virtual environment (no pyvenv.cfg); not replaced" >&2
  exit 1
fi
rm -rf "$venv"
/usr/bin/python3 -m venv "$venv"
echo "install-python: created $venv; building hjzones in $build"
settings=(--config-settings=build-dir="$build")
# scikit-build-core sets CC and CXX from Python's sysconfig (x86_64-linux-gnu-gcc on Debian) unless
# they are set; CMake's own defaults (cc, c++, as build/ has them) let ccache, which hashes the
# compiler's name, reuse build/'s objects of the library instead of compiling it again.
export CC="${CC:-cc}" CXX="${CXX:-c++}"
if [ -n "${HJZONES_CMAKE_FLAGS:-}" ]; then
  settings+=(--config-settings=cmake.args="${HJZONES_CMAKE_FLAGS// /;}")
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "${settings[@]}" \
  "$root[test]"
module="$(cd /tmp && "$venv/bin/python" -c 'import hjzones; print(hjzones.__file__)')"
case "$module" in
  "$venv"/*) echo "install-python: $module" ;;
  *) echo "install-python: $venv imports hjzones from $module, not its own copy" >&2; exit 1 ;;
esac
