#!/usr/bin/env python3
"""The tables of docs/fair-comparison.md, from the tune folders that
scripts/make-fair-comparison.sh writes (tune.json, holdout/summary.json).

    python3 scripts/fair_tables.py docs/results/fair > docs/results/fair/tables.md
"""
import json
import math
import os
import sys

CASES = [
    ("twin-nominal-tv1000", "twin, nominal, max(tv) <= 1000 V"),
    ("twin-nominal", "twin, nominal, no constraint"),
    ("ideal-nominal-tv1000", "ideal rig, nominal, max(tv) <= 1000 V"),
    ("twin-robust-tv1000-k16", "twin, robust over 16 trials (PD and FLC), max(tv) <= 1000 V on every trial"),
    ("twin-robust-tv1000", "twin, robust over 4 trials, max(tv) <= 1000 V on every trial"),
    ("ideal-robust-tv1000", "ideal rig, robust over 4 trials, max(tv) <= 1000 V on every trial"),
]


def num(x, digits=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.{digits}g}"


def score(s):
    if s["status"] == "feasible":
        return num(s["objective"])
    if s["status"] == "infeasible":
        return f"{num(s['objective'])} (infeasible)"
    return s["status"]


def tune_table(case, title, t, optimizer):
    out = [f"### {title} (`{case}`)", ""]
    if t["optimizer"] != optimizer:
        out += [f"Optimizer: {t['optimizer']}.", ""]
    if t["cases_per_evaluation"] > 1:
        out += [f"Objective: the {t['statistic']} over {t['cases']} of the robustness study.", ""]
    out.append(
        "| controller | sum RMS [rad], paper's gains | sum RMS [rad], tuned | tuned / paper "
        "| max TV [V], paper / tuned | tuned gains (paper's) | at a bound |"
    )
    out.append("|---|---|---|---|---|---|---|")
    for c in t["controllers"]:
        given, tuned = c["scenario_gains"], c["tuned"]
        ratio = "–"
        if given["status"] == "feasible" and tuned["status"] == "feasible":
            ratio = f"{tuned['objective'] / given['objective']:.3f}"
        tv = "–"
        if t["constraints"]:
            tv = f"{num(given['constraints'][0], 3)} / {num(tuned['constraints'][0], 3)}"
        gains = ", ".join(f"{g['name']} = {num(g['tuned'], 3)} ({num(g['start'], 3)})" for g in c["gains"])
        bound = ", ".join(
            f"{g['name']} {'low' if abs(g['tuned'] - g['low']) < abs(g['tuned'] - g['high']) else 'high'}"
            for g in c["gains"]
            if g["at_bound"]
        ) or "none"
        out.append(
            f"| {c['name']} | {score(given)} | {score(tuned)} | {ratio} | {tv} | {gains} | {bound} |"
        )
    out.append("")
    return out


def holdout_table(s, names):
    out = [
        f"Hold-out: {s['trials']} fresh trials of the robustness study (seed {s['seed']}), "
        "every controller on every trial; RMS error of the true angle per joint [deg], median "
        "(5 %–95 %), and failures (diverged or maximum error over 15°):",
        "",
        "| controller | joint 1 | joint 2 | failed |",
        "|---|---|---|---|",
    ]
    for c in s["controllers"]:
        label = c["name"]
        if label not in names and not label.endswith("-given"):
            label += " (paper's gains, not tuned in this case)"
        cells = []
        for j in c["joints"]:
            r = j["rms_rad"]
            cells.append(
                f"{math.degrees(r['median']):.3f} ({math.degrees(r['p5']):.3f}–{math.degrees(r['p95']):.3f})"
            )
        out.append(f"| {label} | {' | '.join(cells)} | {c['failed']} of {c['runs']} |")
    out.append("")
    pairs = [("FLC", "PD"), ("CTC", "FLC"), ("CTC", "PD"), ("SMC", "PD"), ("FLC-given", "PD-given")]
    pairs = [(a, b) for a, b in pairs if a.removesuffix("-given") in names and b.removesuffix("-given") in names]
    pairs += [(n, f"{n}-given") for n in names]
    rows = []
    for a, b in pairs:
        for c in s["comparisons"]:
            if c["metric"] != "rms_rad":
                continue
            if (c["a"], c["b"]) == (a, b):
                w, lo, hi = c["win_rate_a"], *c["win_rate_a_ci95"]
                md = math.degrees(c["median_difference"])
            elif (c["a"], c["b"]) == (b, a):
                w, lo, hi = 1 - c["win_rate_a"], 1 - c["win_rate_a_ci95"][1], 1 - c["win_rate_a_ci95"][0]
                md = -math.degrees(c["median_difference"])
            else:
                continue
            rows.append(
                f"| {a} | {b} | {c['joint']} | {100 * w:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}] "
                f"| {md:+.3f} | {c['wilcoxon']['p_value']:.1e} |"
            )
    if rows:
        out += [
            "| A | B | joint | A's RMS smaller in [95 % CI] | median A − B [deg] | Wilcoxon p |",
            "|---|---|---|---|---|---|",
            *rows,
            "",
        ]
    return out


def budget_table(root):
    """How far from converged 500 evaluations are: the same case at the larger budget."""
    small = os.path.join(root, "twin-nominal-tv1000", "tune.json")
    bigs = sorted(d for d in os.listdir(root) if d.startswith("twin-nominal-tv1000-b"))
    if not os.path.exists(small) or not bigs:
        return []
    big = os.path.join(root, bigs[0], "tune.json")
    if not os.path.exists(big):
        return []
    s, b = json.load(open(small)), json.load(open(big))
    out = [
        f"### Budget {s['budget']} against budget {b['budget']} (twin, nominal, max(tv) <= 1000 V)",
        "",
        f"The same case, optimizer, split and seed with {b['budget']} evaluations per controller "
        f"(`{bigs[0]}`). Gap: how far the {s['budget']}-evaluation result lies above the "
        f"{b['budget']}-evaluation one (negative: the smaller budget found the better point).",
        "",
        f"| controller | gains | sum RMS [rad], budget {s['budget']} | budget {b['budget']} | gap |",
        "|---|---|---|---|---|",
    ]
    for cs, cb in zip(s["controllers"], b["controllers"]):
        ts, tb = cs["tuned"], cb["tuned"]
        gap = "–"
        if ts["status"] == "feasible" and tb["status"] == "feasible":
            gap = f"{100 * (ts['objective'] / tb['objective'] - 1):+.1f} %"
        out.append(f"| {cs['name']} | {len(cs['gains'])} | {score(ts)} | {score(tb)} | {gap} |")
    out.append("")
    return out


def main():
    root = sys.argv[1]
    out = []
    first = None
    for case, _ in CASES:
        p = os.path.join(root, case, "tune.json")
        if os.path.exists(p):
            first = json.load(open(p))
            break
    for case, title in CASES:
        path = os.path.join(root, case, "tune.json")
        if not os.path.exists(path):
            continue
        t = json.load(open(path))
        out += tune_table(case, title, t, first["optimizer"])
        h = os.path.join(root, case, "holdout", "summary.json")
        if os.path.exists(h):
            out += holdout_table(json.load(open(h)), [c["name"] for c in t["controllers"]])
    out += budget_table(root)
    if first:
        out.insert(
            0,
            f"Every case: {first['budget']} evaluations per controller, {first['optimizer']} "
            "(unless the case says otherwise), "
            f"seed {first['seed']}; objective `{first['objective']}` (eq. 29 summed over the two "
            "joints, from t = 2 s). TV: total variation of the command over 2–10 s, the larger "
            "joint. Tuned / paper < 1: the tune improved on the paper's gains.\n",
        )
    print("\n".join(out))


main()
