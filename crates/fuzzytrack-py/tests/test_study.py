"""Study: the same rows and statistics as fuzzytrack sweep, progress, arrays, a saved folder
read back, a journal that resumes (Ctrl-C: test_interrupt.py)."""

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


class Stop(Exception):
    pass


def test_a_journal_continues_where_the_run_stopped(cli, swept, result, tmp_path):
    res, _ = result
    folder = tmp_path / "study"

    def stop_after_two(done, total):
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        ft.Study("robustness", trials=TRIALS).run(jobs=1, progress=stop_after_two, journal=folder)
    journal = (folder / "journal.csv").read_text().splitlines()
    assert len(journal) == 1 + 2 * len(res.controllers)  # the header, two trials
    assert not (folder / "results.csv").exists()
    # Called again: only the four missing trials run, and the rows are the uninterrupted ones.
    calls = []
    again = ft.Study("robustness", trials=TRIALS).run(jobs=2, progress=lambda d, t: calls.append((d, t)), journal=folder)
    assert calls == [(k, TRIALS) for k in range(3, TRIALS + 1)]
    assert again.results_csv() == res.results_csv() == (swept / "results.csv").read_text()
    assert not (folder / "journal.csv").exists()
    assert json.loads((folder / "summary.json").read_text()) == res.summary()
    assert (folder / "summary.md").read_text() == res.markdown()
    assert ft.load_study(folder).summary() == res.summary()
    # Complete: nothing runs.
    calls.clear()
    third = ft.Study("robustness", trials=TRIALS).run(progress=lambda d, t: calls.append(d), journal=folder)
    assert calls == [] and third.results_csv() == res.results_csv()


def test_the_command_line_continues_a_python_journal(cli, swept, tmp_path):
    folder = tmp_path / "study"
    with pytest.raises(Stop):
        ft.Study("robustness", trials=TRIALS).run(jobs=1, progress=lambda d, t: (_ for _ in ()).throw(Stop()), journal=folder)
    run_cli(cli, "sweep", "robustness", "--resume", "--jobs", "2", "--no-figures", "--out", str(folder))
    assert (folder / "results.csv").read_text() == (swept / "results.csv").read_text()


def test_a_journal_folder_of_something_else_is_refused_and_left_alone(tmp_path):
    folder = tmp_path / "study"
    ft.Study("robustness", trials=2).run(journal=folder)
    with pytest.raises(ft.StudyError, match="cannot resume: this folder holds another study"):
        ft.Study("robustness", trials=2, seed=5).run(journal=folder)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(ft.StudyError, match="is not a study folder"):
        ft.Study("robustness", trials=2).run(journal=mine)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
