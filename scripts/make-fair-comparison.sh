#!/usr/bin/env bash
# Regenerates the equal-budget tunes behind docs/fair-comparison.md: every controller of the
# paper's scenario tuned with the same budget, optimizer and seed, on the twin and on the
# idealised rig, nominally and over 16 trials of the robustness study, without and with a
# chattering constraint; each validated on 200 fresh trials of the robustness study. Writes
# docs/results/fair/<case>/ (tune.md, tune.json, tuned.toml, figures, compare, hold-out
# summaries). Takes about 15 minutes on 2 cores after the build.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p fuzzytrack-cli
bin=target/release/fuzzytrack
out=docs/results/fair
budget=500
seed=1
trials=16
holdout=200
tv="max(tv) <= 1000"   # total variation of the command over the 8 s window [V]
mkdir -p "$out"
common=(--all --budget "$budget" --seed "$seed" --holdout "$holdout" --holdout-study robustness --force)
# Exit code 1 means a controller found no feasible gains: that is a result, reported in tune.md.
tune() { local name=$1; shift; "$bin" tune paper "${common[@]}" --out "$out/$name" "$@" > /dev/null || [ $? -eq 1 ]; }
tune twin-nominal
tune twin-nominal-tv --constraint "$tv"
tune ideal-nominal --ideal
tune twin-robust --robust robustness --trials "$trials"
tune twin-robust-tv --robust robustness --trials "$trials" --constraint "$tv"
tune ideal-robust --ideal --robust robustness --trials "$trials"
# Keep tables, JSON, the tuned scenarios and figures; the evaluations and time series are
# reproducible and large.
rm -f "$out"/*/compare/timeseries-*.csv "$out"/*/holdout/results.csv
echo "wrote $out/{twin,ideal}-{nominal,robust}*/"
