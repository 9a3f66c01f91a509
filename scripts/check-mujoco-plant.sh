#!/usr/bin/env bash
# Hardware in the loop against a plant fuzzytrack did not write: `fuzzytrack control` closes
# the loop over UDP (loopback, lockstep) on examples/mujoco_plant.py (MuJoCo, PyPI `mujoco`,
# robots/paper-2link.xml), and its joint angles must agree with fuzzytrack's own run of the
# same torque-driven scenario to integration accuracy: the tolerance is the integration error
# of the step, estimated from the MuJoCo plant at half the step (RK4: 16/15 of the change).
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
plant=""
trap '[ -n "$plant" ] && kill "$plant" 2>/dev/null; rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install -q --disable-pip-version-check mujoco
cargo build --release -q -p fuzzytrack-cli
bin="$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/fuzzytrack"
scenario=examples/python/paper-textbook.toml
"$bin" run -c FLC "$scenario" --out "$work/run" > /dev/null
for substeps in 4 8; do
    log="$work/plant-$substeps.log"
    "$py" examples/mujoco_plant.py --listen 127.0.0.1:0 --lockstep --once --idle-timeout 60 \
        --substeps "$substeps" 2> "$log" &
    plant=$!
    for _ in $(seq 300); do grep -qs "udp://" "$log" && break; sleep 0.1; done
    port=$(grep -o 'udp://127.0.0.1:[0-9]*' "$log" | cut -d: -f3)
    timeout 300 "$bin" control -c FLC "$scenario" --rig "udp://127.0.0.1:$port" --rt ignore \
        --out "$work/mujoco-$substeps" > /dev/null
    wait "$plant"
    plant=""
    cat "$log"
done
python3 - "$work" <<'PY'
import csv, pathlib, sys
work = pathlib.Path(sys.argv[1])
def load(name):
    with open(work / name / "timeseries-FLC.csv") as f:
        return [(float(r["q_1_rad"]), float(r["q_2_rad"])) for r in csv.DictReader(f)]
ours, mj, mj_half = load("run"), load("mujoco-4"), load("mujoco-8")
assert len(ours) == len(mj) == len(mj_half) == 10000, (len(ours), len(mj), len(mj_half))
diff = max(abs(a - b) for x, y in zip(mj, ours) for a, b in zip(x, y))
step_error = 16 / 15 * max(abs(a - b) for x, y in zip(mj, mj_half) for a, b in zip(x, y))
tolerance = max(step_error, 1e-9)
print(f"largest |q_MuJoCo - q_fuzzytrack| = {diff:.3e} rad over 10 s; "
      f"integration error of the step {step_error:.3e} rad; tolerance {tolerance:.3e} rad")
sys.exit(0 if diff <= tolerance else 1)
PY
