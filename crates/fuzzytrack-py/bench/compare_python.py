"""Benchmark (not a test): fuzzytrack from Python against the Python fuzzy libraries and NumPy,
on the same machine, the same inputs.

1. The paper's four-rule system (fis/paper-4rule.fis: Gaussian memberships, product AND,
   singleton outputs, weighted average) evaluated at 1e5 points: ``Fis.eval`` on the whole
   array; simpful (the same Sugeno system, AND_PRODUCT) and scikit-fuzzy (its control API has
   no Sugeno systems: the nearest Mamdani form, singletons as narrow triangles, centroid) one
   point at a time, as they are used, on a subset of the points (they are too slow for all
   1e5), timed per point.
2. The closed-form FLC ``Flc.paper()(e, ed)`` on 1e6 two-joint samples against the NumPy
   expression of eq. (25).

    pip install simpful scikit-fuzzy
    python crates/fuzzytrack-py/bench/compare_python.py [--simpful-points 2000] [--skfuzzy-points 200]

Prints a Markdown table; timings are the best of several repeats, wall-clock.
"""

from __future__ import annotations

import argparse
import pathlib
import platform
import time
from importlib.metadata import version

import numpy as np

import fuzzytrack as ft

ROOT = pathlib.Path(__file__).resolve().parents[3]


def best(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def simpful_system():
    import simpful as sf

    s = sf.FuzzySystem(operators=["AND_PRODUCT"], show_banner=False, verbose=False)
    sigma = 1 / np.sqrt(2)
    for name in ("e", "ed"):
        s.add_linguistic_variable(
            name,
            sf.LinguisticVariable(
                [sf.GaussianFuzzySet(mu=-1, sigma=sigma, term="N"), sf.GaussianFuzzySet(mu=1, sigma=sigma, term="P")],
                universe_of_discourse=[-10, 10],
            ),
        )
    s.set_crisp_output_value("N", -2.0)
    s.set_crisp_output_value("Z", 0.0)
    s.set_crisp_output_value("P", 2.0)
    s.add_rules([
        "IF (e IS P) AND (ed IS P) THEN (u IS N)",
        "IF (e IS P) AND (ed IS N) THEN (u IS Z)",
        "IF (e IS N) AND (ed IS P) THEN (u IS Z)",
        "IF (e IS N) AND (ed IS N) THEN (u IS P)",
    ])
    return s


def simpful_eval(s, x: np.ndarray) -> np.ndarray:
    out = np.empty(len(x))
    for k, (a, b) in enumerate(x):
        s.set_variable("e", a)
        s.set_variable("ed", b)
        out[k] = s.Sugeno_inference(["u"])["u"]
    return out


def skfuzzy_system():
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    universe = np.linspace(-10, 10, 2001)
    e = ctrl.Antecedent(universe, "e")
    ed = ctrl.Antecedent(universe, "ed")
    u = ctrl.Consequent(np.linspace(-2.2, 2.2, 441), "u")
    for v in (e, ed):
        v["N"] = fuzz.gaussmf(v.universe, -1, 1 / np.sqrt(2))
        v["P"] = fuzz.gaussmf(v.universe, 1, 1 / np.sqrt(2))
    for term, c in (("N", -2.0), ("Z", 0.0), ("P", 2.0)):
        u[term] = fuzz.trimf(u.universe, [c - 0.01, c, c + 0.01])
    u.defuzzify_method = "centroid"
    rules = [
        ctrl.Rule(e["P"] & ed["P"], u["N"]),
        ctrl.Rule(e["P"] & ed["N"], u["Z"]),
        ctrl.Rule(e["N"] & ed["P"], u["Z"]),
        ctrl.Rule(e["N"] & ed["N"], u["P"]),
    ]
    system = ctrl.ControlSystem(rules)
    return ctrl.ControlSystemSimulation(system, cache=False)


def skfuzzy_eval(sim, x: np.ndarray) -> np.ndarray:
    out = np.empty(len(x))
    for k, (a, b) in enumerate(x):
        sim.input["e"] = a
        sim.input["ed"] = b
        sim.compute()
        out[k] = sim.output["u"]
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--points", type=int, default=100_000)
    p.add_argument("--simpful-points", type=int, default=2_000)
    p.add_argument("--skfuzzy-points", type=int, default=200)
    p.add_argument("--flc-samples", type=int, default=1_000_000)
    p.add_argument("--repeat", type=int, default=5)
    a = p.parse_args()

    rng = np.random.default_rng(20261214)
    x = rng.uniform(-3, 3, size=(a.points, 2))
    fis = ft.Fis.from_file(ROOT / "fis" / "paper-4rule.fis")
    t_ft = best(lambda: fis.eval(x), a.repeat) / a.points
    y_ft = fis.eval(x)[:, 0]
    rows = [("fuzzytrack `Fis.eval`, 1e5 points in one call", t_ft, 0.0)]

    try:
        s = simpful_system()
        xs = x[: a.simpful_points]
        t_sf = best(lambda: simpful_eval(s, xs), max(1, a.repeat // 2)) / len(xs)
        err = np.abs(simpful_eval(s, xs) - y_ft[: len(xs)]).max()
        rows.append((f"simpful {version('simpful')}, one point at a time ({len(xs)} points)", t_sf, err))
    except ImportError:
        print("simpful not installed: skipped")
    try:
        sim = skfuzzy_system()
        xk = x[: a.skfuzzy_points]
        t_sk = best(lambda: skfuzzy_eval(sim, xk), 1) / len(xk)
        err = np.abs(skfuzzy_eval(sim, xk) - y_ft[: len(xk)]).max()
        rows.append((f"scikit-fuzzy {version('scikit-fuzzy')} (Mamdani stand-in), one point at a time ({len(xk)} points)", t_sk, err))
    except ImportError:
        print("scikit-fuzzy not installed: skipped")

    print(f"\nPython {platform.python_version()}, NumPy {np.__version__}, fuzzytrack {ft.__version__}, {platform.machine()}\n")
    print("| the paper's four rules | per point | fuzzytrack is | max difference from fuzzytrack |")
    print("|---|---|---|---|")
    for name, t, err in rows:
        ratio = "1" if t == t_ft else f"{t / t_ft:,.0f}x faster"
        print(f"| {name} | {t * 1e9:,.0f} ns | {ratio} | {err:.1e} |")

    n = a.flc_samples
    e = rng.uniform(-0.5, 0.5, size=(n, 2))
    ed = rng.uniform(-5, 5, size=(n, 2))
    flc = ft.Flc.paper()
    a_u, a_ep, a_ev = np.array([5.0, 5.0]), np.array([10.0, 9.0]), np.array([0.05, 0.045])
    t_flc = best(lambda: flc(e, ed), a.repeat)
    t_np = best(lambda: a_u * (np.tanh(2 * a_ep * e) + np.tanh(2 * a_ev * ed)), a.repeat)
    diff = np.abs(flc(e, ed) - a_u * (np.tanh(2 * a_ep * e) + np.tanh(2 * a_ev * ed))).max()
    print("\n| eq. (25) on 1e6 two-joint samples | time | per sample | max difference |")
    print("|---|---|---|---|")
    print(f"| fuzzytrack `Flc.paper()(e, ed)` | {t_flc * 1e3:.1f} ms | {t_flc / n * 1e9:.1f} ns | |")
    print(f"| NumPy `a_u * (tanh(2 a_ep e) + tanh(2 a_ev ed))` | {t_np * 1e3:.1f} ms | {t_np / n * 1e9:.1f} ns | {diff:.1e} |")
    print(f"\nratio NumPy / fuzzytrack: {t_np / t_flc:.2f}")


if __name__ == "__main__":
    main()
