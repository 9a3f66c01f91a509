#!/usr/bin/env bash
# Mutation testing of the laws and measures, one module at a time (see README.md, Testing).
#
#   scripts/mutants.sh [MODULE...]      # control metrics rig trajectory model sim engine (default: all),
#                                       # or tune (tune/, ~490 mutants), tune-optimize (its optimizer, ~110)
#
# Each module is mutated with cargo-mutants (`cargo install cargo-mutants`) and tested by the
# test targets that exercise it, so that a mutant rebuilds a handful of test binaries instead
# of all of them. `--profile mutants` (Cargo.toml) builds quickly; `--jobs 1` leaves a core
# free on a 2-core machine. Results go to $MUTANTS_OUT/MODULE/mutants.out (default
# target/mutants-out, outside version control); the dependencies are built once, in
# $MUTANTS_TARGET (default target/mutants-target), and shared by every module.
#
# Then `scripts/mutants.sh --confirm` reruns every mutant that a module's filtered tests missed
# against the whole test suite of its crate, so that a mutant counts as missed only if no test
# at all catches it. docs/mutants.md lists each survivor with the reason it is equivalent.
#
# $MUTANTS_NAMES names a file of mutants (one `cargo mutants --list` line each) to test only
# those. $MUTANTS_ARGS is passed on to cargo-mutants, e.g. "--shard 0/8 --sharding round-robin" to
# test every eighth mutant of a large module, or "--baseline=skip --timeout 180" after a green
# `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
chain_tests=$(for f in crates/fuzzytrack/tests/chain_*.rs; do basename "$f" .rs; done)
# The file globs below are cargo-mutants', not the shell's.
set -f
out=${MUTANTS_OUT:-target/mutants-out}
export CARGO_TARGET_DIR=${MUTANTS_TARGET:-$PWD/target/mutants-target}
mkdir -p "$out"

lib=crates/fuzzytrack/src
targets() {
    local t
    for t in "$@"; do echo "--cargo-arg=--test=$t"; done
}

module() {
    local name=$1
    shift
    case $name in
    control) echo "-p fuzzytrack -f $lib/control/**"
        targets control_laws control_sign control_fuzzy_pd ;;
    metrics) echo "-p fuzzytrack -f $lib/metrics.rs"
        targets metrics_synthetic ;;
    rig) echo "-p fuzzytrack -f $lib/rig/** --cargo-arg=--lib"
        targets rig_stages rig_physics sim_divergence sim_fast_path ;;
    trajectory) echo "-p fuzzytrack -f $lib/trajectory/** --cargo-arg=--lib"
        targets trajectory_boundaries control_sign ;;
    model) echo "-p fuzzytrack -f $lib/model/** --cargo-arg=--lib"
        targets dynamics_planar2 scenario_robots regressor_identities regressor_base_params \
            regressor_alloc $chain_tests ;;
    sim) echo "-p fuzzytrack -f $lib/sim/** --cargo-arg=--lib"
        targets sim_allocation sim_divergence sim_energy sim_step_halving sim_cancel sim_fast_path \
            runtime_allocation rig_physics control_sign sim_log sim_indefinite_mass ;;
    engine) echo "-p fuzzytrack-fis -f crates/fuzzytrack-fis/src/engine.rs --cargo-arg=--tests" ;;
    tune-optimize) echo "-p fuzzytrack -f $lib/tune/optimize.rs"
        targets tune_optimizer tune_closed_form ;;
    tune) echo "-p fuzzytrack -f $lib/tune/** --cargo-arg=--lib"
        targets tune_optimizer tune_closed_form ;;
    *) echo "unknown module $name" >&2; exit 2 ;;
    esac
}

run() {
    local name=$1 names=()
    # $MUTANTS_NAMES: a file of mutant names (as `cargo mutants --list` prints them) to test
    # only those, e.g. the part of a shard that an earlier run did not reach.
    if [[ -n ${MUTANTS_NAMES:-} ]]; then
        while IFS= read -r re; do names+=(--re "$re"); done < <(escape < "$MUTANTS_NAMES")
    fi
    # shellcheck disable=SC2046,SC2086
    nice -n 10 cargo mutants --profile mutants --jobs 1 --minimum-test-timeout 120 \
        --output "$out/$name" $(module "$name" | tr '\n' ' ') "${names[@]}" ${MUTANTS_ARGS:-} || true
    echo "== $name: $(wc -l < "$out/$name/mutants.out/caught.txt") caught," \
        "$(wc -l < "$out/$name/mutants.out/missed.txt") missed," \
        "$(wc -l < "$out/$name/mutants.out/timeout.txt") timeout," \
        "$(wc -l < "$out/$name/mutants.out/unviable.txt") unviable"
}

# Escapes a mutant's name for cargo-mutants' --re (Rust regex syntax).
escape() {
    sed -e 's/[][\\.+*?(){}|^$]/\\&/g' -e 's/^/^/' -e 's/$/$/'
}

confirm() {
    local name=$1 missed="$out/$name/mutants.out/missed.txt" args=() pkg
    [[ -s $missed ]] || return 0
    pkg=fuzzytrack
    [[ $name == engine ]] && pkg=fuzzytrack-fis
    while IFS= read -r re; do args+=(--re "$re"); done < <(escape < "$missed")
    # shellcheck disable=SC2046,SC2086
    nice -n 10 cargo mutants --profile mutants --jobs 1 --minimum-test-timeout 300 \
        --output "$out/$name-confirm" -p "$pkg" $(module "$name" | head -1 | cut -d' ' -f3-4) \
        "${args[@]}" ${MUTANTS_ARGS:-} || true
    echo "== $name, whole suite: $(wc -l < "$out/$name-confirm/mutants.out/missed.txt") missed"
}

if [[ ${1:-} == --confirm ]]; then
    shift
    for m in "${@:-control metrics rig trajectory model sim engine}"; do for n in $m; do confirm "$n"; done; done
else
    for m in "${@:-control metrics rig trajectory model sim engine}"; do for n in $m; do run "$n"; done; done
fi
