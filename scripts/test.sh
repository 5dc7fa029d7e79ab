#!/usr/bin/env bash
# Installs the dependencies, builds hjzones (Release), runs the whole test suite, installs the
# Python package into build/venv with pip and runs its suite there.
# HJZONES_CMAKE_FLAGS adds CMake options (CI: -DHJZONES_WERROR=ON).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# shellcheck disable=SC2086  # the flags are words
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${HJZONES_CMAKE_FLAGS:-}
cmake --build build
ctest --test-dir build --output-on-failure -j "$(nproc)"
# The Python package installed by pip into a fresh virtual environment, as a user gets it (numpy
# and pytest from PyPI), passes its suite there too (ctest ran it from the build tree, with
# Debian's pybind11 and numpy).
bash scripts/install-python.sh build/venv
root="$PWD"
(cd /tmp && HJZONES_CLI="$root/build/apps/hjzones" "$root/build/venv/bin/python" -m pytest -q \
  -p no:cacheprovider "$root/python/tests")
