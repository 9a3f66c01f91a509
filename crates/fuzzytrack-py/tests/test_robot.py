"""Robot: Pinocchio's values for the built-in robots (read from the Rust test that holds them
with their provenance, crates/fuzzytrack/tests/chain_pinocchio.rs), physics invariants,
vectorised shapes and errors."""

import re

import numpy as np
import pytest

import fuzzytrack as ft

FIELDS = ["q", "qd", "qdd", "tau", "mass", "coriolis", "gravity", "rnea", "aba"]


def pinocchio_cases(root, const):
    text = (root / "crates/fuzzytrack/tests/chain_pinocchio.rs").read_text()
    body = text.split(f"const {const}: &[Case] = &[", 1)[1].split("\n];", 1)[0]
    cases = []
    for block in re.findall(r"Case \{(.*?)\}", body, flags=re.S):
        case = {}
        for name in FIELDS:
            m = re.search(rf"\b{name}: &\[([^\]]*)\]", block)
            case[name] = np.array([float(v) for v in m.group(1).split(",")])
        cases.append(case)
    assert cases, const
    return cases


@pytest.mark.parametrize("robot,const", [("panda", "PANDA"), ("planar3-vertical", "PLANAR3")])
def test_dynamics_match_pinocchio(root, robot, const):
    r = ft.Robot.builtin(robot)
    n = r.dof
    for c in pinocchio_cases(root, const):
        np.testing.assert_allclose(r.crba(c["q"]), c["mass"].reshape(n, n), rtol=0, atol=1e-12)
        np.testing.assert_allclose(r.coriolis(c["q"], c["qd"]), c["coriolis"].reshape(n, n), rtol=0, atol=1e-12)
        np.testing.assert_allclose(r.gravity(c["q"]), c["gravity"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(r.rnea(c["q"], c["qd"], c["qdd"]), c["rnea"], rtol=0, atol=1e-12)
        scale = max(1.0, np.abs(c["aba"]).max())
        np.testing.assert_allclose(r.aba(c["q"], c["qd"], c["tau"]), c["aba"], rtol=0, atol=1e-10 * scale)


def test_vectorised_over_a_trajectory_matches_one_by_one():
    r = ft.Robot.builtin("panda")
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-2, 2, size=(50, 7)) for _ in range(3))
    tau = r.rnea(q, qd, qdd)
    assert tau.shape == (50, 7) and tau.dtype == np.float64 and tau.flags.c_contiguous
    for k in (0, 17, 49):
        assert np.array_equal(tau[k], r.rnea(q[k], qd[k], qdd[k]))
    m = r.crba(q)
    assert m.shape == (50, 7, 7)
    # Inverse and forward dynamics invert each other; M is symmetric positive definite.
    np.testing.assert_allclose(r.aba(q, qd, tau), qdd, atol=1e-8)
    assert np.allclose(m, np.transpose(m, (0, 2, 1)), atol=1e-14)
    assert np.all(np.linalg.eigvalsh(m) > 0)
    # M qdd + bias = tau.
    np.testing.assert_allclose(np.einsum("kij,kj->ki", m, qdd) + r.bias(q, qd), tau, atol=1e-10)


def test_closed_form_and_urdf_of_the_paper_arm_agree():
    closed, urdf = ft.Robot.builtin("planar2"), ft.Robot.builtin("paper-2link")
    q = np.array([[0.3, -1.1], [2.0, 0.4]])
    qd = np.array([[0.5, 2.0], [-1.0, 0.1]])
    np.testing.assert_allclose(closed.crba(q), urdf.crba(q), atol=1e-12)
    np.testing.assert_allclose(closed.rnea(q, qd, qd), urdf.rnea(q, qd, qd), atol=1e-12)


def test_kinematics_of_the_paper_arm():
    r = ft.Robot.builtin("paper-2link")
    q = [0.3, 0.5]
    x = r.fk(q)
    assert x.shape == (4, 4) and np.allclose(x[3], [0, 0, 0, 1])
    j = r.jacobian(q)
    assert j.shape == (6, 2)
    # Planar arm: the angular rows are the z axis for both joints.
    np.testing.assert_allclose(j[:3], [[0, 0], [0, 0], [1, 1]], atol=1e-12)


def test_errors():
    with pytest.raises(ft.RobotError, match="no-such-robot: no such file, and no built-in robot"):
        ft.Robot.builtin("no-such-robot")
    r = ft.Robot.builtin("planar2")
    with pytest.raises(ft.ShapeError, match=r"expected \(2,\)"):
        r.crba([0.0, 0.0, 0.0])
    with pytest.raises(ft.ShapeError, match="samples"):
        r.rnea(np.zeros((3, 2)), np.zeros((4, 2)), np.zeros((3, 2)))
    with pytest.raises(ft.RobotError, match="closed form"):
        r.fk([0.0, 0.0])
