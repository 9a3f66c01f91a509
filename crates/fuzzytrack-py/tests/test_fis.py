"""Fis: MATLAB's documented tipper outputs, the paper's rule base against eq. (25) in closed
form, shapes, dtypes and errors."""

import numpy as np
import pytest

import fuzzytrack as ft


def test_tipper_reproduces_matlab_evalfis(root):
    # MATLAB's evalfis reference page (4 decimals): [2 1] -> 7.0169, [4 5] -> 14.4585,
    # [7 8] -> 20.3414; an older page: [4 9] -> 19.6810.
    fis = ft.Fis.from_file(root / "fis" / "tipper.fis")
    x = np.array([[2, 1], [4, 5], [7, 8], [4, 9]], dtype=float)
    tip = fis.eval(x)
    assert tip.shape == (4, 1) and tip.dtype == np.float64
    np.testing.assert_allclose(tip[:, 0], [7.0169, 14.4585, 20.3414, 19.6810], atol=5e-5)
    # One sample in, one sample out; lists are accepted.
    assert fis.eval([2, 1]).shape == (1,)
    assert fis.eval([2, 1])[0] == tip[0, 0]


def test_paper_rule_base_is_eq_25(root):
    # The four-rule system of Table 1, normalised: fis(x, y) = -[tanh(2x) + tanh(2y)].
    fis = ft.Fis.from_file(root / "fis" / "paper-4rule.fis")
    rng = np.random.default_rng(7)
    x = rng.uniform(-3, 3, size=(10_000, 2))
    got = fis.eval(x)[:, 0]
    want = -(np.tanh(2 * x[:, 0]) + np.tanh(2 * x[:, 1]))
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_toml_and_fis_round_trip(root):
    fis = ft.Fis.from_file(root / "fis" / "tipper.fis")
    again = ft.Fis.from_string(fis.to_fis(), format="fis")
    via_toml = ft.Fis.from_string(fis.to_toml(), format="toml")
    x = np.random.default_rng(1).uniform(0, 10, size=(50, 2))
    assert np.array_equal(fis.eval(x), again.eval(x))
    assert np.array_equal(fis.eval(x), via_toml.eval(x))
    assert fis.input_names == ["service", "food"] and fis.output_names == ["tip"]


def test_explain_names_terms_and_rules(root):
    fis = ft.Fis.from_file(root / "fis" / "tipper.fis")
    e = fis.explain([2.0, 1.0])
    assert set(e["memberships"]) == {"service", "food"}
    assert e["memberships"]["food"]["rancid"] == 1.0
    assert len(e["rules"]) == 3
    assert e["outputs"]["tip"] == fis.eval([2.0, 1.0])[0]
    assert e["rules"][0]["text"] == "If (service is poor) or (food is rancid) then (tip is cheap) (1)"


def test_errors_name_the_file_and_the_problem(root, tmp_path):
    with pytest.raises(ft.FisError, match="no/such.fis"):
        ft.Fis.from_file("no/such.fis")
    bad = tmp_path / "bad.fis"
    bad.write_text((root / "fis" / "tipper.fis").read_text().replace("[1.5 5]", "[0 5]"))
    with pytest.raises(ft.FisError) as err:
        ft.Fis.from_file(bad)
    assert "bad.fis" in str(err.value) and "sigma" in str(err.value)
    assert isinstance(err.value, ft.Error) and isinstance(err.value, ValueError)
    fis = ft.Fis.from_file(root / "fis" / "tipper.fis")
    with pytest.raises(ft.ShapeError, match=r"expected \(2,\)"):
        fis.eval([1.0, 2.0, 3.0])
