#!/usr/bin/env bash
# Installs an independent plan validator, unified-planning (PyPI, pure Python: its PDDL reader and
# its SequentialPlanValidator), pinned with its dependencies, into a virtual environment under the
# build directory, once, and prints the path of that environment's python. scripts/cross_validate.py
# is run with it.
#   scripts/install-cross-validator.sh [VENV_DIR]     (default: target/xval-venv)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
venv=${1:-$here/target/xval-venv}
py=${PYTHON:-python3}
version=1.3.0
# The versions it was checked with: unified-planning and all that it pulls in.
pins=(unified-planning==$version pyparsing==3.3.3 networkx==3.6.1 ConfigSpace==1.2.2
  numpy==2.4.6 scipy==1.17.1 more-itertools==11.2.1 typing_extensions==4.16.0)
installed() {
  "$venv/bin/python" -c \
    "import sys, unified_planning; sys.exit(unified_planning.__version__ != '$version')" 2>/dev/null
}
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9
if ! installed; then
  "$py" -m venv "$venv" >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check "${pins[@]}" >&2
fi
installed || { echo "unified-planning $version not importable from $venv/bin/python" >&2; exit 1; }
echo "$venv/bin/python"
