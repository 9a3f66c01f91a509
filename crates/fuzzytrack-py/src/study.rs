//! `fuzzytrack.Study` and `StudyResult`: robustness studies (a scenario's `[study]`), run in
//! parallel with a progress callback, or read back from a `fuzzytrack sweep` folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::results::{self, Blocks, Layout, Manifest};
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
    #[pyo3(signature = (jobs = None, progress = None))]
    fn run(
        &self,
        py: Python<'_>,
        jobs: Option<usize>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<PyStudyResult> {
        let study = &self.study;
        study.check_supports().map_err(errors::study)?;
        let trials = study.shard_trials(Shard::ALL);
        let threads = study_run::default_threads(jobs);
        let total = trials.len();
        let outcome = interruptible(py, |cancel| {
            study_run::validate(study, &trials, threads)
                .map_err(study_run::ExecuteError::<PyErr>::Study)?;
            let mut rows: BTreeMap<usize, String> = BTreeMap::new();
            let r = study_run::execute_until(study, &trials, threads, cancel, |t| {
                rows.insert(t.draws.trial, results::rows(study, &t));
                let done = rows.len();
                match &progress {
                    Some(cb) => Python::attach(|py| cb.call1(py, (done, total)).map(drop)),
                    None => Ok(()),
                }
            });
            r.map(|()| rows)
        })?;
        let rows = match outcome {
            Ok(rows) => rows,
            Err(study_run::ExecuteError::Sink(e)) => return Err(e),
            Err(e) => return Err(errors::study(e)),
        };
        let layout = study.layout();
        let text: String = rows.into_values().collect();
        let blocks = Blocks::parse(&text, &layout, true).map_err(errors::study)?;
        Ok(PyStudyResult {
            study: study.clone(),
            layout,
            blocks,
        })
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
        let s = summary::summarise(&self.study, &self.blocks);
        let json = serde_json::to_string_pretty(&s).map_err(errors::study)? + "\n";
        let files: [(&str, Vec<u8>); 5] = [
            (
                results::MANIFEST,
                Manifest::new(&self.study, Shard::ALL)
                    .to_text()
                    .into_bytes(),
            ),
            (results::SCENARIO, self.study.source.clone().into_bytes()),
            (results::RESULTS, self.results_csv().into_bytes()),
            ("summary.md", s.to_markdown().into_bytes()),
            ("summary.json", json.into_bytes()),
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
