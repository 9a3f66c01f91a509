"""Scenario: the numbers of the command line's results.json exactly, time series shapes and
dtypes, the same error messages, a controller built in Python in the scenario's loop."""

import json

import numpy as np
import pytest

import fuzzytrack as ft
from conftest import run_cli


@pytest.fixture(scope="module")
def paper():
    return ft.Scenario.load("paper").compare()


def test_compare_is_the_clis_results_json(cli, paper):
    want = json.loads(run_cli(cli, "compare", "paper", "--json", "--no-files").stdout)
    assert paper.to_dict() == want  # every key, every number, bit for bit


def test_ideal_compare_is_the_clis(cli):
    want = json.loads(run_cli(cli, "compare", "paper", "--ideal", "--json", "--no-files").stdout)
    got = ft.Scenario.load("paper").idealised().compare().to_dict()
    assert got["scenario"]["plant"] == "ideal"
    assert got == want


def test_run_one_controller_is_the_clis(cli):
    want = json.loads(run_cli(cli, "run", "--controller", "SMC", "paper", "--json", "--no-files").stdout)
    r = ft.Scenario.load("paper").run("SMC")
    assert r.to_dict() == want["controllers"][0]
    assert r.metrics == want["controllers"][0]["joints"]


def test_time_series_are_time_major_float64(paper):
    flc = paper["FLC"]
    n = 10_000  # 10 s at 1 ms: samples at t = 0, ..., 9.999 s
    assert flc.t.shape == (n,) and flc.t.dtype == np.float64
    for name in flc.channels:
        a = flc.series(name)
        assert a.shape == (n, 2) and a.dtype == np.float64 and a.flags.c_contiguous, name
    assert np.array_equal(flc.e, flc.q_ref - flc.q)
    assert flc.internals["V"].shape == (n, 2)
    assert paper["SMC"].internals["s"].shape == (n, 2)
    # The measure of eq. (29) from the arrays, over t >= 2 s, is the reported one.
    w = flc.t >= 2.0 - 1e-12
    rms = np.sqrt(np.mean(flc.e[w] ** 2, axis=0))
    np.testing.assert_allclose(rms, [m["error"]["rms_rad"] for m in flc.metrics], rtol=1e-12)


def test_a_python_built_controller_runs_in_the_loop():
    s = ft.Scenario.load("paper")
    mine = ft.Flc(a_u=5, a_ep=[10, 9], a_ev=[0.05, 0.045])
    assert mine.name == "FLC"
    assert s.run(mine).to_dict() == s.run("FLC").to_dict() | {"name": "FLC"}
    with pytest.raises(ft.ShapeError, match="drives 1 joints"):
        s.run(ft.Flc(5, 10, 0.05))


def test_errors_are_the_clis_messages(cli, root, tmp_path):
    text = (root / "scenarios" / "paper.toml").read_text().replace("resistance = ", "resistance = -", 1)
    bad = tmp_path / "mine.toml"
    bad.write_text(text)
    out = run_cli(cli, "scenario", "check", str(bad), check=False)
    assert out.returncode == 2
    message = out.stderr.strip().removeprefix("error: ")
    with pytest.raises(ft.ScenarioError) as err:
        ft.Scenario.load(bad)
    assert str(err.value) == message
    assert "must be positive" in message
    with pytest.raises(ft.ScenarioError) as err:
        ft.Scenario.from_toml(text, origin=str(bad))
    assert str(err.value) == message
    out = run_cli(cli, "compare", "no-such-scenario", check=False)
    with pytest.raises(ft.ScenarioError) as err:
        ft.Scenario.load("no-such-scenario")
    assert str(err.value) == out.stderr.strip().removeprefix("error: ")
    with pytest.raises(ft.ScenarioError, match="name the controller"):
        ft.Scenario.load("paper").run()


def test_to_pandas(paper):
    pd = pytest.importorskip("pandas")
    df = paper["FLC"].to_pandas()
    assert list(df.columns[:3]) == ["t_s", "q_ref_1_rad", "q_ref_2_rad"]
    assert len(df) == 10_000
    m = paper.to_pandas()
    assert isinstance(m, pd.DataFrame) and len(m) == 8
    assert m.loc[(m.controller == "CTC") & (m.joint == 2), "rms_rad"].item() == paper["CTC"].metrics[1]["error"]["rms_rad"]
