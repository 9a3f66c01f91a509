//! `fuzzytrack.Controller` and the laws `Pd`, `Flc`, `Ctc`, `Smc`, `PdGravity`, `FuzzyPd`.
//!
//! The error sign is the library's: `e = q_ref - q_meas`, `ed = qd_ref - qd_est`.

use std::sync::{Arc, Mutex};

use fuzzytrack::control::{
    ControlInput, Controller, Ctc, CtcGains, Flc, FlcGains, FuzzyPd, FuzzyPdGains, NominalModel,
    OutputSign, Pd, PdGains, PdGravity, Smc, SmcEstimate, SmcGains,
};
use fuzzytrack::model::{Dynamics, Robot};
use nalgebra::DMatrix;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLikeDyn};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::pyclass_init::PyClassInitializer;
use pyo3::types::PyDict;

use crate::arrays::{Samples, broadcast, output, per_joint, same_len};
use crate::errors;
use crate::fis::PyFis;
use crate::robot::PyRobot;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyPd>()?;
    m.add_class::<PyFlc>()?;
    m.add_class::<PyCtc>()?;
    m.add_class::<PySmc>()?;
    m.add_class::<PyPdGravity>()?;
    m.add_class::<PyFuzzyPd>()?;
    Ok(())
}

/// A sampled-data tracking controller.
///
/// ``ctrl.update(q_ref, qd_ref, q_meas, qd_est, qdd_ref=None, t=0.0, dt=1e-3)`` computes one
/// control period's command (one value per joint, in the drive's units: volts on the paper's
/// rig). The stateless laws (``Pd``, ``Flc``, ``FuzzyPd``) are also callable on errors:
/// ``ctrl(e, ed)`` with ``e``, ``ed`` of shape ``(dof,)`` or ``(n, dof)``.
///
/// ``Controller.from_scenario(scenario, name)`` builds any controller of a scenario exactly as
/// ``fuzzytrack run --controller NAME`` does.
#[pyclass(module = "fuzzytrack", name = "Controller", subclass, frozen)]
pub struct PyController {
    pub(crate) inner: Mutex<Box<dyn Controller>>,
    /// The closed form of a stateless law, for `ctrl(e, ed)` without the per-sample dispatch.
    fast: Option<Fast>,
    dof: usize,
    name: String,
    stateless: bool,
    repr: String,
}

/// Closed forms of the stateless laws, evaluated straight on the arrays.
enum Fast {
    Flc(Flc),
    Pd(PdGains),
}

impl Fast {
    /// The command of every joint of one sample.
    #[inline]
    fn eval(&self, e: &[f64], ed: &[f64], out: &mut [f64]) {
        match self {
            Self::Flc(f) => {
                for (i, u) in out.iter_mut().enumerate() {
                    *u = f.command(i, e[i], ed[i]);
                }
            }
            Self::Pd(g) => {
                for (i, u) in out.iter_mut().enumerate() {
                    *u = g.kp[i] * e[i] + g.kd[i] * ed[i];
                }
            }
        }
    }
}

impl PyController {
    pub(crate) fn new(inner: Box<dyn Controller>, stateless: bool, repr: String) -> Self {
        Self::with_fast(inner, stateless, repr, None)
    }

    fn with_fast(
        inner: Box<dyn Controller>,
        stateless: bool,
        repr: String,
        fast: Option<Fast>,
    ) -> Self {
        Self {
            fast,
            dof: inner.dof(),
            name: inner.name().to_owned(),
            inner: Mutex::new(inner),
            stateless,
            repr,
        }
    }

    pub(crate) fn lock(&self) -> std::sync::MutexGuard<'_, Box<dyn Controller>> {
        self.inner
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

fn check_len(name: &str, v: &[f64], n: usize) -> PyResult<()> {
    if v.len() == n {
        Ok(())
    } else {
        Err(errors::shape(format!(
            "{name}: {} values, the controller drives {n} joints",
            v.len()
        )))
    }
}

#[pymethods]
impl PyController {
    /// The controller called ``name`` (case-insensitive) of a scenario: a TOML file or a
    /// built-in name (``"paper"``, ...), or a ``Scenario``.
    #[staticmethod]
    pub(crate) fn from_scenario(scenario: &Bound<'_, PyAny>, name: &str) -> PyResult<Self> {
        let s = crate::scenario::resolve(scenario)?;
        let c = s.find_controller(name).map_err(errors::scenario)?;
        let built = c.build().map_err(errors::param)?;
        let stateless = matches!(
            c.spec,
            fuzzytrack::scenario::ControllerSpec::Pd(_)
                | fuzzytrack::scenario::ControllerSpec::Flc(_)
                | fuzzytrack::scenario::ControllerSpec::Fis(..)
        );
        let repr = format!("Controller.from_scenario({:?}, {:?})", s.origin, c.name);
        Ok(Self::new(built, stateless, repr))
    }

    /// Name used in tables (``"PD"``, ``"FLC"``, or the scenario's name for it).
    #[getter]
    pub(crate) fn name(&self) -> &str {
        &self.name
    }

    /// Number of joints.
    #[getter]
    pub(crate) fn dof(&self) -> usize {
        self.dof
    }

    /// Whether the law has no state, so that ``ctrl(e, ed)`` is defined.
    #[getter]
    fn stateless(&self) -> bool {
        self.stateless
    }

    /// Clears the state (the SMC's error integral) before a new run.
    fn reset(&self) {
        self.lock().reset();
    }

    /// One control period: the command for the sampling instant ``t`` [s] of period ``dt``
    /// [s], from the reference (``q_ref`` [rad], ``qd_ref`` [rad/s], ``qdd_ref`` [rad/s²],
    /// zero if omitted) and what the sensors report (``q_meas`` [rad], ``qd_est`` [rad/s]).
    /// Returns ``(dof,)`` float64 in the drive's units.
    #[pyo3(signature = (q_ref, qd_ref, q_meas, qd_est, qdd_ref = None, t = 0.0, dt = 1e-3))]
    #[allow(clippy::too_many_arguments)]
    fn update<'py>(
        &self,
        py: Python<'py>,
        q_ref: Vec<f64>,
        qd_ref: Vec<f64>,
        q_meas: Vec<f64>,
        qd_est: Vec<f64>,
        qdd_ref: Option<Vec<f64>>,
        t: f64,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.dof;
        let qdd_ref = qdd_ref.unwrap_or_else(|| vec![0.0; n]);
        for (k, v) in [
            ("q_ref", &q_ref),
            ("qd_ref", &qd_ref),
            ("qdd_ref", &qdd_ref),
            ("q_meas", &q_meas),
            ("qd_est", &qd_est),
        ] {
            check_len(k, v, n)?;
        }
        let mut command = vec![0.0; n];
        let input = ControlInput {
            t,
            dt,
            q_ref: &q_ref,
            qd_ref: &qd_ref,
            qdd_ref: &qdd_ref,
            q_meas: &q_meas,
            qd_est: &qd_est,
        };
        self.lock().update(&input, &mut command);
        Ok(command.into_pyarray(py))
    }

    /// The internal signals of the last update, ``{name: (dof,) array}`` (the FLC's Lyapunov
    /// function ``V``, the SMC's sliding surface ``s``).
    fn internals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.lock();
        let names = c.internal_names();
        let mut all = vec![0.0; names.len() * self.dof];
        c.internals(&mut all);
        let d = PyDict::new(py);
        for (k, name) in names.iter().enumerate() {
            d.set_item(
                *name,
                all[k * self.dof..(k + 1) * self.dof]
                    .to_vec()
                    .into_pyarray(py),
            )?;
        }
        Ok(d)
    }

    /// The command for errors ``e`` [rad] and ``ed`` [rad/s], each ``(dof,)`` or
    /// ``(n, dof)`` (rows are samples); stateless laws only. Releases the GIL.
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        e: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        ed: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !self.stateless {
            return Err(PyTypeError::new_err(format!(
                "{}: the law depends on the measured state or keeps state; use update()",
                self.name
            )));
        }
        let n = self.dof;
        let e = Samples::read(&e, n, "e")?;
        let ed = Samples::read(&ed, n, "ed")?;
        let len = same_len(&[("e", &e), ("ed", &ed)])?;
        let inner = &self.inner;
        if let Some(fast) = &self.fast {
            let out = py.detach(|| {
                let mut out = Array2::zeros((len, n));
                for (k, mut row) in out.rows_mut().into_iter().enumerate() {
                    fast.eval(
                        e.row(k),
                        ed.row(k),
                        row.as_slice_mut().expect("standard layout"),
                    );
                }
                out
            });
            return Ok(output(py, out, e.single));
        }
        let out = py.detach(|| {
            let mut c = inner
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let zeros = vec![0.0; n];
            let mut out = Array2::zeros((len, n));
            for (k, mut row) in out.rows_mut().into_iter().enumerate() {
                // e = q_ref - q_meas with q_meas = 0 is e exactly; likewise ed.
                let input = ControlInput {
                    t: 0.0,
                    dt: 0.0,
                    q_ref: e.row(k),
                    qd_ref: ed.row(k),
                    qdd_ref: &zeros,
                    q_meas: &zeros,
                    qd_est: &zeros,
                };
                c.update(&input, row.as_slice_mut().expect("standard layout"));
            }
            out
        });
        Ok(output(py, out, e.single))
    }

    fn __repr__(&self) -> String {
        self.repr.clone()
    }
}

/// Reads a set of per-joint gains, broadcasting numbers to the joint count: `dof` if given,
/// else the longest list, else one joint.
fn gain_set(gains: &[(&str, &Bound<'_, PyAny>)], dof: Option<usize>) -> PyResult<Vec<Vec<f64>>> {
    let raw: Vec<Vec<f64>> = gains
        .iter()
        .map(|(k, v)| per_joint(v, k))
        .collect::<PyResult<_>>()?;
    let n = dof.unwrap_or_else(|| raw.iter().map(Vec::len).max().unwrap_or(1));
    Ok(raw.into_iter().map(|v| broadcast(v, n)).collect())
}

fn fmt_gains(names: &[&str], values: &[Vec<f64>]) -> String {
    names
        .iter()
        .zip(values)
        .map(|(k, v)| format!("{k}={v:?}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// PD control, the paper's eq. (31): ``u = kp e + kd ed``.
///
/// ``kp`` [command/rad] and ``kd`` [command s/rad]: a number for every joint or one per
/// joint. The paper's gains: ``Pd(kp=[40, 30], kd=[0.01, 0.005])`` or ``Pd.paper()``.
#[pyclass(module = "fuzzytrack", name = "Pd", extends = PyController, frozen)]
pub struct PyPd;

#[pymethods]
impl PyPd {
    #[new]
    #[pyo3(signature = (kp, kd, dof = None))]
    fn new(
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        dof: Option<usize>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let g = gain_set(&[("kp", kp), ("kd", kd)], dof)?;
        let repr = format!("Pd({})", fmt_gains(&["kp", "kd"], &g));
        let gains = PdGains {
            kp: g[0].clone(),
            kd: g[1].clone(),
        };
        let c = Pd::new(gains.clone()).map_err(errors::param)?;
        let base = PyController::with_fast(Box::new(c), true, repr, Some(Fast::Pd(gains)));
        Ok(PyClassInitializer::from(base).add_subclass(Self))
    }

    /// The paper's gains (Section 5): ``kp = (40, 30)``, ``kd = (0.01, 0.005)``.
    #[staticmethod]
    fn paper(py: Python<'_>) -> PyResult<Py<Self>> {
        let g = PdGains::paper();
        let repr = format!("Pd(kp={:?}, kd={:?})", g.kp, g.kd);
        let c = Pd::new(g.clone()).map_err(errors::param)?;
        let base = PyController::with_fast(Box::new(c), true, repr, Some(Fast::Pd(g)));
        Py::new(py, PyClassInitializer::from(base).add_subclass(Self))
    }
}

/// The paper's fuzzy controller in closed form, eq. (25), with the actuator sign:
/// ``command = a_u [tanh(2 a_ep e) + tanh(2 a_ev ed)]``, bounded by ``2 a_u``.
///
/// ``a_u`` [command], ``a_ep`` [1/rad], ``a_ev`` [s/rad]: a number for every joint or one per
/// joint. The paper's: ``Flc(a_u=5, a_ep=[10, 9], a_ev=[0.05, 0.045])`` or ``Flc.paper()``.
#[pyclass(module = "fuzzytrack", name = "Flc", extends = PyController, frozen)]
pub struct PyFlc;

#[pymethods]
impl PyFlc {
    #[new]
    #[pyo3(signature = (a_u, a_ep, a_ev, dof = None))]
    fn new(
        a_u: &Bound<'_, PyAny>,
        a_ep: &Bound<'_, PyAny>,
        a_ev: &Bound<'_, PyAny>,
        dof: Option<usize>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let g = gain_set(&[("a_u", a_u), ("a_ep", a_ep), ("a_ev", a_ev)], dof)?;
        let repr = format!("Flc({})", fmt_gains(&["a_u", "a_ep", "a_ev"], &g));
        let c = Flc::new(FlcGains {
            a_u: g[0].clone(),
            a_ep: g[1].clone(),
            a_ev: g[2].clone(),
        })
        .map_err(errors::param)?;
        let base = PyController::with_fast(Box::new(c.clone()), true, repr, Some(Fast::Flc(c)));
        Ok(PyClassInitializer::from(base).add_subclass(Self))
    }

    /// The paper's gains: ``a_u = (5, 5)``, ``a_ep = (10, 9)``, ``a_ev = (0.05, 0.045)``.
    #[staticmethod]
    fn paper(py: Python<'_>) -> PyResult<Py<Self>> {
        let g = FlcGains::paper();
        let repr = format!("Flc(a_u={:?}, a_ep={:?}, a_ev={:?})", g.a_u, g.a_ep, g.a_ev);
        let c = Flc::new(g).map_err(errors::param)?;
        let base = PyController::with_fast(Box::new(c.clone()), true, repr, Some(Fast::Flc(c)));
        Py::new(py, PyClassInitializer::from(base).add_subclass(Self))
    }
}

/// Computed-torque control, eq. (6): ``u = M̂(q)(qdd_ref + kv ed + kp e) + ĥ(q, qd)`` with its
/// own copy of ``model`` (a ``Robot``), evaluated at the measured state.
///
/// The paper's: ``Ctc(Robot.builtin("planar2"), kp=[8e6, 7e6], kv=[3, 2.5])``.
#[pyclass(module = "fuzzytrack", name = "Ctc", extends = PyController, frozen)]
pub struct PyCtc;

#[pymethods]
impl PyCtc {
    #[new]
    fn new(
        model: &PyRobot,
        kp: &Bound<'_, PyAny>,
        kv: &Bound<'_, PyAny>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let n = model.robot.dof();
        let g = gain_set(&[("kp", kp), ("kv", kv)], Some(n))?;
        let repr = format!(
            "Ctc({}, {})",
            model.__repr__(),
            fmt_gains(&["kp", "kv"], &g)
        );
        let c = Ctc::new(
            CtcGains {
                kp: g[0].clone(),
                kv: g[1].clone(),
            },
            model.robot.clone(),
        )
        .map_err(errors::param)?;
        Ok(
            PyClassInitializer::from(PyController::new(Box::new(c), false, repr))
                .add_subclass(Self),
        )
    }
}

/// Sliding-mode control, eqs. (14) and (16), with a boundary layer:
/// ``s = ed + c1 e + c2 ∫e``, ``u = ĥ + M̂ (qdd_ref + c1 ed + c2 e + k sat(s / boundary_layer))``.
///
/// Estimates: constant ``m_hat`` ``(dof, dof)`` [kg m²] and ``h_hat`` ``(dof,)`` [N m], as in
/// the paper's experiment, or a ``model`` (a ``Robot``) evaluated at the measured state.
/// The paper's: ``Smc(c1=[0.3, 0.2], c2=[50, 40], k=[40, 30], boundary_layer=0.5,
/// m_hat=[[0.5, 0], [0, 0.3]], h_hat=[0.01, 0.003])``.
#[pyclass(module = "fuzzytrack", name = "Smc", extends = PyController, frozen)]
pub struct PySmc;

#[pymethods]
impl PySmc {
    #[new]
    #[pyo3(signature = (c1, c2, k, boundary_layer, m_hat = None, h_hat = None, model = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        c1: &Bound<'_, PyAny>,
        c2: &Bound<'_, PyAny>,
        k: &Bound<'_, PyAny>,
        boundary_layer: &Bound<'_, PyAny>,
        m_hat: Option<Vec<Vec<f64>>>,
        h_hat: Option<Vec<f64>>,
        model: Option<PyRef<'_, PyRobot>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let n = match (&model, &h_hat) {
            (Some(m), None) => m.robot.dof(),
            (None, Some(h)) => h.len(),
            _ => {
                return Err(errors::param(
                    "Smc: give either m_hat and h_hat (constant estimates) or model (a Robot)",
                ));
            }
        };
        let g = gain_set(
            &[
                ("c1", c1),
                ("c2", c2),
                ("k", k),
                ("boundary_layer", boundary_layer),
            ],
            Some(n),
        )?;
        let gains = SmcGains {
            c1: g[0].clone(),
            c2: g[1].clone(),
            k: g[2].clone(),
            boundary_layer: g[3].clone(),
        };
        let names = ["c1", "c2", "k", "boundary_layer"];
        let (c, repr) = match model {
            Some(m) => (
                Smc::new(
                    gains,
                    SmcEstimate::Model(NominalModel::new(m.robot.clone())),
                )
                .map_err(errors::param)?,
                format!("Smc({}, model={})", fmt_gains(&names, &g), m.__repr__()),
            ),
            None => {
                let m_hat = m_hat.ok_or_else(|| errors::param("Smc: m_hat is missing"))?;
                if m_hat.len() != n || m_hat.iter().any(|r| r.len() != n) {
                    return Err(errors::shape(format!("m_hat: must be {n}x{n}")));
                }
                let flat: Vec<f64> = m_hat.iter().flatten().copied().collect();
                let h = h_hat.unwrap_or_default();
                let repr = format!(
                    "Smc({}, m_hat={m_hat:?}, h_hat={h:?})",
                    fmt_gains(&names, &g)
                );
                let estimate = SmcEstimate::<Robot>::Constant {
                    mass: DMatrix::from_row_slice(n, n, &flat),
                    bias: h,
                };
                (Smc::new(gains, estimate).map_err(errors::param)?, repr)
            }
        };
        Ok(
            PyClassInitializer::from(PyController::new(Box::new(c), false, repr))
                .add_subclass(Self),
        )
    }
}

/// PD with gravity compensation from its own copy of ``model``:
/// ``u = kp e + kd ed + ĝ(q_meas)`` (for torque-commanded drives, N m).
#[pyclass(module = "fuzzytrack", name = "PdGravity", extends = PyController, frozen)]
pub struct PyPdGravity;

#[pymethods]
impl PyPdGravity {
    #[new]
    fn new(
        model: &PyRobot,
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let n = model.robot.dof();
        let g = gain_set(&[("kp", kp), ("kd", kd)], Some(n))?;
        let repr = format!(
            "PdGravity({}, {})",
            model.__repr__(),
            fmt_gains(&["kp", "kd"], &g)
        );
        let c = PdGravity::new(
            PdGains {
                kp: g[0].clone(),
                kd: g[1].clone(),
            },
            model.robot.clone(),
        )
        .map_err(errors::param)?;
        Ok(
            PyClassInitializer::from(PyController::new(Box::new(c), false, repr))
                .add_subclass(Self),
        )
    }
}

/// A fuzzy PD controller around a two-input rule base:
/// ``command = s output_scale fis(e_scale e, ed_scale ed)`` with ``s = +1`` for
/// ``sign="command"`` (the output is the command: PD tables) and ``-1`` for ``sign="paper"``
/// (the output is the paper's ``u`` of eq. 25). With ``fis/paper-4rule.fis``, the FLC's gains
/// and ``sign="paper"`` it is ``Flc`` computed by the general engine.
#[pyclass(module = "fuzzytrack", name = "FuzzyPd", extends = PyController, frozen)]
pub struct PyFuzzyPd;

#[pymethods]
impl PyFuzzyPd {
    #[new]
    #[pyo3(signature = (fis, e_scale, ed_scale, output_scale, sign = "command", dof = None))]
    fn new(
        fis: &PyFis,
        e_scale: &Bound<'_, PyAny>,
        ed_scale: &Bound<'_, PyAny>,
        output_scale: &Bound<'_, PyAny>,
        sign: &str,
        dof: Option<usize>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let s = match sign {
            "command" => OutputSign::Command,
            "paper" => OutputSign::Paper,
            other => {
                return Err(errors::param(format!(
                    "sign {other:?}: expected \"command\" or \"paper\""
                )));
            }
        };
        let g = gain_set(
            &[
                ("e_scale", e_scale),
                ("ed_scale", ed_scale),
                ("output_scale", output_scale),
            ],
            dof,
        )?;
        let repr = format!(
            "FuzzyPd({}, {}, sign={sign:?})",
            fis.__repr__(),
            fmt_gains(&["e_scale", "ed_scale", "output_scale"], &g)
        );
        let c = FuzzyPd::new(
            Arc::clone(&fis.fis),
            FuzzyPdGains {
                e_scale: g[0].clone(),
                ed_scale: g[1].clone(),
                output_scale: g[2].clone(),
                sign: s,
            },
        )
        .map_err(errors::param)?;
        Ok(PyClassInitializer::from(PyController::new(Box::new(c), true, repr)).add_subclass(Self))
    }
}
