#!/usr/bin/env bash
# Installs the real Fast Downward planner (PyPI package up-fast-downward) into a virtual environment
# under the build directory, once, and prints the path of its driver script (fast-downward.py).
#   scripts/install-fast-downward.sh [VENV_DIR]     (default: target/fd-venv)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
venv=${1:-$here/target/fd-venv}
py=${PYTHON:-python3}
find_driver() {
  find "$venv" -path '*up_fast_downward/downward/fast-downward.py' -print -quit 2>/dev/null
}
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9
driver=$(find_driver || true)
if [[ -z $driver ]]; then
  mkdir -p "$(dirname "$venv")"
  "$py" -m venv "$venv" >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check up-fast-downward >&2
  driver=$(find_driver)
fi
[[ -n $driver ]] || { echo "Fast Downward driver not found under $venv" >&2; exit 1; }
echo "$driver"
