#!/usr/bin/env bash
# The Python package from a clean clone: a fresh virtual environment, `pip install
# ./crates/fuzzytrack-py` (maturin from PyPI as the PEP 517 backend), the pytest suite, and the
# examples (the paper experiment with matplotlib figures, the FLC on MuJoCo against
# fuzzytrack's own run).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install -q --disable-pip-version-check ./crates/fuzzytrack-py
"$py" -m pip install -q --disable-pip-version-check pytest pandas matplotlib mujoco
"$py" -c 'import fuzzytrack, sys; print("fuzzytrack", fuzzytrack.__version__, "on Python", sys.version.split()[0])'
# The CLI the tests compare with: the release build of this checkout.
export FUZZYTRACK_BIN="${FUZZYTRACK_BIN:-$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/fuzzytrack}"
cargo build --release -q -p fuzzytrack-cli
echo "== examples/python/paper_experiment.py"
"$py" examples/python/paper_experiment.py --out "$work/paper"
ls "$work/paper"
echo "== examples/python/mujoco_flc.py"
"$py" examples/python/mujoco_flc.py --figure "$work/mujoco_flc.png"
echo "== pytest"
cd "$root/crates/fuzzytrack-py"
"$py" -m pytest -q tests
