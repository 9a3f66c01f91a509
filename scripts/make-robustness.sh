#!/usr/bin/env bash
# Regenerates docs/results/robustness/: the robustness study of scenarios/robustness.toml
# (Latin hypercube over every uncertainty at once) and a one-at-a-time grid over the same
# parameters for sensitivity curves. The summaries, manifests and figures are copied into docs/,
# and the Latin hypercube's rows (results.csv, 5 MB), which tests/study_of_record.rs checks
# against its summary and against trials run again; the grid's rows stay in results/.
#
#   scripts/make-robustness.sh            (JOBS=J to set the threads)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p fuzzytrack-cli
BIN=${CARGO_TARGET_DIR:-target}/release/fuzzytrack
JOBS=${JOBS:-$(nproc)}
OUT=docs/results/robustness

# 1. Every uncertainty at once.
"$BIN" sweep scenarios/robustness.toml --out results/robustness --force --jobs "$JOBS" >/dev/null

# 2. One at a time, for sensitivity curves: the same scenario with a grid [study].
mkdir -p results
GRID=results/robustness-grid.toml
sed -n '/^\[study\]/q;p' scenarios/robustness.toml | sed 's/^name = "robustness"$/name = "robustness-grid"/' >"$GRID"
cat >>"$GRID" <<'TOML'
[study]
seed = 20261213
sampling = "grid"           # one parameter at a time, every other at its nominal value
repeats = 3                 # three sensor-noise realisations per point
noise = "per_trial"
failure_max_deg = 15.0

[[study.param]]
key = "robot.payload"
name = "payload_kg"
dist = "grid"
low = 0.0
high = 0.3
steps = 7

[[study.param]]
key = ["rig.all.friction.viscous", "rig.all.friction.coulomb", "rig.all.friction.static"]
name = "friction_factor"
apply = "scale"
dist = "grid"
values = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]

[[study.param]]
key = ["robot.inertia[0]", "robot.inertia[1]"]
name = "inertia_factor"
apply = "scale"
dist = "grid"
low = 0.8
high = 1.2
steps = 5

[[study.param]]
key = "rig.all.sensor.noise_rms_volts"
name = "noise_volts"
dist = "grid"
values = [0.0, 3.0e-4, 6.0e-4, 9.0e-4, 1.2e-3]

[[study.param]]
key = "rig.all.gear.backlash_deg"
name = "backlash_deg"
dist = "grid"
low = 0.0
high = 0.5
steps = 6

[[study.param]]
key = "initial.q_deg"
name = "q0_deg"
dist = "grid"
values = [-20.0, -10.0, 0.0, 10.0, 20.0]
TOML
"$BIN" sweep "$GRID" --out results/robustness-grid --force --jobs "$JOBS" >/dev/null

rm -rf "$OUT"
for s in robustness robustness-grid; do
    dest=$OUT/${s#robustness}
    dest=${dest%/}
    [ "$s" = robustness ] && dest=$OUT/lhs || dest=$OUT/grid
    mkdir -p "$dest"
    cp -r results/$s/summary.md results/$s/summary.json results/$s/manifest.toml results/$s/figures "$dest/"
done
cp results/robustness/results.csv "$OUT/lhs/"
cp "$GRID" "$OUT/grid/scenario.toml"
echo "written: $OUT"
