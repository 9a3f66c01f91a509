#!/usr/bin/env bash
# The Comedi DAQ backend (feature `comedi`): built and linked against Debian's comedilib,
# linted, and run on a simulated PCI-DAS6014 (crates/fuzzytrack/tests/daq_double: comedilib's
# functions over a card in memory, preloaded in front of the real libcomedi):
#   1. the backend's tests (tests/daq_comedi.rs: conversions, errors, lifecycle, faults, the
#      FLC closing the loop on the twin through the card);
#   2. `fuzzytrack control --rig comedi` end to end on the simulated card: a completed run
#      leaves the zero command on the DAC, SIGTERM leaves the safe command and exits 143
#      (a background job of a script ignores SIGINT);
#   3. the real libcomedi with no card: a clear error naming the device, exit 3, nothing
#      written;
#   4. a build without the feature: `--rig comedi` says how to get the backend, exit 2.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -e /usr/include/comedilib.h ]; then
    echo "== check-comedi: installing libcomedi-dev"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libcomedi-dev > /dev/null
fi
work=$(mktemp -d)
pid=""
trap '[ -n "$pid" ] && kill "$pid" 2> /dev/null; rm -rf "$work"' EXIT

cargo clippy -q -p fuzzytrack -p fuzzytrack-cli --features comedi --all-targets -- -D warnings
cargo test --release -q -p fuzzytrack --features comedi --test daq_comedi
cargo build --release -q -p fuzzytrack-cli --features comedi
bin="$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/fuzzytrack"
ldd "$bin" > "$work/ldd.txt"
grep -q libcomedi "$work/ldd.txt" || { echo "fuzzytrack is not linked against libcomedi"; exit 1; }
gcc -shared -fPIC -O1 -Wall -Wextra -Werror -o "$work/libcomedi_double.so" \
    crates/fuzzytrack/tests/daq_double/comedi_double.c
scenario=scenarios/paper-pcidas6014.toml
under_double() {
    COMEDI_DOUBLE_DEVICE=/dev/comedi0 COMEDI_DOUBLE_REPORT="$work/card.txt" \
        LD_PRELOAD="$work/libcomedi_double.so" "$@"
}

echo "== check-comedi: a completed run on the simulated card"
# The pots read mid-scale (q = 0) throughout: the arm does not move, the run completes.
under_double "$bin" control -c FLC "$scenario" --rig comedi --duration 0.5 --rt ignore \
    --out "$work/run" > /dev/null 2> "$work/run.txt" || { cat "$work/run.txt"; exit 1; }
# Every period read and written (a missed period writes nothing: the DAC holds), and at the
# end the zero command: 2 zeroing writes, 2 per cycle, 2 for the safe command; 0 V is 32768.
expected=$(python3 - "$work/run" << 'PY'
import json, sys
r = json.load(open(f"{sys.argv[1]}/results.json"))
assert r["rig"]["name"] == "comedi:/dev/comedi0", r["rig"]
run = r["controllers"][0]
assert run["outcome"]["status"] == "completed", run["outcome"]
t = r["timing"]
assert t["cycles"] + t["missed_periods"] == 500, t
assert run["samples"] == t["cycles"], (run["samples"], t["cycles"])
print(f"writes {2 + 2 * t['cycles'] + 2} out0 32768 out1 32768")
PY
)
grep -qx "$expected" "$work/card.txt" || { cat "$work/card.txt"; echo "expected: $expected"; exit 1; }

echo "== check-comedi: SIGTERM on the simulated card"
rm -f "$work/card.txt"
# Not through the function: a background function is a subshell, and $! would be the shell's.
COMEDI_DOUBLE_DEVICE=/dev/comedi0 COMEDI_DOUBLE_REPORT="$work/card.txt" \
    LD_PRELOAD="$work/libcomedi_double.so" \
    "$bin" control -c FLC "$scenario" --rig comedi --duration 60 --rt ignore \
    --out "$work/stopped" > /dev/null 2> "$work/stopped.txt" &
pid=$!
for _ in $(seq 600); do grep -qs "in real time" "$work/stopped.txt" && break; sleep 0.05; done
sleep 0.3
kill -TERM "$pid"
set +e
wait "$pid"
code=$?
set -e
pid=""
[ "$code" -eq 143 ] || { cat "$work/stopped.txt"; echo "expected exit 143, got $code"; exit 1; }
grep -q "out0 32768 out1 32768" "$work/card.txt" || { cat "$work/card.txt"; exit 1; }
python3 -c "import json,sys; o=json.load(open(sys.argv[1]))['controllers'][0]['outcome']; assert o['status']=='stopped', o" \
    "$work/stopped/results.json"

echo "== check-comedi: comedilib with no card"
set +e
"$bin" control -c FLC "$scenario" --rig comedi:/dev/comedi-absent --rt ignore \
    --out "$work/absent" 2> "$work/err.txt"
code=$?
set -e
cat "$work/err.txt"
[ "$code" -eq 3 ] || { echo "expected exit code 3, got $code"; exit 1; }
grep -q 'daq.device = "/dev/comedi-absent": cannot open it' "$work/err.txt"
[ ! -e "$work/absent" ] || { echo "an output folder was written for a run that never started"; exit 1; }

echo "== check-comedi: a build without the feature"
cargo build --release -q -p fuzzytrack-cli
set +e
"$bin" control -c FLC "$scenario" --rig comedi --rt ignore --no-files 2> "$work/err.txt"
code=$?
set -e
cat "$work/err.txt"
[ "$code" -eq 2 ] && grep -q "features comedi" "$work/err.txt"
echo "check-comedi: ok"
