//! The arm's base inertial parameters, the rig's armature and friction by linear least
//! squares on the joint-torque regressor (Gautier & Khalil 1990; Gautier 1997).
//!
//! Each joint's torque is linear in the parameters:
//!
//! ```text
//! tau_i = Y_i(q, qd, qdd) pi + Ia_i qdd_i + F_i(qd_i)
//! ```
//!
//! with `Y pi` the rigid-body inverse dynamics ([`crate::model::regressor`]), `Ia_i` the
//! rotor inertia reflected through the gear (`N² J_m`, DC-motor joints), `Fv_i` viscous,
//! `Fc_i` Coulomb and `Fs_i` static friction in the scenario's friction model,
//! `F = Fc s(v) (1 - e(v)) + Fs s(v) e(v) + Fv v` with `s(v) = tanh(v / v_eps)` (smooth model;
//! `sgn v` for stick-slip) and the Stribeck curve `e(v) = exp(-(v / v_s)²)`, whose widths
//! `v_eps` and `v_s` are taken from the scenario. A joint's row is left out while it moves
//! slower than [`LOW_SPEED`] `v_eps`, where the friction is steepest and the filtered velocity
//! least exact.
//!
//! **Signals.** The measured angles, corrected for the sensor's offset and gain error, are
//! filtered forwards and backwards ([`super::filter`], Butterworth of order 4 at
//! [`InertialSettings::cutoff_hz`]) and differentiated by central differences. The torque is
//! `N K_t i` from the logged motor current when the log has it; else, on a DC-motor joint,
//! the motor model, `tau = k_v v - k_w qd` with `v` the drive's output for the logged command
//! (`k_v = N K_t / R`, `k_w = N² K_t K_e / R`); on a torque drive, the drive's output. On a
//! voltage-driven rig without a current sensor the torques are only as right as the motor
//! constants: every estimate scales with `k_v`.
//!
//! **Parallel filter** (Gautier 1997). The regressor is formed at every sample from the
//! filtered angles, velocities and accelerations, and then every column of it and the
//! torques pass through the same zero-phase Butterworth at
//! [`InertialSettings::parallel_hz`], below the derivative filter. Both sides of the
//! equation then see the same linear filter after the nonlinear functions (friction's sign
//! and Stribeck curve, the Coriolis products) are formed, and the noise that the derivative
//! filter leaves on the acceleration (which, on a regressor column, shrinks its coefficient
//! by `var(noise) / var(signal)`) is cut down to the parallel filter's band.
//!
//! **Rows.** `edge = 3 f_s / f_c + 3 f_s / f_p` samples are dropped at each end of each log
//! (both filters' settling), and the rest decimated by `f_s / (5 f_p)`, so that successive
//! rows are not made of the same noise and the standard errors are not flattered by
//! oversampling. A joint's row is left out while it moves slower than [`LOW_SPEED`] `v_eps`.
//!
//! **Estimate.** The columns are reduced to the base parameters
//! ([`crate::model::base_params`], found on random states, so the names do not depend on the
//! data), then solved by least squares weighted by each joint's residual standard deviation
//! (one pass of ordinary least squares first, Gautier & Poignet 2001). Standard errors and
//! the combinations the data do not determine follow [`super::stats`], with each base
//! parameter's nominal value (from the scenario) as its size. The parameters in a combination
//! the data do not determine are held at the scenario's values and the others fitted given
//! them ([`super::stats::estimate_holding_unidentifiable`]): a full least squares lets such
//! a combination take up noise without bound, and every parameter correlated with it follows
//! (on the paper's slow rig the viscous friction went to -0.5 N m s/rad and joint 1's Coulomb
//! friction to 0.205 N m against 0.13).

// Loops over joints index several parallel per-joint arrays at once.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::IdentifyError;
use super::filter::{Butterworth, derivatives, filtfilt};
use super::log::RunLog;
use super::stats::{Uncertainty, estimate_holding_unidentifiable};
use crate::model::{BaseParameters, Dynamics, InertialRegressor, Robot};
use crate::rig::{ActuatorParams, FrictionModel, JointRigParams, RigParams};
use crate::scenario::Scenario;

/// A joint's row is left out when its speed is below this many friction smoothing widths
/// `v_eps`: there the friction model is steepest and the filtered velocity least exact.
pub const LOW_SPEED: f64 = 2.0;

/// How the linear least squares runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertialSettings {
    /// Cut-off of the zero-phase Butterworth filter [Hz]. Default 5 Hz: ten times the highest
    /// harmonic of `fuzzytrack excite`'s trajectories, and low enough that the noise left on
    /// the differentiated angles does not bias the estimates (noise on a regressor shrinks
    /// its coefficient by `var(noise) / var(signal)`: on the paper's twin 10 Hz loses 8 % of
    /// joint 2's rotor inertia, 5 Hz less than its standard error).
    pub cutoff_hz: f64,
    /// Its order.
    pub order: usize,
    /// Cut-off of the parallel filter [Hz]: the same zero-phase Butterworth (same order)
    /// applied to the torques and to every column of the regressor before decimation
    /// (Gautier 1997). Default 2 Hz: four times the highest harmonic of `fuzzytrack excite`'s
    /// trajectories. It removes what noise the derivative filter leaves on the acceleration
    /// (noise on a regressor column shrinks its coefficient by `var(noise) / var(signal)`; on
    /// the paper's twin the rotor inertias came out 1 to 1.5 % low with the 5 Hz derivative
    /// filter alone), and because both sides of the equation see it after the nonlinear
    /// functions (friction's sign, the Coriolis products) are formed, it biases nothing.
    pub parallel_hz: f64,
}

impl Default for InertialSettings {
    fn default() -> Self {
        Self {
            cutoff_hz: 5.0,
            order: 4,
            parallel_hz: 2.0,
        }
    }
}

/// Where the joint torques came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "scenario", derive(serde::Serialize))]
#[cfg_attr(feature = "scenario", serde(rename_all = "snake_case"))]
pub enum TorqueSource {
    /// The logged motor current, times `N K_t`.
    Current,
    /// The motor model driven by the logged command (voltage drive, no current logged).
    MotorModel,
    /// The torque drive's output for the logged command.
    TorqueDrive,
}

/// The result of the linear least squares.
#[derive(Debug, Clone)]
pub struct InertialFit {
    /// Names of the base parameters: each the combination of named parameters it stands for.
    pub names: Vec<String>,
    /// The scenario's values of them.
    pub nominal: Vec<f64>,
    /// The estimates.
    pub estimate: Vec<f64>,
    /// Standard errors, correlations and identifiability.
    pub uncertainty: Uncertainty,
    /// Parameters that never change a torque (a first link's mass, ...).
    pub no_effect: Vec<String>,
    /// Torque source per joint.
    pub torque_source: Vec<TorqueSource>,
    /// Rows used.
    pub rows: usize,
    /// Decimation factor.
    pub decimation: usize,
    /// Samples dropped at each end of each log.
    pub edge: usize,
    /// Filter cut-off [Hz].
    pub cutoff_hz: f64,
    /// Parallel filter cut-off [Hz].
    pub parallel_hz: f64,
    /// Residual standard deviation per joint [N m].
    pub residual_std: Vec<f64>,
    /// Condition number of the (unweighted) base regressor, as built from the data.
    pub condition: f64,
}

/// Names and columns of the identification regressor: the model's inertial parameters, then
/// per joint the rig's armature (DC-motor joints only), viscous and Coulomb friction.
#[derive(Debug, Clone)]
struct Columns {
    names: Vec<String>,
    model: usize,
    armature: Vec<Option<usize>>,
    viscous: Vec<usize>,
    coulomb: Vec<usize>,
    stiction: Vec<usize>,
}

impl Columns {
    fn new(robot: &Robot, rig: &RigParams) -> Self {
        let mut names = robot.inertial_param_names();
        let model = names.len();
        let n = rig.dof();
        let mut armature = Vec::with_capacity(n);
        for (i, j) in rig.joints.iter().enumerate() {
            if matches!(j.actuator, ActuatorParams::DcMotor { .. }) {
                armature.push(Some(names.len()));
                names.push(format!("rig.joint[{i}].armature"));
            } else {
                armature.push(None);
            }
        }
        let mut viscous = Vec::with_capacity(n);
        for i in 0..n {
            viscous.push(names.len());
            names.push(format!("rig.joint[{i}].friction.viscous"));
        }
        let mut coulomb = Vec::with_capacity(n);
        for i in 0..n {
            coulomb.push(names.len());
            names.push(format!("rig.joint[{i}].friction.coulomb"));
        }
        let mut stiction = Vec::with_capacity(n);
        for i in 0..n {
            stiction.push(names.len());
            names.push(format!("rig.joint[{i}].friction.static"));
        }
        Self {
            names,
            model,
            armature,
            viscous,
            coulomb,
            stiction,
        }
    }

    fn len(&self) -> usize {
        self.names.len()
    }

    /// The scenario's values of every column's parameter.
    fn nominal(&self, robot: &Robot, rig: &RigParams) -> Vec<f64> {
        let mut pi = robot.inertial_params();
        for j in &rig.joints {
            if matches!(j.actuator, ActuatorParams::DcMotor { .. }) {
                pi.push(j.actuator.armature_rigid());
            }
        }
        pi.extend(rig.joints.iter().map(|j| j.friction.viscous));
        pi.extend(rig.joints.iter().map(|j| j.friction.coulomb));
        pi.extend(rig.joints.iter().map(|j| j.friction.stiction));
        pi
    }

    /// The rows of one state into `w` (`dof x len`), with `y` the model regressor's buffer.
    #[allow(clippy::too_many_arguments)]
    fn rows(
        &self,
        robot: &Robot,
        data: &mut <Robot as Dynamics>::Data,
        rig: &RigParams,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        y: &mut DMatrix<f64>,
        w: &mut DMatrix<f64>,
    ) {
        robot.regressor(data, q, qd, qdd, y);
        w.fill(0.0);
        w.view_mut((0, 0), (y.nrows(), self.model)).copy_from(y);
        for (i, j) in rig.joints.iter().enumerate() {
            if let Some(c) = self.armature[i] {
                w[(i, c)] = qdd[i];
            }
            w[(i, self.viscous[i])] = qd[i];
            let (sliding, hump) = friction_shapes(j, qd[i]);
            w[(i, self.coulomb[i])] = sliding;
            w[(i, self.stiction[i])] = hump;
        }
    }
}

/// The velocity shapes of Coulomb and static friction in the scenario's friction model:
/// `F = F_c s(v) (1 - e(v)) + F_s s(v) e(v) + b v` with `e(v) = exp(-(v / v_s)²)` (the
/// Stribeck curve of [`crate::rig::friction`]).
fn friction_shapes(j: &JointRigParams, v: f64) -> (f64, f64) {
    let f = &j.friction;
    let s = match f.model {
        FrictionModel::Smooth => (v / f.zero_velocity).tanh(),
        FrictionModel::StickSlip => {
            if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
    };
    let e = (-(v / f.stribeck_velocity).powi(2)).exp();
    (s * (1.0 - e), s * e)
}

/// Rigid-gear armature of a DC-motor joint, whatever its backlash (for the nominal values).
trait RigidArmature {
    fn armature_rigid(&self) -> f64;
}

impl RigidArmature for ActuatorParams {
    fn armature_rigid(&self) -> f64 {
        match self {
            ActuatorParams::DcMotor { motor, gear, .. } => {
                gear.reflected_inertia(motor.rotor_inertia)
            }
            ActuatorParams::Torque(_) => 0.0,
        }
    }
}

/// Joint torques of one log, aligned in time with the central-difference acceleration, and
/// where they come from: `(part, k_w, source)` with `tau = filter(part) - k_w qd_f`.
///
/// A command is held over the period after its sample, so the acceleration's central
/// difference at `t_k` (the mean over the two periods around `t_k`) sees the held drive
/// output of both: `(v_(k-1) + v_k) / 2`. A logged current that jumps with the voltage (a
/// motor without inductance) is the value just after `t_k`, and gets the same correction.
fn torque_parts(scenario: &Scenario, log: &RunLog, i: usize) -> (Vec<f64>, f64, TorqueSource) {
    let j = &scenario.rig.joints[i];
    let delay = scenario.sim.computation_delay;
    let applied = |k: usize| {
        if delay {
            if k == 0 { 0.0 } else { log.command[i][k - 1] }
        } else {
            log.command[i][k]
        }
    };
    // The held drive output of period k, and its mean over periods k-1 and k.
    let held = |out: &dyn Fn(f64) -> f64| -> Vec<f64> {
        (0..log.len())
            .map(|k| out(j.dac.output(applied(k))))
            .collect()
    };
    let centred = |v: &[f64]| -> Vec<f64> {
        (0..v.len())
            .map(|k| {
                if k == 0 {
                    v[0]
                } else {
                    0.5 * (v[k - 1] + v[k])
                }
            })
            .collect()
    };
    match &j.actuator {
        ActuatorParams::DcMotor { drive, motor, gear } => {
            let n_kt = gear.ratio * motor.torque_constant;
            let k_v = n_kt / motor.resistance;
            let k_w = k_v * gear.ratio * motor.back_emf_constant;
            let v = held(&|u| drive.output(u));
            if let Some(current) = &log.current {
                let mut tau: Vec<f64> = current[i].iter().map(|c| n_kt * c).collect();
                if motor.inductance == 0.0 {
                    for k in 1..tau.len() {
                        tau[k] -= 0.5 * k_v * (v[k] - v[k - 1]);
                    }
                }
                (tau, 0.0, TorqueSource::Current)
            } else {
                let part = centred(&v).iter().map(|x| k_v * x).collect();
                (part, k_w, TorqueSource::MotorModel)
            }
        }
        ActuatorParams::Torque(drive) => (
            centred(&held(&|u| drive.output(u))),
            0.0,
            TorqueSource::TorqueDrive,
        ),
    }
}

/// The filtered signals of one log: per joint the angle, velocity, acceleration [rad, /s,
/// /s²] from the derivative filter and the aligned torque [N m] through the parallel filter.
struct Filtered {
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    qdd: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
}

fn filtered(
    scenario: &Scenario,
    log: &RunLog,
    filter: &Butterworth,
    parallel: &Butterworth,
    sources: &mut [TorqueSource],
) -> Filtered {
    let n = scenario.rig.dof();
    let dt = log.period();
    let mut out = Filtered {
        q: Vec::with_capacity(n),
        qd: Vec::with_capacity(n),
        qdd: Vec::with_capacity(n),
        tau: Vec::with_capacity(n),
    };
    for i in 0..n {
        let q_true: Vec<f64> = log.q_meas[i]
            .iter()
            .map(|&m| scenario.rig.joints[i].unmeasure(m))
            .collect();
        let f = filtfilt(filter, &q_true);
        let (d1, d2) = derivatives(&f, dt);
        let (part, k_w, source) = torque_parts(scenario, log, i);
        sources[i] = source;
        let tau: Vec<f64> = part.iter().zip(&d1).map(|(a, v)| a - k_w * v).collect();
        out.tau.push(filtfilt(parallel, &tau));
        out.q.push(f);
        out.qd.push(d1);
        out.qdd.push(d2);
    }
    out
}

/// The stacked rows of the base regressor: row-major values, torques and each row's joint.
#[derive(Default)]
struct Rows {
    w: Vec<f64>,
    tau: Vec<f64>,
    joint: Vec<usize>,
    edge: usize,
    decimation: usize,
}

/// The base parameters of the identification regressor, from random states (a property of
/// the model, not of the data, so the names do not change with the experiment).
fn base_parameters(scenario: &Scenario, cols: &Columns) -> BaseParameters {
    let (robot, rig) = (&scenario.robot, &scenario.rig);
    let n = robot.dof();
    let p = cols.len();
    let mut data = robot.make_data();
    let mut y = DMatrix::zeros(n, robot.inertial_param_count());
    let mut w = DMatrix::zeros(n, p);
    let samples = 2 * p / n.max(1) + 20;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut stack = DMatrix::zeros(n * samples, p);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for s in 0..samples {
        for i in 0..n {
            q[i] = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            qd[i] = rng.random_range(-2.0..2.0);
            qdd[i] = rng.random_range(-2.0..2.0);
        }
        cols.rows(robot, &mut data, rig, &q, &qd, &qdd, &mut y, &mut w);
        stack.view_mut((s * n, 0), (n, p)).copy_from(&w);
    }
    BaseParameters::from_stack(&stack, cols.names.clone())
}

/// The data rows of every log.
fn data_rows(
    scenario: &Scenario,
    logs: &[RunLog],
    settings: &InertialSettings,
    cols: &Columns,
    base: &BaseParameters,
    sources: &mut [TorqueSource],
) -> Result<Rows, IdentifyError> {
    let (robot, rig) = (&scenario.robot, &scenario.rig);
    let n = robot.dof();
    let mut data = robot.make_data();
    let mut y = DMatrix::zeros(n, robot.inertial_param_count());
    let mut w = DMatrix::zeros(n, cols.len());
    let mut wb = DMatrix::zeros(n, base.len());
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut rows = Rows::default();
    for log in logs {
        let rate = 1.0 / log.period();
        let design = |cutoff: f64, key: &str| {
            Butterworth::low_pass(settings.order, cutoff, rate).map_err(|e| IdentifyError::Param {
                key: key.into(),
                message: format!("{}: {}", log.origin, e.rule),
            })
        };
        let filter = design(settings.cutoff_hz, "--cutoff-hz")?;
        let parallel = design(settings.parallel_hz, "--parallel-hz")?;
        let f = filtered(scenario, log, &filter, &parallel, sources);
        // The derivative filter's end effects, spread inwards by the parallel filter.
        rows.edge = ((3.0 * rate / settings.cutoff_hz + 3.0 * rate / settings.parallel_hz).ceil()
            as usize)
            .max(1);
        rows.decimation = ((rate / (5.0 * settings.parallel_hz)).floor() as usize).max(1);
        let len = log.len();
        if len <= 2 * rows.edge {
            continue;
        }
        // Every column of every joint's row at every sample, then through the parallel filter.
        let mut columns = vec![vec![vec![0.0; len]; base.len()]; n];
        for k in 0..len {
            for i in 0..n {
                q[i] = f.q[i][k];
                qd[i] = f.qd[i][k];
                qdd[i] = f.qdd[i][k];
            }
            cols.rows(robot, &mut data, rig, &q, &qd, &qdd, &mut y, &mut w);
            base.select(&w, &mut wb);
            for i in 0..n {
                for c in 0..base.len() {
                    columns[i][c][k] = wb[(i, c)];
                }
            }
        }
        for joint in &mut columns {
            for column in joint.iter_mut() {
                *column = filtfilt(&parallel, column);
            }
        }
        let mut k = rows.edge;
        while k + rows.edge < len {
            for i in 0..n {
                if f.qd[i][k].abs() < LOW_SPEED * rig.joints[i].friction.zero_velocity {
                    continue;
                }
                rows.w.extend(columns[i].iter().map(|c| c[k]));
                rows.tau.push(f.tau[i][k]);
                rows.joint.push(i);
            }
            k += rows.decimation;
        }
    }
    Ok(rows)
}

/// The identification regressor of a scenario's arm and rig, reduced to its base
/// parameters: what an exciting trajectory is optimised for (see [`super::excite`]).
#[derive(Debug, Clone)]
pub struct IdentificationRegressor {
    robot: Robot,
    rig: RigParams,
    cols: Columns,
    base: BaseParameters,
    nominal: DVector<f64>,
}

/// Buffers of [`IdentificationRegressor::rows`].
#[derive(Debug, Clone)]
pub struct RegressorWorkspace {
    data: <Robot as Dynamics>::Data,
    y: DMatrix<f64>,
    w: DMatrix<f64>,
}

impl IdentificationRegressor {
    /// The regressor of `scenario`'s robot and rig.
    #[must_use]
    pub fn new(scenario: &Scenario) -> Self {
        let cols = Columns::new(&scenario.robot, &scenario.rig);
        let base = base_parameters(scenario, &cols);
        let nominal = DVector::from_vec(cols.nominal(&scenario.robot, &scenario.rig));
        Self {
            robot: scenario.robot.clone(),
            rig: scenario.rig.clone(),
            cols,
            base,
            nominal,
        }
    }

    /// Names of the base parameters.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        self.base.names()
    }

    /// Number of base parameters.
    #[must_use]
    pub fn len(&self) -> usize {
        self.base.len()
    }

    /// Whether there is no base parameter.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.base.len() == 0
    }

    /// Buffers for [`Self::rows`].
    #[must_use]
    pub fn workspace(&self) -> RegressorWorkspace {
        let n = self.robot.dof();
        RegressorWorkspace {
            data: self.robot.make_data(),
            y: DMatrix::zeros(n, self.robot.inertial_param_count()),
            w: DMatrix::zeros(n, self.cols.len()),
        }
    }

    /// The base rows at one state into `base_rows` (`dof x len`) and the joint torques
    /// with the scenario's values (rigid-body dynamics, armature, friction) into `tau` [N m].
    pub fn rows(
        &self,
        ws: &mut RegressorWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        base_rows: &mut DMatrix<f64>,
        tau: &mut [f64],
    ) {
        self.cols.rows(
            &self.robot,
            &mut ws.data,
            &self.rig,
            q,
            qd,
            qdd,
            &mut ws.y,
            &mut ws.w,
        );
        self.base.select(&ws.w, base_rows);
        for (i, t) in tau.iter_mut().enumerate() {
            *t = ws.w.row(i).dot(&self.nominal.transpose());
        }
    }
}

/// Least squares by SVD.
fn solve(a: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    a.clone()
        .svd(true, true)
        .solve(b, 1e-14)
        .expect("the SVD was computed with both factors")
}

/// Residual standard deviation per joint of `res` (one entry per row of `joint`).
fn per_joint_std(res: &DVector<f64>, joint: &[usize], n: usize) -> Vec<f64> {
    let mut sum = vec![0.0; n];
    let mut count = vec![0usize; n];
    for (row, &i) in joint.iter().enumerate() {
        sum[i] += res[row] * res[row];
        count[i] += 1;
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| (s / c.max(1) as f64).sqrt())
        .collect()
}

/// Fits the base parameters to `logs` of `scenario`'s robot and rig.
///
/// # Errors
/// [`IdentifyError::Param`] (`--cutoff-hz`) for a cut-off the logs' sampling cannot carry,
/// [`IdentifyError::Fit`] when the logs leave fewer rows than base parameters.
pub fn fit_inertial(
    scenario: &Scenario,
    logs: &[RunLog],
    settings: &InertialSettings,
) -> Result<InertialFit, IdentifyError> {
    let (robot, rig) = (&scenario.robot, &scenario.rig);
    let n = robot.dof();
    let cols = Columns::new(robot, rig);
    let base = base_parameters(scenario, &cols);
    let r = base.len();
    let mut sources = vec![TorqueSource::TorqueDrive; n];
    let rows = data_rows(scenario, logs, settings, &cols, &base, &mut sources)?;
    let m = rows.tau.len();
    if m <= r {
        return Err(IdentifyError::Fit {
            message: format!(
                "the logs leave {m} rows after dropping {} samples at each end, decimating by \
                 {} and leaving out the slow samples; {r} base parameters need more (longer \
                 logs, faster motion, or a higher --cutoff-hz)",
                rows.edge, rows.decimation
            ),
        });
    }
    let a = DMatrix::from_row_slice(m, r, &rows.w);
    let b = DVector::from_vec(rows.tau);
    let condition = {
        let sv = a.clone().svd(false, false).singular_values;
        let (hi, lo) = (sv.max(), sv.min());
        if lo > 0.0 { hi / lo } else { f64::INFINITY }
    };

    // Ordinary least squares, then weighted by each joint's residual standard deviation.
    let beta0 = solve(&a, &b);
    let sigma: Vec<f64> = per_joint_std(&(&b - &a * &beta0), &rows.joint, n)
        .into_iter()
        .map(|s| if s > 0.0 { s } else { 1.0 })
        .collect();
    let mut aw = a.clone();
    let mut bw = b.clone();
    for (row, &i) in rows.joint.iter().enumerate() {
        aw.row_mut(row).unscale_mut(sigma[i]);
        bw[row] /= sigma[i];
    }

    let names = base.names();
    let mut nominal = base.values(&cols.nominal(robot, rig));
    // Rounding noise of the combinations is zero.
    let largest = nominal.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for v in &mut nominal {
        if v.abs() < 1e-12 * largest {
            *v = 0.0;
        }
    }
    // Sizes: the nominal value, or for a nominal zero the value that would carry the whole
    // torque through that column alone.
    let b_rms = (bw.norm_squared() / m as f64).sqrt();
    let scale: Vec<f64> = (0..r)
        .map(|k| {
            let col_rms = (aw.column(k).norm_squared() / m as f64).sqrt();
            if nominal[k] != 0.0 {
                nominal[k].abs()
            } else if col_rms > 0.0 {
                b_rms / col_rms
            } else {
                1.0
            }
        })
        .collect();

    // The parameters the data do not determine stay at the scenario's values, the others are
    // fitted given them.
    let (estimate, uncertainty) =
        estimate_holding_unidentifiable(&aw, &bw, &nominal, &scale, &names);
    let beta = DVector::from_column_slice(&estimate);
    let residual_std = per_joint_std(&(&b - &a * &beta), &rows.joint, n);
    Ok(InertialFit {
        names,
        nominal,
        estimate,
        uncertainty,
        no_effect: base
            .no_effect
            .iter()
            .map(|&j| base.param_names()[j].clone())
            .collect(),
        torque_source: sources,
        rows: m,
        decimation: rows.decimation,
        edge: rows.edge,
        cutoff_hz: settings.cutoff_hz,
        parallel_hz: settings.parallel_hz,
        residual_std,
        condition,
    })
}
