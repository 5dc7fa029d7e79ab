#!/usr/bin/env bash
# Installs the built Python module `hjzones` into a virtual environment, creating it if needed
# with Debian's interpreter and its packages (numpy, h5py, pytest: --system-site-packages), and
# checks that the environment imports it.
#
# Usage: scripts/install-python.sh [VENV_DIR] [BUILD_DIR]   (defaults: build/venv, build)
# Then: VENV_DIR/bin/python -c 'import hjzones'. Rerun after a rebuild: it copies the module anew.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="$(realpath -m "${1:-$root/build/venv}")"
build="$(realpath -m "${2:-$root/build}")"
ls "$build"/python/hjzones*.so >/dev/null 2>&1 ||
  { echo "install-python: no built module in $build/python (build first)" >&2; exit 1; }
if [ ! -x "$venv/bin/python" ]; then
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  echo "install-python: created $venv"
fi
cmake --install "$build" --component python --prefix "$venv" >/dev/null
module="$(cd /tmp && "$venv/bin/python" -c 'import hjzones; print(hjzones.__file__)')"
case "$module" in
  "$venv"/*) echo "install-python: $module" ;;
  *) echo "install-python: $venv imports hjzones from $module, not its own copy" >&2; exit 1 ;;
esac
