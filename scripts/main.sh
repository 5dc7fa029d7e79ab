#!/usr/bin/env bash
# Installs the dependencies, builds hjzones (Release) and runs the main job on the embedded
# default scenario: the solver demo (single integrator against its analytic tube, air3D).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
./build/apps/hjzones demo --out-dir out
