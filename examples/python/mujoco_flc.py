"""The paper's FLC (eq. 25) closing the loop on a MuJoCo model of its two-link arm, against
fuzzytrack's own simulation of the same set-up.

The set-up is examples/python/paper-textbook.toml: the arm of Table 2 as a textbook plant
(the command is the joint torque, exact sensors, no friction), the paper's reference (eq. 27),
initial error (10, -10) deg and FLC gains, a 1 ms control period with the command held over
each period. fuzzytrack integrates it with RK4 at 0.25 ms; MuJoCo runs robots/paper-2link.xml
(torque motors, RK4 at the same 0.25 ms step) under the same controller, called from Python
once per period with MuJoCo's joint state.

The two must agree to integration accuracy: the largest difference in joint angle over the
10 s is checked against the integration error of the step, estimated from a MuJoCo run at half
the step (RK4 is fourth order, so the error at h is about 16/15 of the change when h halves).

    python examples/python/mujoco_flc.py [--figure mujoco_flc.png]

Exits with status 1 if they do not agree.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import mujoco
import numpy as np

import fuzzytrack as ft

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def run_mujoco(model_path: pathlib.Path, ref: ft.RunResult, substeps: int, period: float):
    """Closes the loop: at each sample, MuJoCo's joint state goes to the FLC, the command is
    held as the motors' torque over the period (``substeps`` RK4 steps)."""
    model = mujoco.MjModel.from_xml_path(str(model_path))
    model.opt.timestep = period / substeps
    data = mujoco.MjData(model)
    data.qpos[:] = ref.q[0]
    data.qvel[:] = ref.qd[0]
    mujoco.mj_forward(model, data)
    flc = ft.Flc.paper()
    q_ref, qd_ref, qdd_ref, t = ref.q_ref, ref.qd_ref, ref.qdd_ref, ref.t
    q = np.empty_like(ref.q)
    command = np.empty_like(ref.command)
    for k in range(len(t)):
        q[k] = data.qpos
        command[k] = flc.update(q_ref[k], qd_ref[k], data.qpos, data.qvel, qdd_ref=qdd_ref[k], t=t[k], dt=period)
        data.ctrl[:] = command[k]
        for _ in range(substeps):
            mujoco.mj_step(model, data)
    return q, command


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--figure", type=pathlib.Path, help="write a PNG of both runs (needs matplotlib)")
    args = parser.parse_args()

    scenario = ft.Scenario.load(HERE / "paper-textbook.toml")
    ours = scenario.run("FLC")
    period = scenario.period
    substeps = 4  # the scenario's [sim] substeps
    model = ROOT / "robots" / "paper-2link.xml"

    q_mj, u_mj = run_mujoco(model, ours, substeps, period)
    q_half, _ = run_mujoco(model, ours, 2 * substeps, period)

    diff = np.abs(q_mj - ours.q).max()
    integration_error = (16.0 / 15.0) * np.abs(q_mj - q_half).max()
    tolerance = max(integration_error, 1e-9)
    du = np.abs(u_mj - ours.command).max()
    print(f"fuzzytrack: {ours.outcome}, {ours.samples} samples, RMS error from t = 2 s: "
          + ", ".join(f"{m['error']['rms_rad']:.4e}" for m in ours.metrics) + " rad")
    print(f"MuJoCo {mujoco.__version__}: RK4 at {period / substeps * 1e3:.3g} ms")
    print(f"largest |q_MuJoCo - q_fuzzytrack| = {diff:.3e} rad (joint angles, every sample of 10 s)")
    print(f"largest |u_MuJoCo - u_fuzzytrack| = {du:.3e} N m (commands)")
    print(f"integration error of the step, from MuJoCo at half the step: {integration_error:.3e} rad")
    ok = diff <= tolerance
    print("agree to integration accuracy" if ok else f"DISAGREE: {diff:.3e} > {tolerance:.3e} rad")

    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
        t = ours.t
        for j in range(2):
            ax[j].plot(t, np.degrees(ours.q_ref[:, j]), "k--", lw=1, label="reference")
            ax[j].plot(t, np.degrees(ours.q[:, j]), lw=2, label="fuzzytrack")
            ax[j].plot(t, np.degrees(q_mj[:, j]), lw=1, label="MuJoCo")
            ax[j].set_ylabel(f"q{j + 1} [deg]")
            ax[j].legend(loc="lower right")
        ax[2].semilogy(t, np.abs(q_mj - ours.q).max(axis=1) + 1e-18)
        ax[2].set_ylabel("max |q_MuJoCo - q_fuzzytrack| [rad]\n(1e-18 where equal)")
        ax[2].set_xlabel("t [s]")
        fig.suptitle("Paper's FLC on the two-link arm: fuzzytrack vs MuJoCo (textbook plant)")
        fig.tight_layout()
        fig.savefig(args.figure, dpi=110)
        print(f"figure written to {args.figure}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
