#!/usr/bin/env bash
# Installs the dependencies, builds hjzones (Release) and runs the whole test suite.
# HJZONES_CMAKE_FLAGS adds CMake options (CI: -DHJZONES_WERROR=ON).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# shellcheck disable=SC2086  # the flags are words
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${HJZONES_CMAKE_FLAGS:-}
cmake --build build
ctest --test-dir build --output-on-failure -j "$(nproc)"
