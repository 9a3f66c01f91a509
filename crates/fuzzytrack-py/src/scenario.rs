//! `fuzzytrack.Scenario`, `RunResult` and `Comparison`: the command line's runs and its
//! `results.json`, from the same library code (`fuzzytrack::scenario::report`).

use std::sync::Arc;

use fuzzytrack::scenario::report::{self, RunResult};
use fuzzytrack::scenario::{BUILTIN, Scenario, load_named};
use fuzzytrack::sim::Channel;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::controller::PyController;
use crate::errors;
use crate::interrupt::interruptible;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_class::<PyRunResult>()?;
    m.add_class::<PyComparison>()?;
    Ok(())
}

/// A `Scenario`, a file name or a built-in name, as a loaded scenario.
pub fn resolve(value: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    if let Ok(s) = value.cast::<PyScenario>() {
        return Ok(s.get().scenario.clone());
    }
    let arg: std::path::PathBuf = value.extract().map_err(|_| {
        errors::scenario("expected a Scenario, a scenario file or a built-in scenario name")
    })?;
    load_named(&arg.to_string_lossy()).map_err(errors::scenario)
}

/// Parses JSON text into Python objects (the same dicts as `json.load` of the CLI's files).
pub fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// One experiment: robot, rig, reference, initial state, run settings, measures and
/// controllers, from a TOML scenario (see ``fuzzytrack scenario show``).
///
/// >>> s = Scenario.load("paper")            # a file, or a built-in name
/// >>> flc = s.run("FLC")                    # one controller: a RunResult
/// >>> cmp = s.compare()                     # every controller: a Comparison
/// >>> cmp.to_dict() == json.load(open("results/paper/results.json"))
#[pyclass(module = "fuzzytrack", name = "Scenario", frozen)]
pub struct PyScenario {
    pub(crate) scenario: Scenario,
    ideal: bool,
}

#[pymethods]
impl PyScenario {
    /// Loads a scenario file, or a built-in scenario by name (``"paper"``, ``"paper-fis"``,
    /// ``"robustness"``). Raises ``ScenarioError`` naming the file, the key and the rule.
    #[staticmethod]
    fn load(path_or_builtin: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            scenario: load_named(&path_or_builtin.to_string_lossy()).map_err(errors::scenario)?,
            ideal: false,
        })
    }

    /// Parses scenario TOML text; ``origin`` names it in error messages. Relative file names
    /// in it are taken from the current folder.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        Ok(Self {
            scenario: Scenario::from_toml(text, origin).map_err(errors::scenario)?,
            ideal: false,
        })
    }

    /// Names of the built-in scenarios.
    #[staticmethod]
    fn builtins() -> Vec<&'static str> {
        BUILTIN.iter().map(|(n, _)| *n).collect()
    }

    /// ``[scenario] name``.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// ``[scenario] description``.
    #[getter]
    fn description(&self) -> &str {
        &self.scenario.description
    }

    /// Where it came from (file name or ``builtin:NAME``).
    #[getter]
    fn origin(&self) -> &str {
        &self.scenario.origin
    }

    /// The TOML text.
    #[getter]
    fn source(&self) -> &str {
        &self.scenario.source
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.scenario.rig.dof()
    }

    /// Run length [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.scenario.sim.duration
    }

    /// Control period [s].
    #[getter]
    fn period(&self) -> f64 {
        self.scenario.sim.period
    }

    /// Whether this is the idealised rig (``idealised()``).
    #[getter]
    fn ideal(&self) -> bool {
        self.ideal
    }

    /// The controllers' names, in file order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.scenario
            .controllers
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// The true robot of the scenario.
    #[getter]
    fn robot(&self) -> crate::robot::PyRobot {
        crate::robot::PyRobot::wrap(self.scenario.robot.clone(), &self.scenario.name)
    }

    /// The same experiment on the idealised rig (every imperfection off, as ``--ideal``).
    fn idealised(&self) -> Self {
        Self {
            scenario: self.scenario.idealised(),
            ideal: true,
        }
    }

    /// The controller called ``name`` of this scenario.
    fn controller(slf: &Bound<'_, Self>, name: &str) -> PyResult<PyController> {
        PyController::from_scenario(slf.as_any(), name)
    }

    /// Runs one controller: a name of this scenario's (``None`` when it has only one) or any
    /// ``Controller`` for its joints. Returns a ``RunResult``. Releases the GIL; Ctrl-C stops
    /// the run within a few milliseconds of computing and raises ``KeyboardInterrupt``.
    #[pyo3(signature = (controller = None))]
    fn run(&self, py: Python<'_>, controller: Option<&Bound<'_, PyAny>>) -> PyResult<PyRunResult> {
        let s = &self.scenario;
        let run = match controller {
            Some(c) if c.cast::<PyController>().is_ok() => {
                let c = c.cast::<PyController>()?.get();
                if c.dof() != s.rig.dof() {
                    return Err(errors::shape(format!(
                        "controller {} drives {} joints, the scenario's robot has {}",
                        c.name(),
                        c.dof(),
                        s.rig.dof()
                    )));
                }
                let name = c.name().to_owned();
                interruptible(py, |cancel| {
                    let mut inner = c.lock();
                    report::run_controller_until(s, &name, inner.as_mut(), cancel)
                })?
            }
            Some(c) => {
                let name: String = c.extract().map_err(|_| {
                    errors::scenario("controller: expected a controller name or a Controller")
                })?;
                let named = s.find_controller(&name).map_err(errors::scenario)?;
                interruptible(py, |cancel| report::run_one_until(s, named, cancel))?
            }
            None => match s.controllers.as_slice() {
                [only] => interruptible(py, |cancel| report::run_one_until(s, only, cancel))?,
                _ => {
                    return Err(errors::scenario(format!(
                        "{}: name the controller to run (it has: {})",
                        s.origin,
                        self.controllers().join(", ")
                    )));
                }
            },
        };
        Ok(PyRunResult::new(s, self.ideal, run))
    }

    /// Runs every controller, in file order, as ``fuzzytrack compare``; returns a
    /// ``Comparison`` whose ``to_dict()`` is the CLI's ``results.json``. Releases the GIL;
    /// Ctrl-C stops the runs in flight and raises ``KeyboardInterrupt``.
    fn compare(&self, py: Python<'_>) -> PyResult<PyComparison> {
        let s = &self.scenario;
        // In parallel as the CLI does.
        let named: Vec<&fuzzytrack::scenario::NamedController> = s.controllers.iter().collect();
        let runs = interruptible(py, |cancel| report::run_all_until(s, &named, cancel))?;
        let json = serde_json::to_string(&report::results(s, self.ideal, &runs))
            .map_err(errors::scenario)?;
        let info = Arc::new(Info::new(s, self.ideal));
        Ok(PyComparison {
            runs: runs
                .into_iter()
                .map(|r| PyRunResult::with_info(Arc::clone(&info), r))
                .collect(),
            json,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, origin={:?}, dof={}, controllers={:?}{})",
            self.scenario.name,
            self.scenario.origin,
            self.dof(),
            self.controllers(),
            if self.ideal { ", ideal=True" } else { "" }
        )
    }
}

/// What a run's `to_dict` needs of its scenario.
struct Info {
    scenario: Scenario,
    ideal: bool,
}

impl Info {
    fn new(s: &Scenario, ideal: bool) -> Self {
        Self {
            scenario: s.clone(),
            ideal,
        }
    }
}

/// The result of one controller's run: time series as NumPy arrays (time-major: rows are
/// samples, columns joints), measures as the dicts of ``results.json``.
///
/// Series: ``t`` ``(n,)`` and ``q_ref``, ``qd_ref``, ``qdd_ref``, ``q``, ``qd``, ``q_meas``,
/// ``qd_est``, ``e``, ``ed``, ``command``, ``dac``, ``drive``, ``current`` ``(n, dof)``;
/// ``internals`` (``{"V": ...}`` for the FLC, ``{"s": ...}`` for the SMC).
#[pyclass(module = "fuzzytrack", name = "RunResult", frozen)]
pub struct PyRunResult {
    info: Arc<Info>,
    run: RunResult,
}

impl PyRunResult {
    fn new(s: &Scenario, ideal: bool, run: RunResult) -> Self {
        Self::with_info(Arc::new(Info::new(s, ideal)), run)
    }

    fn with_info(info: Arc<Info>, run: RunResult) -> Self {
        Self { info, run }
    }

    fn series_array(&self, ch: Channel) -> Array2<f64> {
        let log = &self.run.log;
        let n = log.dof();
        let cols: Vec<&[f64]> = (0..n).map(|i| log.series(ch, i)).collect();
        Array2::from_shape_fn((log.len(), n), |(k, i)| cols[i][k])
    }

    fn json(&self) -> PyResult<String> {
        let r = report::results(
            &self.info.scenario,
            self.info.ideal,
            std::slice::from_ref(&self.run),
        );
        let c = r.controllers.first().expect("one run");
        serde_json::to_string(c).map_err(errors::scenario)
    }
}

#[pymethods]
impl PyRunResult {
    /// The controller's name.
    #[getter]
    fn name(&self) -> &str {
        &self.run.name
    }

    /// ``"completed"``, ``"diverged"``, ``"tripped"`` (safety supervisor), ``"fault"`` or
    /// ``"stopped"``: the ``outcome.status`` of ``results.json``.
    #[getter]
    fn status(&self) -> &'static str {
        self.run.outcome.status()
    }

    /// How the run ended, in words (``"completed"``, ``"diverged at t = ... s on joint ..."``).
    #[getter]
    fn outcome(&self) -> String {
        self.run.outcome.to_string()
    }

    /// Wall-clock time of the simulation [s].
    #[getter]
    fn wall_seconds(&self) -> f64 {
        self.run.wall_seconds
    }

    /// Number of samples.
    #[getter]
    fn samples(&self) -> usize {
        self.run.log.len()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.run.log.dof()
    }

    /// Sampling instants ``(n,)`` [s].
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.run.log.time().to_vec().into_pyarray(py)
    }

    /// Names of the per-joint series.
    #[getter]
    fn channels(&self) -> Vec<&'static str> {
        Channel::ALL.iter().map(|c| c.name()).collect()
    }

    /// The series ``name`` (``"q_ref"``, ``"e"``, ``"command"``, ...) as ``(n, dof)``.
    fn series<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let ch = Channel::ALL
            .iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "no series {name:?}; there are: {}",
                    self.channels().join(", ")
                ))
            })?;
        Ok(self.series_array(*ch).into_pyarray(py).into_any())
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match Channel::ALL.iter().find(|c| c.name() == name) {
            Some(ch) => Ok(self.series_array(*ch).into_pyarray(py).into_any()),
            None => Err(PyAttributeError::new_err(format!(
                "'RunResult' object has no attribute {name:?}"
            ))),
        }
    }

    /// The controller's internal signals, ``{name: (n, dof)}``.
    #[getter]
    fn internals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let log = &self.run.log;
        let n = log.dof();
        let d = PyDict::new(py);
        for (k, name) in log.internal_names().iter().enumerate() {
            let cols: Vec<&[f64]> = (0..n).map(|i| log.internal(k, i)).collect();
            let a = Array2::from_shape_fn((log.len(), n), |(r, i)| cols[i][r]);
            d.set_item(*name, a.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// Per-joint measures: the ``joints`` list of this controller's entry in
    /// ``results.json`` (``error``, ``measured_error``, ``command`` dicts with the same keys).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json()?)?.get_item("joints")
    }

    /// This controller's entry of ``results.json`` (name, outcome, samples, joints).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json()?)
    }

    /// The time series as a ``pandas.DataFrame`` with the columns of the CLI's
    /// ``timeseries-NAME.csv`` (``t_s``, ``q_ref_1_rad``, ...). Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let log = &self.run.log;
        let names = report::timeseries_columns(&self.info.scenario, log);
        let n = log.dof();
        let mut columns: Vec<Vec<f64>> = vec![log.time().to_vec()];
        for ch in Channel::ALL {
            columns.extend((0..n).map(|i| log.series(ch, i).to_vec()));
        }
        for k in 0..log.internal_names().len() {
            columns.extend((0..n).map(|i| log.internal(k, i).to_vec()));
        }
        let d = PyDict::new(py);
        for (name, col) in names.iter().zip(columns) {
            d.set_item(name, col.into_pyarray(py))?;
        }
        py.import("fuzzytrack._frames")?
            .call_method1("frame", (d, names))
    }

    fn __repr__(&self) -> String {
        format!(
            "RunResult({:?}, {}, samples={}, dof={})",
            self.run.name,
            self.run.outcome,
            self.run.log.len(),
            self.run.log.dof()
        )
    }
}

/// Every controller of a scenario run side by side (``Scenario.compare()``).
///
/// ``cmp.to_dict()`` is the command line's ``results.json`` as ``json.load`` reads it;
/// ``cmp["FLC"]`` is one ``RunResult``; ``cmp.to_pandas()`` the measures, one row per
/// controller and joint.
#[pyclass(module = "fuzzytrack", name = "Comparison", frozen)]
pub struct PyComparison {
    runs: Vec<PyRunResult>,
    json: String,
}

#[pymethods]
impl PyComparison {
    /// The controllers' names, in order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.runs.iter().map(|r| r.run.name.clone()).collect()
    }

    /// The runs, in order.
    #[getter]
    fn runs<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyList>> {
        let py = slf.py();
        let me = slf.get();
        let list = PyList::empty(py);
        for r in &me.runs {
            list.append(Py::new(
                py,
                PyRunResult {
                    info: Arc::clone(&r.info),
                    run: r.run.clone(),
                },
            )?)?;
        }
        Ok(list)
    }

    fn __len__(&self) -> usize {
        self.runs.len()
    }

    fn __getitem__(&self, name: &str) -> PyResult<PyRunResult> {
        self.runs
            .iter()
            .find(|r| r.run.name.eq_ignore_ascii_case(name))
            .map(|r| PyRunResult {
                info: Arc::clone(&r.info),
                run: r.run.clone(),
            })
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "no controller called {name} (there are: {})",
                    self.names().join(", ")
                ))
            })
    }

    /// ``results.json`` of ``fuzzytrack compare``: the same keys and numbers.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json)
    }

    /// The measures as a ``pandas.DataFrame``, one row per controller and joint (the columns
    /// of ``results.csv``). Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("fuzzytrack._frames")?
            .call_method1("measures", (self.to_dict(py)?,))
    }

    fn __repr__(&self) -> String {
        format!("Comparison({:?})", self.names())
    }
}
