#!/usr/bin/env bash
# Mutation testing of the laws and measures, one module at a time (see README.md, Testing).
#
#   scripts/mutants.sh [MODULE...]      # control metrics rig trajectory model sim engine (default: all),
#                                       # or tune (tune/, ~490 mutants), tune-optimize (its optimizer, ~110)
#
# Each module is mutated with cargo-mutants (`cargo install cargo-mutants`) and tested by the
# test targets that exercise it, so that a mutant rebuilds a handful of test binaries instead
# of all of them. `--profile mutants` (Cargo.toml) builds quickly. Results go to
# $MUTANTS_OUT/MODULE/mutants.out (default target/mutants-out, outside version control); the
# dependencies are built once, in $MUTANTS_TARGET (default target/mutants-target), and shared
# by every module.
#
# The mutants are made in place in a copy of the working tree, $MUTANTS_SRC (default
# target/mutants-src, refreshed from the tree at each start, modification times kept), not in
# a fresh temporary copy per run: at a fixed path rustc's incremental cache of the mutated
# crate survives from one mutant and one run to the next, so a mutant costs an incremental
# rebuild (about 10 s here) instead of a full one. One run at a time per copy; for two at
# once give the second its own MUTANTS_SRC and MUTANTS_TARGET.
#
# $MUTANTS_FILE narrows a module to the files it names (cargo-mutants globs, relative to the
# crate's src/, e.g. "rig/friction.rs"), $MUTANTS_TESTS replaces the module's test targets
# (names of crates/*/tests/*.rs, "lib" for the unit tests), e.g. to test one file's mutants
# with the few targets that can see it.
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
out=$(realpath -m "${MUTANTS_OUT:-target/mutants-out}")
export CARGO_TARGET_DIR=$(realpath -m "${MUTANTS_TARGET:-target/mutants-target}")
src=$(realpath -m "${MUTANTS_SRC:-target/mutants-src}")
mkdir -p "$out" "$src"
# The copy: every tracked or untracked-but-not-ignored file, with its modification time, over
# the last copy (whose incremental state stays valid for the files that did not change).
git ls-files -z --cached --others --exclude-standard | tar -c --ignore-failed-read --null -T - -f - 2>/dev/null | tar -x -f - -C "$src"

lib=crates/fuzzytrack/src
targets() {
    local t
    for t in "$@"; do echo "--cargo-arg=--test=$t"; done
}

module() {
    local name=$1
    shift
    if [[ -n ${MUTANTS_TESTS:-} || -n ${MUTANTS_FILE:-} ]]; then
        local sel t f
        sel=$(module_default "$name")
        if [[ -n ${MUTANTS_FILE:-} ]]; then
            local crate
            crate=$(echo "$sel" | head -1 | awk '{print $2}')
            echo -n "-p $crate"
            for f in $MUTANTS_FILE; do echo -n " -f crates/$crate/src/$f"; done
            echo
        else
            echo "$sel" | head -1
        fi
        if [[ -n ${MUTANTS_TESTS:-} ]]; then
            for t in $MUTANTS_TESTS; do
                if [[ $t == lib ]]; then echo "--cargo-arg=--lib"; else echo "--cargo-arg=--test=$t"; fi
            done
        else
            echo "$sel" | tail -n +2
        fi
        return
    fi
    module_default "$name"
}

module_default() {
    local name=$1
    case $name in
    control) echo "-p fuzzytrack -f $lib/control/**"
        targets control_laws control_sign control_fuzzy_pd ;;
    metrics) echo "-p fuzzytrack -f $lib/metrics.rs"
        targets metrics_synthetic metrics_online ;;
    rig) echo "-p fuzzytrack -f $lib/rig/**"
        echo "--cargo-arg=--lib"
        targets rig_stages rig_physics sim_divergence sim_fast_path ;;
    trajectory) echo "-p fuzzytrack -f $lib/trajectory/**"
        echo "--cargo-arg=--lib"
        targets trajectory_boundaries control_sign ;;
    model) echo "-p fuzzytrack -f $lib/model/**"
        echo "--cargo-arg=--lib"
        targets dynamics_planar2 scenario_robots regressor_identities regressor_base_params \
            regressor_alloc $chain_tests ;;
    sim) echo "-p fuzzytrack -f $lib/sim/**"
        echo "--cargo-arg=--lib"
        targets sim_allocation sim_divergence sim_energy sim_step_halving sim_cancel sim_fast_path \
            runtime_allocation rig_physics control_sign sim_log sim_indefinite_mass ;;
    engine) echo "-p fuzzytrack-fis -f crates/fuzzytrack-fis/src/engine.rs"
        echo "--cargo-arg=--tests" ;;
    tune-optimize) echo "-p fuzzytrack -f $lib/tune/optimize.rs"
        targets tune_optimizer tune_closed_form ;;
    tune) echo "-p fuzzytrack -f $lib/tune/**"
        echo "--cargo-arg=--lib"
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
    (cd "$src" && nice -n 10 cargo mutants --in-place --profile mutants --minimum-test-timeout 120 \
        --output "$out/$name" $(module "$name" | tr '\n' ' ') "${names[@]}" ${MUTANTS_ARGS:-}) || true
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
    local name=$1 missed="$out/$name/mutants.out/missed.txt" args=()
    [[ -s $missed ]] || return 0
    while IFS= read -r re; do args+=(--re "$re"); done < <(escape < "$missed")
    # shellcheck disable=SC2046,SC2086
    (cd "$src" && nice -n 10 cargo mutants --in-place --profile mutants --minimum-test-timeout 300 \
        --output "$out/$name-confirm" $(module "$name" | head -1) \
        "${args[@]}" ${MUTANTS_ARGS:-}) || true
    echo "== $name, whole suite: $(wc -l < "$out/$name-confirm/mutants.out/missed.txt") missed"
}

if [[ ${1:-} == --confirm ]]; then
    shift
    for m in "${@:-control metrics rig trajectory model sim engine}"; do for n in $m; do confirm "$n"; done; done
else
    for m in "${@:-control metrics rig trajectory model sim engine}"; do for n in $m; do run "$n"; done; done
fi
