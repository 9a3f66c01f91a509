"""The paper's experiment from Python: the four controllers (PD, FLC, CTC, SMC) with the
paper's gains on the digital twin of its rig, the measures of eqs. (29)-(30) and figures laid
out like the paper's Figs. 6-12, with matplotlib.

    python examples/python/paper_experiment.py [--out results/python-paper] [--ideal]

The numbers are those of ``fuzzytrack compare`` (the same library code); ``results.json`` is
written next to the figures.
"""

from __future__ import annotations

import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fuzzytrack as ft  # noqa: E402


def tracking_figure(run: ft.RunResult, path: pathlib.Path) -> None:
    """Reference and actual angle of each joint, and the errors (Figs. 6-9)."""
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for j in range(run.dof):
        ax[j].plot(run.t, np.degrees(run.q_ref[:, j]), "k--", lw=1, label="desired")
        ax[j].plot(run.t, np.degrees(run.q[:, j]), lw=1.5, label="actual")
        ax[j].set_ylabel(f"joint {j + 1} [deg]")
        ax[j].legend(loc="lower right")
        ax[2].plot(run.t, run.e[:, j], lw=1, label=f"e{j + 1}")
    ax[2].set_ylabel("tracking error [rad]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend()
    fig.suptitle(f"{run.name}: desired and actual trajectories and tracking errors")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def bars(cmp: ft.Comparison, key: str, label: str, path: pathlib.Path) -> None:
    """One measure per controller and joint (Figs. 11-12)."""
    names = cmp.names
    values = np.array([[m["error"][key] for m in cmp[n].metrics] for n in names])
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(7, 4))
    for j in range(values.shape[1]):
        ax.bar(x + (j - 0.5) * 0.38, values[:, j], width=0.38, label=f"joint {j + 1}")
    ax.set_xticks(x, names)
    ax.set_ylabel(label)
    ax.set_yscale("log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/python-paper"))
    parser.add_argument("--ideal", action="store_true", help="the idealised rig (every imperfection off)")
    args = parser.parse_args()

    scenario = ft.Scenario.load("paper")
    if args.ideal:
        scenario = scenario.idealised()
    cmp = scenario.compare()
    args.out.mkdir(parents=True, exist_ok=True)

    print(f"{'controller':<10} {'joint':>5} {'RMS [rad]':>11} {'e_max [rad]':>12}  (from t = 2 s)")
    for run in cmp.runs:
        for m in run.metrics:
            print(f"{run.name:<10} {m['joint']:>5} {m['error']['rms_rad']:>11.4e} {m['error']['max_abs_rad']:>12.4e}")
        tracking_figure(run, args.out / f"tracking-{run.name}.png")

    smc = cmp["SMC"]
    fig, ax = plt.subplots(figsize=(8, 4))
    for j in range(smc.dof):
        ax.plot(smc.t, smc.internals["s"][:, j], lw=1, label=f"s{j + 1}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("s [rad/s]")
    ax.set_title("SMC sliding surfaces s = ed + c1 e + c2 ∫e (Fig. 10)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out / "sliding-surfaces.png", dpi=110)
    plt.close(fig)

    bars(cmp, "rms_rad", "RMS error [rad] (eq. 29)", args.out / "rms.png")
    bars(cmp, "max_abs_rad", "maximum error [rad] (eq. 30)", args.out / "emax.png")
    (args.out / "results.json").write_text(json.dumps(cmp.to_dict(), indent=2) + "\n")
    print(f"figures and results.json written to {args.out}")


if __name__ == "__main__":
    main()
