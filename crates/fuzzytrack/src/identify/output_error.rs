//! Output-error identification of the twin's parameters: simulate the twin with the logged
//! commands and fit the simulated angles to the measured ones,
//!
//! ```text
//! θ* = argmin_θ Σ_logs Σ_joints Σ_k (q_sim,i(t_k; θ) - q_meas,i(t_k))²
//! ```
//!
//! by Levenberg-Marquardt (the `levenberg-marquardt` crate, a port of MINPACK's `lmder` with
//! its scaling and trust region). The fit works on the parameters divided by their sizes
//! (`x = θ / c`, see [`super::twin::FitParam::scale`]); the Jacobian is a forward difference
//! with step `h = 1e-6 max(|x_k|, 1)`, one simulation per parameter, run in parallel (rayon).
//! The simulation is a fixed-step integration of a smooth model (no ADC quantisation, see
//! [`super::twin`]), so the residuals are smooth in `θ` and the differences are clean; a
//! stick-slip friction model or backlash make them kink.
//!
//! A trial point that breaks a scenario rule or diverges gets residuals of 10 rad everywhere,
//! so that the trust region shrinks away from it; a failure at the start values is an error.
//! At the optimum the Jacobian gives standard errors, correlations and the unidentifiable
//! combinations ([`super::stats`]).

use std::cell::{Cell, RefCell};
use std::time::Instant;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use lm_nalgebra::{Dyn, Owned};
use nalgebra::DMatrix;

use super::IdentifyError;
use super::log::RunLog;
use super::stats::{Uncertainty, uncertainty};
use super::twin::{Failure, Twin};

/// Residual [rad] given to every sample of a candidate that cannot be simulated.
const PENALTY: f64 = 10.0;

type LmVector = lm_nalgebra::DVector<f64>;
type LmMatrix = lm_nalgebra::DMatrix<f64>;

/// How the fit runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// Most trial points of Levenberg-Marquardt per parameter and one (MINPACK's `maxfev`
    /// is this times `p + 1`); each costs one simulation per log, each Jacobian `p` more.
    pub patience: usize,
    /// Relative forward-difference step of the Jacobian.
    pub step: f64,
    /// Relative reduction of the sum of squares below which the fit has converged.
    pub ftol: f64,
    /// Relative change of the scaled parameters below which the fit has converged.
    pub xtol: f64,
    /// Bound of the first step, relative to the scaled parameters (MINPACK's `factor`):
    /// small, so that the first steps do not leap into a rule's wall.
    pub stepbound: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            patience: 20,
            step: 1e-6,
            ftol: 1e-10,
            xtol: 1e-9,
            stepbound: 0.5,
        }
    }
}

/// Root-mean-square residual [rad] per log and joint.
pub type RmsTable = Vec<Vec<f64>>;

/// The result of an output-error fit.
#[derive(Debug, Clone)]
pub struct OutputErrorFit {
    /// Parameter key paths.
    pub names: Vec<String>,
    /// Start values.
    pub start: Vec<f64>,
    /// Estimates.
    pub estimate: Vec<f64>,
    /// Parameter sizes used for scaling.
    pub scale: Vec<f64>,
    /// Standard errors, correlations, identifiability.
    pub uncertainty: Uncertainty,
    /// RMS residual at the start values, per log and joint [rad].
    pub start_rms: RmsTable,
    /// RMS residual at the estimate, per log and joint [rad].
    pub fit_rms: RmsTable,
    /// Jacobians computed (iterations of Levenberg-Marquardt, and one at the optimum).
    pub jacobians: usize,
    /// Simulations run (of one log each).
    pub simulations: usize,
    /// Why the fit stopped, in words.
    pub termination: String,
    /// Whether it stopped because it converged (or could improve no further).
    pub converged: bool,
    /// Wall time of the fit [s].
    pub seconds: f64,
}

struct Problem<'a> {
    twin: &'a Twin,
    logs: &'a [RunLog],
    scale: Vec<f64>,
    step: f64,
    m: usize,
    x: LmVector,
    cache: RefCell<Option<(Vec<f64>, Vec<f64>)>>,
    simulations: Cell<usize>,
    jacobians: Cell<usize>,
    /// Per parameter, whether the last Jacobian had to step backwards (the forward step broke
    /// a rule or diverged): the estimate sits against a limit.
    backward: RefCell<Vec<bool>>,
}

impl Problem<'_> {
    fn theta(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.scale).map(|(a, c)| a * c).collect()
    }

    fn eval(&self, x: &[f64]) -> Result<Vec<f64>, Failure> {
        self.simulations
            .set(self.simulations.get() + self.logs.len());
        self.twin.residuals(&self.theta(x), self.logs)
    }

    fn residuals_at(&self, x: &[f64]) -> Vec<f64> {
        if let Some((cx, r)) = &*self.cache.borrow()
            && cx.as_slice() == x
        {
            return r.clone();
        }
        let r = self.eval(x).unwrap_or_else(|_| vec![PENALTY; self.m]);
        *self.cache.borrow_mut() = Some((x.to_vec(), r.clone()));
        r
    }

    /// Forward differences, one simulation per parameter, in parallel; a backward step when
    /// the forward one cannot be simulated.
    fn jacobian_at(&self, x: &[f64]) -> Option<DMatrix<f64>> {
        use rayon::prelude::*;
        let r0 = self.residuals_at(x);
        let p = x.len();
        self.jacobians.set(self.jacobians.get() + 1);
        let (twin, logs, step, scale) = (self.twin, self.logs, self.step, &self.scale);
        let theta = |x: &[f64]| -> Vec<f64> { x.iter().zip(scale).map(|(a, c)| a * c).collect() };
        let columns: Vec<(usize, Option<Vec<f64>>)> = (0..p)
            .into_par_iter()
            .map(|k| {
                let h = step * x[k].abs().max(1.0);
                let mut tries = 0;
                for h in [h, -h] {
                    let mut xk = x.to_vec();
                    xk[k] += h;
                    tries += 1;
                    if let Ok(r) = twin.residuals(&theta(&xk), logs) {
                        let col = r.iter().zip(&r0).map(|(a, b)| (a - b) / h).collect();
                        return (tries, Some(col));
                    }
                }
                (tries, None)
            })
            .collect();
        let tries: usize = columns.iter().map(|c| c.0).sum();
        *self.backward.borrow_mut() = columns.iter().map(|c| c.0 > 1).collect();
        self.simulations
            .set(self.simulations.get() + tries * self.logs.len());
        let mut j = DMatrix::zeros(self.m, p);
        for (k, (_, c)) in columns.into_iter().enumerate() {
            j.column_mut(k).copy_from_slice(&c?);
        }
        Some(j)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &LmVector) {
        self.x.copy_from(x);
    }

    fn params(&self) -> LmVector {
        self.x.clone()
    }

    fn residuals(&self) -> Option<LmVector> {
        Some(LmVector::from_vec(self.residuals_at(self.x.as_slice())))
    }

    fn jacobian(&self) -> Option<LmMatrix> {
        let j = self.jacobian_at(self.x.as_slice())?;
        Some(LmMatrix::from_column_slice(
            j.nrows(),
            j.ncols(),
            j.as_slice(),
        ))
    }
}

/// Fits the twin's free parameters to `logs`.
///
/// # Errors
/// [`IdentifyError::Start`] when the start values cannot be simulated (a rule broken, a
/// diverging run), [`IdentifyError::Fit`] when the Jacobian cannot be computed at some
/// point, [`IdentifyError::Param`] when there is no free parameter or fewer samples than
/// parameters.
pub fn fit(
    twin: &Twin,
    logs: &[RunLog],
    settings: &FitSettings,
) -> Result<OutputErrorFit, IdentifyError> {
    let started = Instant::now();
    let p = twin.params().len();
    if p == 0 {
        return Err(IdentifyError::Param {
            key: "--params".into(),
            message: "name at least one parameter to identify".into(),
        });
    }
    let m: usize = logs.iter().map(|l| l.len() * l.dof()).sum();
    if m <= p {
        return Err(IdentifyError::Param {
            key: "--params".into(),
            message: format!("{p} parameters need more than {m} logged samples"),
        });
    }
    let scale: Vec<f64> = twin.params().iter().map(|q| q.scale).collect();
    let start = twin.start();
    let r_start = twin
        .residuals(&start, logs)
        .map_err(|f| IdentifyError::Start {
            message: f.to_string(),
        })?;
    let x0: Vec<f64> = start.iter().zip(&scale).map(|(a, c)| a / c).collect();
    let mut simulations = logs.len();
    let mut jacobians = 0;
    let mut best: Option<Attempt> = None;
    // A fit that ends against a rule's wall (an invalid or diverging neighbour) has not found a
    // minimum: try again from the start with a more cautious first step.
    for k in 0..3 {
        let stepbound = settings.stepbound / 10f64.powi(k);
        let a = attempt(twin, logs, settings, stepbound, &scale, &x0, &r_start, m)?;
        simulations += a.simulations;
        jacobians += a.jacobians;
        let done = a.against.is_empty();
        // Prefer an attempt that ends at a minimum, then the smaller sum of squares.
        let better = best
            .as_ref()
            .is_none_or(|b| (!done, a.ssr) < (!b.against.is_empty(), b.ssr));
        if better {
            best = Some(a);
        }
        if done {
            break;
        }
    }
    let Attempt {
        x,
        r,
        jx,
        against,
        mut termination,
        mut converged,
        ..
    } = best.expect("at least one attempt");
    let estimate: Vec<f64> = x.iter().zip(&scale).map(|(a, c)| a * c).collect();
    if !against.is_empty() {
        converged = false;
        termination = format!(
            "stopped against a limit: a small increase of {} breaks a scenario rule or makes \
             the run diverge (a rule boundary, not a minimum: start elsewhere, or also free \
             the parameter the rule ties it to)",
            against.join(", ")
        );
    }
    // Back to physical units: ∂r/∂θ_k = (∂r/∂x_k) / c_k.
    let mut j = jx;
    for (k, c) in scale.iter().enumerate() {
        j.column_mut(k).unscale_mut(*c);
    }
    let names: Vec<String> = twin.params().iter().map(|q| q.key.clone()).collect();
    let uncertainty = uncertainty(&j, &r, &scale, &names);
    Ok(OutputErrorFit {
        names,
        start,
        estimate,
        scale,
        uncertainty,
        start_rms: rms_table(&r_start, logs),
        fit_rms: rms_table(&r, logs),
        jacobians,
        simulations,
        termination,
        converged,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// One run of Levenberg-Marquardt from `x0`.
struct Attempt {
    x: Vec<f64>,
    r: Vec<f64>,
    ssr: f64,
    jx: DMatrix<f64>,
    against: Vec<String>,
    termination: String,
    converged: bool,
    simulations: usize,
    jacobians: usize,
}

#[allow(clippy::too_many_arguments)]
fn attempt(
    twin: &Twin,
    logs: &[RunLog],
    settings: &FitSettings,
    stepbound: f64,
    scale: &[f64],
    x0: &[f64],
    r_start: &[f64],
    m: usize,
) -> Result<Attempt, IdentifyError> {
    let p = x0.len();
    let problem = Problem {
        twin,
        logs,
        scale: scale.to_vec(),
        step: settings.step,
        m,
        x: LmVector::from_vec(x0.to_vec()),
        cache: RefCell::new(Some((x0.to_vec(), r_start.to_vec()))),
        simulations: Cell::new(0),
        jacobians: Cell::new(0),
        backward: RefCell::new(vec![false; p]),
    };
    let lm = LevenbergMarquardt::new()
        .with_stepbound(stepbound)
        .with_ftol(settings.ftol)
        .with_xtol(settings.xtol)
        .with_gtol(0.0)
        .with_patience(settings.patience);
    let (problem, report) = lm.minimize(problem);
    let (termination, converged) = termination(&report.termination);
    if matches!(report.termination, TerminationReason::User("jacobian")) {
        return Err(IdentifyError::Fit {
            message: "the twin cannot be simulated on either side of a point the fit reached; \
                      check the rules the parameters must meet"
                .into(),
        });
    }
    let x: Vec<f64> = problem.x.iter().copied().collect();
    let r = problem.residuals_at(&x);
    let jx = problem.jacobian_at(&x).ok_or_else(|| IdentifyError::Fit {
        message: "the Jacobian at the estimate cannot be computed".into(),
    })?;
    let against = problem
        .backward
        .borrow()
        .iter()
        .zip(twin.params())
        .filter(|(b, _)| **b)
        .map(|(_, q)| q.key.clone())
        .collect();
    Ok(Attempt {
        ssr: r.iter().map(|v| v * v).sum(),
        x,
        r,
        jx,
        against,
        termination,
        converged,
        simulations: problem.simulations.get(),
        jacobians: problem.jacobians.get(),
    })
}

/// RMS of the residuals of each log and joint, from the concatenated residual vector.
#[must_use]
pub fn rms_table(r: &[f64], logs: &[RunLog]) -> RmsTable {
    let mut at = 0;
    logs.iter()
        .map(|l| {
            (0..l.dof())
                .map(|_| {
                    let s = &r[at..at + l.len()];
                    at += l.len();
                    (s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64).sqrt()
                })
                .collect()
        })
        .collect()
}

/// The reason in words and whether it counts as converged.
fn termination(t: &TerminationReason) -> (String, bool) {
    match t {
        TerminationReason::Converged { ftol, xtol } => (
            format!(
                "converged ({})",
                match (ftol, xtol) {
                    (true, true) => "sum of squares and parameters settled",
                    (true, false) => "sum of squares settled",
                    _ => "parameters settled",
                }
            ),
            true,
        ),
        TerminationReason::ResidualsZero => ("converged (zero residuals)".into(), true),
        TerminationReason::Orthogonal => (
            "converged (residuals orthogonal to the Jacobian)".into(),
            true,
        ),
        TerminationReason::NoImprovementPossible(what) => (
            format!("converged (no further improvement possible in {what})"),
            true,
        ),
        TerminationReason::LostPatience => (
            "stopped: too many evaluations without converging (raise --max-evaluations)".into(),
            false,
        ),
        other => (format!("stopped: {other:?}"), false),
    }
}
