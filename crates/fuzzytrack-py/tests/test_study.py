"""Study: the same rows and statistics as fuzzytrack sweep, progress, arrays, a saved folder
read back (Ctrl-C: test_interrupt.py)."""

import json

import numpy as np
import pytest

import fuzzytrack as ft
from conftest import run_cli

TRIALS = 6


@pytest.fixture(scope="module")
def swept(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "study"
    run_cli(cli, "sweep", "robustness", "--trials", str(TRIALS), "--jobs", "2", "--no-figures", "--out", str(out))
    return out


@pytest.fixture(scope="module")
def result():
    calls = []
    res = ft.Study("robustness", trials=TRIALS).run(jobs=2, progress=lambda d, t: calls.append((d, t)))
    return res, calls


def test_rows_and_summary_are_the_sweeps(swept, result):
    res, _ = result
    assert res.results_csv() == (swept / "results.csv").read_text()
    assert res.summary() == json.loads((swept / "summary.json").read_text())
    assert res.markdown() == (swept / "summary.md").read_text()


def test_progress_is_called_once_per_trial(result):
    _, calls = result
    assert calls == [(k, TRIALS) for k in range(1, TRIALS + 1)]


def test_arrays(result):
    res, _ = result
    assert res.controllers == ["PD", "FLC", "CTC", "SMC"]
    rms = res.rms("FLC")
    assert rms.shape == (TRIALS, 2) and rms.dtype == np.float64
    assert np.all(res.max_abs("FLC") >= rms)
    assert res.failed("SMC").dtype == np.bool_
    assert np.array_equal(res.trial, np.arange(TRIALS))
    assert res.param(res.params[0]).shape == (TRIALS,)


def test_load_study_reads_a_sweep_folder(swept, result, tmp_path):
    res, _ = result
    back = ft.load_study(swept)
    assert np.array_equal(back.rms("CTC"), res.rms("CTC"))
    res.save(tmp_path / "saved")
    again = ft.load_study(tmp_path / "saved")
    assert again.summary() == res.summary()
    with pytest.raises(ft.StudyError, match="already exists"):
        res.save(tmp_path / "saved")


def test_errors():
    with pytest.raises(ft.StudyError, match="no \\[study\\] section"):
        ft.Study("paper")
