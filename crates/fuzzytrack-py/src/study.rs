//! `fuzzytrack.Study` and `StudyResult`: robustness studies (a scenario's `[study]`), run in
//! parallel with a progress callback, or read back from a `fuzzytrack sweep` folder.

use std::path::{Path, PathBuf};

use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::results::{self, Blocks, Journal, Layout, Manifest};
use fuzzytrack::study::{Shard, Study, StudyOptions, run as study_run, summary};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::errors;
use crate::interrupt::interruptible;
use crate::scenario::{PyScenario, json_to_py};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStudy>()?;
    m.add_class::<PyStudyResult>()?;
    m.add_function(wrap_pyfunction!(load_study, m)?)?;
    Ok(())
}

/// A robustness study: every controller of a scenario on every trial of its ``[study]``
/// section (paired: the same sampled truth for all), as ``fuzzytrack sweep``.
///
/// >>> st = Study("scenarios/robustness.toml", trials=20)
/// >>> res = st.run(progress=lambda done, total: print(done, "/", total))
/// >>> res.summary()["controllers"][0]["joints"][0]["rms_rad"]["median"]
///
/// ``trials`` and ``seed`` override the section's, as ``--trials`` and ``--seed``.
#[pyclass(module = "fuzzytrack", name = "Study", frozen)]
pub struct PyStudy {
    study: Study,
}

fn scenario_and_base(value: &Bound<'_, PyAny>) -> PyResult<(Scenario, Option<PathBuf>)> {
    if let Ok(s) = value.cast::<PyScenario>() {
        return Ok((s.get().scenario.clone(), None));
    }
    let arg: PathBuf = value
        .extract()
        .map_err(|_| errors::study("expected a Scenario, a scenario file or a built-in name"))?;
    let s = crate::scenario::resolve(value)?;
    let base = if arg.exists() {
        arg.parent().map(Path::to_path_buf)
    } else {
        None
    };
    Ok((s, base))
}

#[pymethods]
impl PyStudy {
    #[new]
    #[pyo3(signature = (scenario, trials = None, seed = None))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        trials: Option<usize>,
        seed: Option<u64>,
    ) -> PyResult<Self> {
        let (s, base) = scenario_and_base(scenario)?;
        let study = Study::new(&s, base.as_deref(), StudyOptions { trials, seed })
            .map_err(errors::study)?;
        Ok(Self { study })
    }

    /// Trials in the study.
    #[getter]
    fn trials(&self) -> usize {
        self.study.trials
    }

    /// Master seed in force.
    #[getter]
    fn seed(&self) -> u64 {
        self.study.seed
    }

    /// ``"random"``, ``"lhs"`` or ``"grid"``.
    #[getter]
    fn sampling(&self) -> &'static str {
        self.study.spec.sampling.as_str()
    }

    /// Controllers, in order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.study.controller_names()
    }

    /// Labels of the parameters drawn.
    #[getter]
    fn params(&self) -> Vec<String> {
        self.study.layout().params
    }

    /// Runs every trial on ``jobs`` threads (default: ``SLURM_CPUS_PER_TASK``, else every
    /// core). ``progress(done, total)`` is called after each trial (a tqdm bar's ``update``
    /// fits: ``progress=lambda d, t: bar.update(1)``), on a worker thread. The GIL is
    /// released while trials run; Ctrl-C stops the trials in flight within a few
    /// milliseconds of computing and raises ``KeyboardInterrupt`` (nothing is returned).
    /// Results are the same as ``fuzzytrack sweep``'s for any thread count.
    ///
    /// ``journal=FOLDER`` keeps the study in a folder laid out as ``fuzzytrack sweep --out
    /// FOLDER``'s: each finished trial is appended to ``journal.csv`` as it arrives, so that a
    /// run stopped by Ctrl-C, an exception or a crash continues where it stopped when it is
    /// called again with the same folder (only the missing trials run; ``progress`` counts
    /// the ones done before). A folder of another study is refused. When every trial is
    /// done, ``results.csv``, ``summary.json`` and ``summary.md`` are written; the folder is
    /// then what ``load_study`` reads, and ``fuzzytrack sweep --resume --out FOLDER`` accepts
    /// it too.
    #[pyo3(signature = (jobs = None, progress = None, journal = None))]
    fn run(
        &self,
        py: Python<'_>,
        jobs: Option<usize>,
        progress: Option<Py<PyAny>>,
        journal: Option<PathBuf>,
    ) -> PyResult<PyStudyResult> {
        let study = &self.study;
        study.check_supports().map_err(errors::study)?;
        let trials = study.shard_trials(Shard::ALL);
        let threads = study_run::default_threads(jobs);
        let layout = study.layout();
        let (mut writer, done) = match &journal {
            Some(dir) => match open_folder(study, &layout, dir)? {
                Folder::Complete(blocks) => return Ok(self.result(blocks)),
                Folder::Running(writer, done) => (Some(writer), done),
            },
            None => (None, Blocks::default()),
        };
        let todo: Vec<usize> = trials
            .iter()
            .copied()
            .filter(|t| !done.trials.contains_key(t))
            .collect();
        let total = trials.len();
        let dir = journal.as_deref().unwrap_or(Path::new(""));
        let outcome = interruptible(py, |cancel| {
            study_run::validate(study, &todo, threads)
                .map_err(study_run::ExecuteError::<PyErr>::Study)?;
            let mut rows = done.trials;
            let r = study_run::execute_until(study, &todo, threads, cancel, |t| {
                let block = results::rows(study, &t);
                if let Some(w) = writer.as_mut() {
                    w.append(&block).map_err(|e| {
                        errors::study(format!(
                            "{}: cannot write: {e}",
                            dir.join(results::JOURNAL).display()
                        ))
                    })?;
                }
                rows.insert(t.draws.trial, block);
                let done = rows.len();
                match &progress {
                    Some(cb) => Python::attach(|py| cb.call1(py, (done, total)).map(drop)),
                    None => Ok(()),
                }
            });
            if let Some(w) = writer.as_mut() {
                w.sync().ok();
            }
            r.map(|()| rows)
        })?;
        let rows = match outcome {
            Ok(rows) => rows,
            Err(study_run::ExecuteError::Sink(e)) => return Err(e),
            Err(e) => return Err(errors::study(e)),
        };
        let blocks = match &journal {
            Some(dir) => complete_folder(study, &layout, dir, &trials)?,
            None => {
                let text: String = rows.into_values().collect();
                Blocks::parse(&text, &layout, true).map_err(errors::study)?
            }
        };
        Ok(self.result(blocks))
    }

    fn __repr__(&self) -> String {
        format!(
            "Study({:?}, trials={}, seed={}, sampling={:?}, params={:?})",
            self.study.scenario.name,
            self.study.trials,
            self.study.seed,
            self.sampling(),
            self.params()
        )
    }
}

impl PyStudy {
    fn result(&self, blocks: Blocks) -> PyStudyResult {
        PyStudyResult {
            study: self.study.clone(),
            layout: self.study.layout(),
            blocks,
        }
    }
}

/// A journal folder of `Study.run`.
enum Folder {
    /// Every trial done (`results.csv`).
    Complete(Blocks),
    /// The journal, open for appending, and the trials it holds.
    Running(Journal, Blocks),
}

/// Opens `dir` as the journal folder of `study`: a new (or empty) folder gets the study's
/// manifest and scenario, a folder of this study is continued, anything else is refused.
fn open_folder(study: &Study, layout: &Layout, dir: &Path) -> PyResult<Folder> {
    let io = |e: std::io::Error| errors::study(format!("{}: {e}", dir.display()));
    let manifest = Manifest::new(study, Shard::ALL);
    if dir.join(results::MANIFEST).exists() {
        let previous = Manifest::read(dir).map_err(errors::study)?;
        let mut d = previous.differences(&manifest);
        if previous.shard.count != 1 {
            d.push(format!(
                "shard {}/{} (Study.run runs every trial)",
                previous.shard.index, previous.shard.count
            ));
        }
        if !d.is_empty() {
            return Err(errors::study(format!(
                "{}: cannot resume: this folder holds another study ({}); choose another journal folder",
                dir.display(),
                d.join("; ")
            )));
        }
        if dir.join(results::RESULTS).exists() {
            let blocks = results::read_results(dir, layout).map_err(errors::study)?;
            return Ok(Folder::Complete(blocks));
        }
    } else {
        if dir.exists() && std::fs::read_dir(dir).map_err(io)?.next().is_some() {
            return Err(errors::study(format!(
                "{}: exists and is not a study folder (no {}); choose another journal folder",
                dir.display(),
                results::MANIFEST
            )));
        }
        std::fs::create_dir_all(dir).map_err(io)?;
        results::write_atomic(&dir.join(results::SCENARIO), study.source.as_bytes()).map_err(io)?;
        results::write_atomic(&dir.join(results::MANIFEST), manifest.to_text().as_bytes())
            .map_err(io)?;
    }
    let (journal, done) = Journal::open(dir, layout).map_err(errors::study)?;
    Ok(Folder::Running(journal, done))
}

/// Completes a journal folder: `results.csv` from the journal, then the summaries.
fn complete_folder(
    study: &Study,
    layout: &Layout,
    dir: &Path,
    trials: &[usize],
) -> PyResult<Blocks> {
    let blocks = results::finish(dir, layout, trials).map_err(errors::study)?;
    for (name, bytes) in summaries(study, &blocks)? {
        results::write_atomic(&dir.join(name), &bytes)
            .map_err(|e| errors::study(format!("{}: {e}", dir.join(name).display())))?;
    }
    Ok(blocks)
}

/// `summary.md` and `summary.json` of `fuzzytrack sweep`.
fn summaries(study: &Study, blocks: &Blocks) -> PyResult<[(&'static str, Vec<u8>); 2]> {
    let s = summary::summarise(study, blocks);
    let json = serde_json::to_string_pretty(&s).map_err(errors::study)? + "\n";
    Ok([
        ("summary.md", s.to_markdown().into_bytes()),
        ("summary.json", json.into_bytes()),
    ])
}

/// The rows of a finished study and its statistics.
///
/// ``rms(name)`` and ``max_abs(name)`` are ``(trials, dof)`` arrays [rad] of one controller,
/// ``failed(name)`` ``(trials,)`` booleans, ``param(label)`` the values drawn (NaN where a
/// parameter stayed nominal or drew a label), ``trial`` the trial numbers; ``summary()`` is
/// ``summary.json`` of ``fuzzytrack sweep``, ``markdown()`` its ``summary.md``.
#[pyclass(module = "fuzzytrack", name = "StudyResult", frozen)]
pub struct PyStudyResult {
    study: Study,
    layout: Layout,
    blocks: Blocks,
}

impl PyStudyResult {
    fn controller(&self, name: &str) -> PyResult<usize> {
        self.layout
            .controllers
            .iter()
            .position(|c| c.eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                errors::study(format!(
                    "no controller called {name} (there are: {})",
                    self.layout.controllers.join(", ")
                ))
            })
    }

    fn per_joint<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        f: impl Fn(&summary::Record) -> &Vec<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let c = self.controller(name)?;
        let recs: Vec<summary::Record> = summary::records(&self.blocks, &self.layout)
            .into_iter()
            .filter(|r| r.controller == c)
            .collect();
        let dof = self.layout.dof;
        let a = Array2::from_shape_fn((recs.len(), dof), |(k, j)| f(&recs[k])[j]);
        Ok(a.into_pyarray(py).into_any())
    }
}

#[pymethods]
impl PyStudyResult {
    /// Controllers, in order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.layout.controllers.clone()
    }

    /// Labels of the parameters drawn.
    #[getter]
    fn params(&self) -> Vec<String> {
        self.layout.params.clone()
    }

    /// Trial numbers, ``(trials,)``.
    #[getter]
    fn trial<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let t: Vec<i64> = self.blocks.trials.keys().map(|&k| k as i64).collect();
        t.into_pyarray(py)
    }

    /// RMS tracking error per trial and joint, ``(trials, dof)`` [rad].
    fn rms<'py>(&self, py: Python<'py>, controller: &str) -> PyResult<Bound<'py, PyAny>> {
        self.per_joint(py, controller, |r| &r.rms)
    }

    /// Maximum tracking error per trial and joint, ``(trials, dof)`` [rad].
    fn max_abs<'py>(&self, py: Python<'py>, controller: &str) -> PyResult<Bound<'py, PyAny>> {
        self.per_joint(py, controller, |r| &r.max_abs)
    }

    /// Whether each trial failed (diverged or over the study's thresholds), ``(trials,)``.
    fn failed<'py>(
        &self,
        py: Python<'py>,
        controller: &str,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let c = self.controller(controller)?;
        let v: Vec<bool> = summary::records(&self.blocks, &self.layout)
            .into_iter()
            .filter(|r| r.controller == c)
            .map(|r| r.failed)
            .collect();
        Ok(v.into_pyarray(py))
    }

    /// The values drawn for parameter ``label`` per trial, ``(trials,)`` (NaN where it stayed
    /// nominal or drew a label).
    fn param<'py>(&self, py: Python<'py>, label: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = self
            .layout
            .params
            .iter()
            .position(|l| l == label)
            .ok_or_else(|| {
                errors::study(format!(
                    "no parameter {label:?} (there are: {})",
                    self.layout.params.join(", ")
                ))
            })?;
        let v: Vec<f64> = summary::records(&self.blocks, &self.layout)
            .into_iter()
            .filter(|r| r.controller == 0)
            .map(|r| r.params[p].parse().unwrap_or(f64::NAN))
            .collect();
        Ok(v.into_pyarray(py))
    }

    /// ``summary.json`` of ``fuzzytrack sweep``: per controller and joint the median, 5 % and
    /// 95 % percentiles and the mean with its bootstrap interval of the RMS and maximum
    /// errors, failure rates with Wilson intervals, pairwise win rates and Wilcoxon tests.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = summary::summarise(&self.study, &self.blocks);
        json_to_py(py, &serde_json::to_string(&s).map_err(errors::study)?)
    }

    /// ``summary.md`` of ``fuzzytrack sweep``.
    fn markdown(&self) -> String {
        summary::summarise(&self.study, &self.blocks).to_markdown()
    }

    /// ``results.csv`` of ``fuzzytrack sweep``, byte for byte.
    fn results_csv(&self) -> String {
        self.blocks.to_csv(&self.layout)
    }

    /// Writes a study folder (``manifest.toml``, ``scenario.toml``, ``results.csv``,
    /// ``summary.md``, ``summary.json``) that ``load_study`` and ``fuzzytrack merge`` read.
    /// Refuses an existing folder; written under a temporary name and renamed into place.
    fn save(&self, folder: PathBuf) -> PyResult<()> {
        if folder.exists() {
            return Err(errors::study(format!(
                "{}: already exists; choose another folder",
                folder.display()
            )));
        }
        let name = folder
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "study".into());
        let parent = folder
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        let io = |e: std::io::Error| errors::study(format!("{}: {e}", folder.display()));
        std::fs::create_dir_all(&tmp).map_err(io)?;
        let [md, json] = summaries(&self.study, &self.blocks)?;
        let files: [(&str, Vec<u8>); 5] = [
            (
                results::MANIFEST,
                Manifest::new(&self.study, Shard::ALL)
                    .to_text()
                    .into_bytes(),
            ),
            (results::SCENARIO, self.study.source.clone().into_bytes()),
            (results::RESULTS, self.results_csv().into_bytes()),
            md,
            json,
        ];
        let written = files
            .iter()
            .try_for_each(|(f, bytes)| results::write_atomic(&tmp.join(f), bytes))
            .and_then(|()| std::fs::rename(&tmp, &folder));
        if let Err(e) = written {
            std::fs::remove_dir_all(&tmp).ok();
            return Err(io(e));
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "StudyResult({:?}, trials={}, controllers={:?})",
            self.study.scenario.name,
            self.blocks.trials.len(),
            self.layout.controllers
        )
    }
}

/// Reads a complete study folder written by ``fuzzytrack sweep`` (or ``merge``, or
/// ``StudyResult.save``) as a ``StudyResult``.
#[pyfunction]
fn load_study(folder: PathBuf) -> PyResult<PyStudyResult> {
    let manifest = Manifest::read(&folder).map_err(errors::study)?;
    let layout = manifest.layout();
    let blocks = results::read_results(&folder, &layout).map_err(errors::study)?;
    let path = folder.join(results::SCENARIO);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| errors::study(format!("{}: {e}", path.display())))?;
    let scenario =
        Scenario::from_toml(&text, &path.display().to_string()).map_err(errors::scenario)?;
    let options = StudyOptions {
        trials: (manifest.sampling != "grid").then_some(manifest.trials),
        seed: manifest.seed.parse().ok(),
    };
    let study = Study::new(&scenario, None, options).map_err(errors::study)?;
    if study.layout() != layout {
        return Err(errors::study(format!(
            "{}: the manifest does not match its scenario.toml",
            folder.display()
        )));
    }
    Ok(PyStudyResult {
        study,
        layout,
        blocks,
    })
}
