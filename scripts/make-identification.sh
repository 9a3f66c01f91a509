#!/usr/bin/env bash
# Regenerates docs/results/identification/: the worked example of docs/identification.md.
#
# A "lab rig" stands in for the real one: the paper's twin with other values at five of the
# keys that scenarios/paper.toml marks [assumed], and at static friction (what a lab might
# measure). fuzzytrack then does what its user would do on a real rig:
#   1. designs an exciting trajectory from the assumed model (fuzzytrack excite paper);
#   2. runs it on the "lab rig" with the PD controller (the "experiment": 60 s, sensor noise,
#      ADC quantisation), and the paper's own experiment with the FLC as a held-out log;
#   3. identifies the six values from the experiment, starting from the assumed ones, and
#      validates on the held-out log (fuzzytrack identify ... --apply-to paper);
#   4. reruns the paper's comparison on the assumed, the identified and the true rig.
# Raw logs and folders stay in results/identification/; the report, the identified scenario,
# the figures (SVG) and the comparison tables are copied into docs/.
#
#   scripts/make-identification.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
    cargo build --release -p fuzzytrack-cli
    BIN=${CARGO_TARGET_DIR:-target}/release/fuzzytrack
fi
W=results/identification
OUT=docs/results/identification
mkdir -p "$W" "$OUT"

# The lab rig's values at the assumed keys (the truth the logs should reveal).
lab() {
    sed -e 's/^gain = 2.4                  # \[V\/V\] \[assumed\]/gain = 2.25                 # [V\/V] [lab]/' \
        -e 's/^rotor_inertia = 2.0e-7      # \[kg m^2\] \[assumed\]/rotor_inertia = 2.6e-7      # [kg m^2] [lab]/' \
        -e 's/^coulomb = 0.10              # \[N m\]/coulomb = 0.13              # [N m] [lab]/' \
        -e 's/^static = 0.12               # \[N m\]/static = 0.16               # [N m] [lab]/' \
        -e 's/^sensor = { offset_volts = 0.0045 }/sensor = { offset_volts = 0.0031 }/' \
        -e 's/^sensor = { offset_volts = -0.0045 }/sensor = { offset_volts = -0.0062 }/' "$1"
}
lab scenarios/paper.toml >"$W/lab-rig.toml"
for key in "gain = 2.25" "rotor_inertia = 2.6e-7" "coulomb = 0.13" "static = 0.16" \
    "offset_volts = 0.0031" "offset_volts = -0.0062"; do
    grep -q "$key" "$W/lab-rig.toml" || { echo "lab rig: $key not set" >&2; exit 1; }
done

# 1. The excitation, from the assumed model: 5 harmonics at 0.1 Hz, six periods (60 s).
"$BIN" excite paper --periods 6 --out "$W/excite.toml" --force --json >"$W/excite.json"
lab "$W/excite.toml" >"$W/lab-excite.toml"

# 2. The experiment and the held-out run on the lab rig.
"$BIN" run "$W/lab-excite.toml" -c PD --out "$W/experiment" --force >/dev/null
"$BIN" run "$W/lab-rig.toml" -c FLC --out "$W/held-out" --force >/dev/null

# 3. Identification from the assumed values (timed: the issue's 60 s log).
TIME=()
if [ -x /usr/bin/time ]; then TIME=(/usr/bin/time -f "%e s wall, %U s user" -o "$W/identify-time.txt"); fi
"${TIME[@]}" "$BIN" identify "$W/experiment/timeseries-PD.csv" --scenario "$W/excite.toml" \
    --params rig.all.drive.gain rig.all.motor.rotor_inertia rig.all.friction.coulomb \
    rig.all.friction.static 'rig.joint[0].sensor.offset_volts' 'rig.joint[1].sensor.offset_volts' \
    --validate "$W/held-out/timeseries-FLC.csv" --validate-scenario paper \
    --apply-to paper --out "$W/identified" --force >/dev/null

# A parameter the logs cannot pin down, on purpose: the gear's contact stiffness (the rig has
# no backlash) next to the drive gain.
"$BIN" identify "$W/experiment/timeseries-PD.csv" --scenario "$W/excite.toml" \
    --params rig.all.drive.gain 'rig.joint[0].gear.stiffness' --no-inertial --no-figures \
    --out "$W/unidentifiable" --force >/dev/null

# 4. The paper's comparison on the assumed, identified and lab rigs.
for rig in assumed identified lab; do
    case $rig in
        assumed) s=paper ;;
        identified) s=$W/identified/identified.toml ;;
        lab) s=$W/lab-rig.toml ;;
    esac
    "$BIN" compare "$s" --out "$W/compare-$rig" --force --no-figures --json >"$W/compare-$rig.json"
done

rm -rf "$OUT"
mkdir -p "$OUT/figures"
cp "$W/identified/report.md" "$W/identified/report.json" "$W/identified/identified.toml" "$OUT/"
cp "$W/identified/figures/"*.svg "$OUT/figures/"
cp "$W/unidentifiable/report.md" "$OUT/unidentifiable.md"
[ -f "$W/identify-time.txt" ] && cp "$W/identify-time.txt" "$OUT/identify-time.txt"
head -n 8 "$W/excite.toml" >"$OUT/excite-header.txt"
python3 - "$W" >"$OUT/compare.md" <<'PY'
import json, sys
w = sys.argv[1]
rows = {}
for rig in ["assumed", "identified", "lab"]:
    with open(f"{w}/compare-{rig}.json") as f:
        d = json.load(f)
    for c in d["controllers"]:
        rows.setdefault(c["name"], {})[rig] = [
            (j["error"]["rms_rad"], j["error"]["max_abs_rad"]) for j in c["joints"]
        ]
print("| controller | joint | RMS assumed [deg] | RMS identified [deg] | RMS lab rig [deg] | max assumed [deg] | max identified [deg] | max lab rig [deg] |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
import math
for name, r in rows.items():
    for j in range(len(r["assumed"])):
        cells = [f"{math.degrees(r[k][j][0]):.4f}" for k in ["assumed", "identified", "lab"]]
        cells += [f"{math.degrees(r[k][j][1]):.4f}" for k in ["assumed", "identified", "lab"]]
        print(f"| {name} | {j + 1} | " + " | ".join(cells) + " |")
PY
echo "wrote $OUT"
