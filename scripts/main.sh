#!/usr/bin/env bash
# Installs the dependencies, builds hjzones (Release) and runs the main job on the embedded
# default scenarios: the demo lane-change, turn and emergency-stop zones with their baselines, the
# volume table and a slice picture of each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# shellcheck disable=SC2086  # the flags are words
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${HJZONES_CMAKE_FLAGS:-}
cmake --build build
bash scripts/install-python.sh build/venv  # pip install ".[test]": build/venv/bin/python -c "import hjzones"
./build/apps/hjzones demo --out-dir out
