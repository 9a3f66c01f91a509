"""Controllers: the laws against their equations written out in NumPy, the fuzzy PD on the
paper's rule base against the closed form, the scenario's controllers, state and errors."""

import numpy as np
import pytest

import fuzzytrack as ft

A_U, A_EP, A_EV = np.array([5.0, 5.0]), np.array([10.0, 9.0]), np.array([0.05, 0.045])


def errors(n=100_000, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-0.5, 0.5, size=(n, 2)), rng.uniform(-5, 5, size=(n, 2))


def test_flc_is_eq_25_with_the_actuator_sign():
    e, ed = errors()
    u = ft.Flc.paper()(e, ed)
    assert u.shape == e.shape and u.dtype == np.float64
    want = A_U * (np.tanh(2 * A_EP * e) + np.tanh(2 * A_EV * ed))
    np.testing.assert_allclose(u, want, rtol=0, atol=1e-13)
    assert np.all(np.abs(u) < 2 * A_U)


def test_gains_broadcast_and_validate():
    a = ft.Flc(a_u=5, a_ep=[10, 9], a_ev=[0.05, 0.045])
    e, ed = errors(10)
    assert np.array_equal(a(e, ed), ft.Flc.paper()(e, ed))
    with pytest.raises(ft.ParameterError, match=r"a_u\[1\] = -1: must not be negative"):
        ft.Flc(a_u=[5, -1], a_ep=[10, 9], a_ev=[0.05, 0.045])
    with pytest.raises(ft.ParameterError, match="kd"):
        ft.Pd(kp=[40, 30], kd=[0.01, 0.005, 1.0])


def test_pd_is_eq_31():
    e, ed = errors()
    u = ft.Pd(kp=[40, 30], kd=[0.01, 0.005])(e, ed)
    np.testing.assert_allclose(u, np.array([40, 30]) * e + np.array([0.01, 0.005]) * ed, rtol=1e-15, atol=1e-14)


def test_fuzzy_pd_on_the_paper_rule_base_is_the_flc(root):
    fis = ft.Fis.from_file(root / "fis" / "paper-4rule.fis")
    fpd = ft.FuzzyPd(fis, e_scale=A_EP, ed_scale=A_EV, output_scale=A_U, sign="paper")
    e, ed = errors(20_000)
    np.testing.assert_allclose(fpd(e, ed), ft.Flc.paper()(e, ed), rtol=0, atol=1e-12)


def test_update_sees_errors_as_q_ref_minus_q_meas():
    flc = ft.Flc.paper()
    u = flc.update(q_ref=[0.3, 0.1], qd_ref=[0.0, 0.2], q_meas=[0.1, 0.2], qd_est=[1.0, 0.0])
    e, ed = np.array([0.2, -0.1]), np.array([-1.0, 0.2])
    np.testing.assert_allclose(u, A_U * (np.tanh(2 * A_EP * e) + np.tanh(2 * A_EV * ed)), atol=1e-15)
    assert np.allclose(flc.internals()["V"], 0.5 * (e**2 + ed**2))


def test_ctc_is_eq_6_with_the_table_2_model():
    arm = ft.Robot.builtin("planar2")
    ctc = ft.Ctc(arm, kp=[8e6, 7e6], kv=[3, 2.5])
    q_ref, qd_ref, qdd_ref = np.array([0.2, 0.3]), np.array([0.1, -0.2]), np.array([0.5, 0.4])
    q, qd = np.array([0.19, 0.31]), np.array([0.2, -0.1])
    u = ctc.update(q_ref, qd_ref, q, qd, qdd_ref=qdd_ref)
    accel = qdd_ref + np.array([3, 2.5]) * (qd_ref - qd) + np.array([8e6, 7e6]) * (q_ref - q)
    np.testing.assert_allclose(u, arm.crba(q) @ accel + arm.bias(q, qd), rtol=1e-13)
    with pytest.raises(TypeError, match="use update"):
        ctc(np.zeros(2), np.zeros(2))


def test_smc_integrates_its_error_and_resets():
    smc = ft.Controller.from_scenario("paper", "SMC")
    args = dict(q_ref=[0.1, 0.1], qd_ref=[0.0, 0.0], q_meas=[0.0, 0.0], qd_est=[0.0, 0.0], dt=1e-3)
    first = smc.update(**args)
    second = smc.update(**args)
    assert not np.array_equal(first, second)  # the integral grew
    s = smc.internals()["s"]
    # s = ed + c1 e + c2 * (2 periods of e)
    np.testing.assert_allclose(s, np.array([0.3, 0.2]) * 0.1 + np.array([50, 40]) * 2e-3 * 0.1, atol=1e-15)
    smc.reset()
    assert np.array_equal(smc.update(**args), first)


def test_scenario_controllers_are_the_papers():
    e, ed = errors(1000)
    flc = ft.Controller.from_scenario("paper", "flc")
    assert flc.name == "FLC" and flc.dof == 2 and flc.stateless
    np.testing.assert_allclose(flc(e, ed), ft.Flc.paper()(e, ed), atol=0)
    with pytest.raises(ft.ScenarioError, match=r"no controller called LQR \(it has: PD, FLC, CTC, SMC\)"):
        ft.Controller.from_scenario("paper", "LQR")
    with pytest.raises(ft.ShapeError, match="controller drives 2 joints"):
        flc.update([0.0], [0.0], [0.0], [0.0])
