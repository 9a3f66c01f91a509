#!/usr/bin/env bash
# Regenerates the equal-budget tunes behind docs/fair-comparison.md: every controller of the
# paper's scenario tuned with the same budget, optimizer and seed, on the twin and on the
# idealised rig, nominally and over 4 trials of the robustness study (common random numbers),
# under a chattering constraint (total variation of the command), the twin also without it,
# the headline case again at budget 1000, and the PD and the FLC over 16 trials (issue #11's
# size; the four controllers at that size take about four times the machine time); each case is validated on 100 fresh trials of
# the robustness study with sweep's paired statistics. Writes docs/results/fair/<case>/ (tune.md, tune.json, tuned.toml,
# figures, compare, hold-out summaries) and the tables of docs/fair-comparison.md
# (docs/results/fair/tables.md, copied between the doc's markers).
#
#   scripts/make-fair-comparison.sh     (JOBS=J threads in all, PAR=P cases at a time, TRIALS=K, BIG_TRIALS=K)
#
# About 35 minutes on the 2-core machine while it was shared (load 15-19), 2 cases at a time.
# Each case is resumed if its folder exists and was made from the same scenario and settings
# (a killed run continues where it stopped); delete docs/results/fair/<case>/ to run a case
# again from scratch (and the whole folder after the paper's scenario has changed).
set -euo pipefail
cd "$(dirname "$0")/.."
# BIN=path: a fuzzytrack binary already built (default: build this checkout's).
if [ -z "${BIN:-}" ]; then
    cargo build --release -q -p fuzzytrack-cli
fi
bin=${BIN:-${CARGO_TARGET_DIR:-target}/release/fuzzytrack}
out=docs/results/fair
jobs=${JOBS:-$(nproc)}
budget=500
seed=1
span=3          # every gain searched over 3 decades either side of the paper's value
trials=${TRIALS:-4}   # study trials per robust evaluation of the four (each doubling doubles their time)
big_trials=${BIG_TRIALS:-16}   # the PD's and the FLC's robust tune
holdout=100
mkdir -p "$out"
big=${BIG:-1000}   # the budget that measures how far from converged 500 evaluations are
par=${PAR:-2}
common=(--seed "$seed" --span "$span" --resume
        --jobs "$(( jobs / par > 0 ? jobs / par : 1 ))" --holdout-study robustness)
# Exit code 1 means a controller found no feasible gains: that is a result, reported in tune.md.
tune() {
    local name=$1; shift
    local b=(--budget "$budget") a
    for a in "$@"; do [ "$a" != --budget ] || b=(); done
    echo "== $name: start $(date -u +%H:%M:%S)"
    "$bin" tune paper "${common[@]}" "${b[@]}" --out "$out/$name" "$@" > /dev/null 2> "$out/$name.log" \
        || [ $? -eq 1 ] || { echo "== $name: FAILED (see $out/$name.log)"; return 1; }
    rm -f "$out/$name.log"
    echo "== $name: done $(date -u +%H:%M:%S)"
}
tv() { echo "--constraint=max(tv) <= $1"; }   # total variation of the command over 2-10 s [V]
# PAR cases at a time, JOBS / PAR threads each (a tune's result does not depend on its thread
# count). The headline first (the chattering constraint of docs/fair-comparison.md), then the
# robust tune, the idealised rig, the larger budget and the unconstrained tune.
cases=(
    "twin-nominal-tv1000 --all $(printf %q "$(tv 1000)") --holdout $holdout"
    "twin-robust-tv1000 --all --robust robustness --trials $trials $(printf %q "$(tv 1000)") --holdout $holdout"
    "ideal-nominal-tv1000 --all --ideal $(printf %q "$(tv 1000)") --holdout $holdout"
    "ideal-robust-tv1000 --all --ideal --robust robustness --trials $trials $(printf %q "$(tv 1000)") --holdout $holdout"
    "twin-nominal-tv1000-b$big --all $(printf %q "$(tv 1000)") --budget $big --holdout 0"
    "twin-nominal --all --holdout $holdout"
    "twin-robust-tv1000-k$big_trials --controller PD --controller FLC --robust robustness --trials $big_trials $(printf %q "$(tv 1000)") --holdout $holdout"
)
failed=0
running=0
for c in "${cases[@]}"; do
    if [ "$running" -ge "$par" ]; then
        wait -n || failed=1
        running=$((running - 1))
    fi
    eval "tune $c" &
    running=$((running + 1))
done
while [ "$running" -gt 0 ]; do
    wait -n || failed=1
    running=$((running - 1))
done
[ "$failed" -eq 0 ] || { echo "some cases failed; run the script again to resume them"; exit 1; }
# Keep tables, JSON, the tuned scenarios, the evaluations and figures; the time series and the
# hold-out's raw rows are reproducible and large.
rm -f "$out"/*/compare/timeseries-*.csv "$out"/*/holdout/results.csv "$out"/*/holdout/journal.csv
python3 scripts/fair_tables.py "$out" > "$out/tables.md"
# docs/fair-comparison.md quotes the tables between its markers.
awk -v file="$out/tables.md" '
    /^<!-- tables: begin/ { print; while ((getline line < file) > 0) print line; skip = 1; next }
    /^<!-- tables: end/ { skip = 0 }
    !skip { print }
' docs/fair-comparison.md > docs/fair-comparison.md.tmp && mv docs/fair-comparison.md.tmp docs/fair-comparison.md
echo "wrote $out/*/ and the tables of docs/fair-comparison.md"
