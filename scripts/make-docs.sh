#!/usr/bin/env bash
# Regenerates the results quoted in README.md and docs/reproduction.md: every output listed in
# docs/results/commands.txt (the paper's experiment on the full digital twin and on the
# idealised rig, with rule-base fuzzy controllers, the PUMA 560 study, the paper's rule base)
# with its table in docs/results/NAME.txt and its JSON and figures in docs/results/NAME/, and
# the README's copy of the paper's table. Run from anywhere; takes a few seconds after the
# build. `cargo test --release` (docs_golden) fails until this is rerun after a change that
# moves a published number.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p fuzzytrack-cli
bin=target/release/fuzzytrack
mkdir -p docs/results
while read -r name args; do
    [[ -z $name || $name == \#* ]] && continue
    # shellcheck disable=SC2086
    $bin $args --out "docs/results/$name" --force > "docs/results/$name.txt"
done < docs/results/commands.txt
# The time series are large and reproducible: keep only tables, JSON and figures in the repo.
rm -f docs/results/*/timeseries-*.csv
# The README quotes the tracking-error table of the paper's experiment: the block after the
# marker line, up to the closing fence, is replaced by that table.
table=$(awk '/^Tracking error/{on=1} /^Command over/{exit} on' docs/results/paper.txt)
awk -v table="$table" '
    fence == 1 && /^```/ { print table; print; fence = 2; next }
    fence == 1 { next }
    { print }
    /^<!-- from docs\/results\/paper.txt/ { getline; print; fence = 1 }
' README.md > README.md.tmp && mv README.md.tmp README.md
echo "wrote docs/results/{$(grep -v '^#' docs/results/commands.txt | awk 'NF{print $1}' | paste -sd,)}{.txt,/} and README.md's table"
