//! Exciting trajectories for identification: a finite Fourier series per joint
//! ([`crate::trajectory::Fourier`], Swevers et al. 1997) whose coefficients minimise the
//! condition number of the identification regressor ([`super::inertial`]) over one period,
//! within the scenario's joint, velocity and command limits.
//!
//! **Parametrisation.** Joint `i` follows `q_i(t) = q0_i + Σ_{l=1..L} (a_il sin(l ω t) +
//! b_il cos(l ω t))`, `ω = 2 π f`. It starts (and, over whole periods, ends) at rest: the last
//! harmonic's coefficients are fixed by `Σ_l l a_il = 0` (zero velocity at `t = 0`) and
//! `Σ_l l² b_il = 0` (zero acceleration), so the arm can start from `q_i(0)` at rest. The free
//! coefficients are searched in the box `|a_il|, |b_il| <= min(span_i / 2, qd_max,i / (l ω))
//! / L`, the offsets within the position limits.
//!
//! **Cost.** `log10 cond(W)` with `W` the base regressor stacked over `samples` instants of
//! one period (a joint's row left out where it moves slower than the inertial least squares
//! uses), plus `10 Σ` of the relative violations of each limit: the position range
//! (`[safety] position_min_deg/max_deg`, else ±90° about the scenario's start), the speed
//! (`[safety] velocity_max_deg_s`, else the motor's no-load speed through the gear) and the
//! command that the nominal model needs (`[safety] command_max`, else the DAC's and the
//! drive's limits), times a margin that leaves the controller room to correct errors:
//! `u = (R / (N K_t) tau + N K_e qd) / k_a` for a DC-motor joint (inductance neglected,
//! dead zone added), `u = tau / k_t` for a torque drive, with `tau` the nominal inverse
//! dynamics with armature and friction. The search is argmin's particle swarm
//! ([`crate::tune::optimize`]) with an exact budget and a seed.

use nalgebra::DMatrix;

use super::IdentifyError;
use super::inertial::{IdentificationRegressor, LOW_SPEED};
use crate::rig::ActuatorParams;
use crate::scenario::Scenario;
use crate::tune::OptimizerSettings;
use crate::tune::optimize;

/// Weight of the relative limit violations in the cost.
const PENALTY: f64 = 10.0;

/// How the excitation is searched.
#[derive(Debug, Clone, PartialEq)]
pub struct ExciteSettings {
    /// Harmonics per joint `L`.
    pub harmonics: usize,
    /// Base frequency `f` [Hz]: the period `1 / f` is the length of one excitation.
    pub frequency_hz: f64,
    /// Instants per period at which the regressor is stacked.
    pub samples: usize,
    /// Evaluations of the cost.
    pub budget: usize,
    /// Particles of the swarm.
    pub particles: usize,
    /// Seed of the swarm.
    pub seed: u64,
    /// Fraction of the command limit the nominal model may use.
    pub command_margin: f64,
    /// Position limits per joint [rad]; `None`: from the scenario.
    pub position_min: Option<Vec<f64>>,
    /// ...
    pub position_max: Option<Vec<f64>>,
    /// Speed limit per joint [rad/s]; `None`: from the scenario.
    pub velocity_max: Option<Vec<f64>>,
}

impl Default for ExciteSettings {
    fn default() -> Self {
        Self {
            harmonics: 5,
            frequency_hz: 0.1,
            samples: 250,
            budget: 6000,
            particles: 40,
            seed: 1,
            command_margin: 0.7,
            position_min: None,
            position_max: None,
            velocity_max: None,
        }
    }
}

/// The limits an excitation must keep, per joint.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Limits {
    /// [rad]
    pub position_min: Vec<f64>,
    /// [rad]
    pub position_max: Vec<f64>,
    /// [rad/s]
    pub velocity_max: Vec<f64>,
    /// [command unit], the margin applied.
    pub command_max: Vec<f64>,
}

/// One joint's series.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JointSeries {
    /// `q0` [rad].
    pub offset: f64,
    /// `a_l` [rad].
    pub sin: Vec<f64>,
    /// `b_l` [rad].
    pub cos: Vec<f64>,
}

impl JointSeries {
    /// Position, velocity and acceleration at `t` [s] for angular frequency `omega`.
    #[must_use]
    pub fn sample(&self, omega: f64, t: f64) -> (f64, f64, f64) {
        let (mut q, mut qd, mut qdd) = (self.offset, 0.0, 0.0);
        for (l, (a, b)) in self.sin.iter().zip(&self.cos).enumerate() {
            let w = (l + 1) as f64 * omega;
            let (s, c) = (w * t).sin_cos();
            q += a * s + b * c;
            qd += w * (a * c - b * s);
            qdd -= w * w * (a * s + b * c);
        }
        (q, qd, qdd)
    }
}

/// What the excitation reaches.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Reach {
    /// Condition number of the stacked base regressor.
    pub condition: f64,
    /// Lowest and highest angle per joint [rad].
    pub position_min: Vec<f64>,
    /// ...
    pub position_max: Vec<f64>,
    /// Highest speed per joint [rad/s].
    pub velocity_max: Vec<f64>,
    /// Highest command the nominal model needs per joint [command unit].
    pub command_max: Vec<f64>,
    /// Sum of the relative limit violations (0: within every limit).
    pub violation: f64,
}

/// An exciting trajectory.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Excitation {
    /// Base frequency [Hz].
    pub frequency_hz: f64,
    /// Series per joint.
    pub joints: Vec<JointSeries>,
    /// The limits it was searched within.
    pub limits: Limits,
    /// What it reaches.
    pub reach: Reach,
    /// The base parameters it excites.
    pub base_parameters: Vec<String>,
    /// Evaluations made.
    pub evaluations: usize,
}

/// The limits of `scenario` for `settings`.
///
/// # Errors
/// [`IdentifyError::Param`] naming the option or key when a limit is missing, not finite or
/// empty.
pub fn limits(scenario: &Scenario, settings: &ExciteSettings) -> Result<Limits, IdentifyError> {
    let n = scenario.rig.dof();
    let bad = |key: &str, message: String| IdentifyError::Param {
        key: key.into(),
        message,
    };
    let per_joint = |v: &Option<Vec<f64>>, key: &str| -> Result<Option<Vec<f64>>, IdentifyError> {
        match v {
            Some(v) if v.len() != n => Err(bad(key, format!("{} values for {n} joints", v.len()))),
            Some(v) if v.iter().any(|x| !x.is_finite()) => {
                Err(bad(key, "every value must be finite".into()))
            }
            other => Ok(other.clone()),
        }
    };
    let safety = &scenario.safety;
    let q0 = &scenario.initial.q;
    let half = 90f64.to_radians();
    let position_min = per_joint(&settings.position_min, "--position-min-deg")?
        .or_else(|| safety.position_min.clone())
        .unwrap_or_else(|| q0.iter().map(|q| q - half).collect());
    let position_max = per_joint(&settings.position_max, "--position-max-deg")?
        .or_else(|| safety.position_max.clone())
        .unwrap_or_else(|| q0.iter().map(|q| q + half).collect());
    for i in 0..n {
        if position_min[i] >= position_max[i] {
            return Err(bad(
                "--position-min-deg",
                format!(
                    "joint {}: the range [{}, {}] deg is empty",
                    i + 1,
                    position_min[i].to_degrees(),
                    position_max[i].to_degrees()
                ),
            ));
        }
    }
    let velocity_max = match per_joint(&settings.velocity_max, "--velocity-max-deg-s")? {
        Some(v) => v,
        None => match &safety.velocity_max {
            Some(v) => v.clone(),
            None => scenario
                .rig
                .joints
                .iter()
                .enumerate()
                .map(|(i, j)| match &j.actuator {
                    ActuatorParams::DcMotor { drive, motor, gear } => {
                        Ok(drive.supply / (motor.back_emf_constant * gear.ratio))
                    }
                    ActuatorParams::Torque(_) => Err(bad(
                        "--velocity-max-deg-s",
                        format!(
                            "joint {} has a torque drive: give its speed limit (or [safety] \
                             velocity_max_deg_s)",
                            i + 1
                        ),
                    )),
                })
                .collect::<Result<_, _>>()?,
        },
    };
    if velocity_max.iter().any(|v| *v <= 0.0) {
        return Err(bad(
            "--velocity-max-deg-s",
            "every speed limit must be positive".into(),
        ));
    }
    let command_max: Vec<f64> = (0..n)
        .map(|i| {
            let j = &scenario.rig.joints[i];
            let mut limit = f64::INFINITY;
            if let Some(l) = j.dac.limit {
                limit = limit.min(l);
            }
            match &j.actuator {
                ActuatorParams::DcMotor { drive, .. } => {
                    limit = limit.min(drive.supply / drive.gain + drive.dead_zone);
                }
                ActuatorParams::Torque(d) => {
                    if let Some(l) = d.limit {
                        limit = limit.min(l / d.gain);
                    }
                }
            }
            if let Some(c) = &safety.command_max {
                limit = limit.min(c[i]);
            }
            limit * settings.command_margin
        })
        .collect();
    Ok(Limits {
        position_min,
        position_max,
        velocity_max,
        command_max,
    })
}

/// The command joint `i` needs for torque `tau` at speed `qd` (nominal model).
fn command(scenario: &Scenario, i: usize, tau: f64, qd: f64) -> f64 {
    match &scenario.rig.joints[i].actuator {
        ActuatorParams::DcMotor { drive, motor, gear } => {
            let v = motor.resistance / (gear.ratio * motor.torque_constant) * tau
                + gear.ratio * motor.back_emf_constant * qd;
            let u = v / drive.gain;
            u + drive.dead_zone.copysign(u)
        }
        ActuatorParams::Torque(d) => tau / d.gain,
    }
}

/// Evaluates excitations: the stacked regressor's condition and the limits.
struct Evaluator<'a> {
    scenario: &'a Scenario,
    regressor: IdentificationRegressor,
    limits: Limits,
    omega: f64,
    samples: usize,
}

impl Evaluator<'_> {
    fn reach(&self, joints: &[JointSeries]) -> Reach {
        let n = joints.len();
        let r = self.regressor.len();
        let mut ws = self.regressor.workspace();
        let mut stack = DMatrix::zeros(n * self.samples, r);
        let mut rows = DMatrix::zeros(n, r);
        let mut tau = vec![0.0; n];
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut reach = Reach {
            condition: f64::INFINITY,
            position_min: vec![f64::INFINITY; n],
            position_max: vec![f64::NEG_INFINITY; n],
            velocity_max: vec![0.0; n],
            command_max: vec![0.0; n],
            violation: 0.0,
        };
        let period = std::f64::consts::TAU / self.omega;
        for k in 0..self.samples {
            let t = period * k as f64 / self.samples as f64;
            for (i, s) in joints.iter().enumerate() {
                (q[i], qd[i], qdd[i]) = s.sample(self.omega, t);
            }
            self.regressor
                .rows(&mut ws, &q, &qd, &qdd, &mut rows, &mut tau);
            // The identification leaves out the slow samples of a joint (see
            // `inertial::LOW_SPEED`); a zero row leaves the singular values as they are.
            for (i, (v, j)) in qd.iter().zip(&self.scenario.rig.joints).enumerate() {
                if v.abs() < LOW_SPEED * j.friction.zero_velocity {
                    rows.row_mut(i).fill(0.0);
                }
            }
            stack.view_mut((k * n, 0), (n, r)).copy_from(&rows);
            for i in 0..n {
                reach.position_min[i] = reach.position_min[i].min(q[i]);
                reach.position_max[i] = reach.position_max[i].max(q[i]);
                reach.velocity_max[i] = reach.velocity_max[i].max(qd[i].abs());
                let u = command(self.scenario, i, tau[i], qd[i]).abs();
                reach.command_max[i] = reach.command_max[i].max(u);
            }
        }
        let sv = stack.svd(false, false).singular_values;
        let (hi, lo) = (sv.max(), sv.min());
        reach.condition = if lo > 0.0 { hi / lo } else { f64::INFINITY };
        let l = &self.limits;
        for i in 0..n {
            let span = l.position_max[i] - l.position_min[i];
            reach.violation += (l.position_min[i] - reach.position_min[i]).max(0.0) / span
                + (reach.position_max[i] - l.position_max[i]).max(0.0) / span
                + (reach.velocity_max[i] / l.velocity_max[i] - 1.0).max(0.0)
                + (reach.command_max[i] / l.command_max[i] - 1.0).max(0.0);
        }
        reach
    }

    fn cost(&self, joints: &[JointSeries]) -> f64 {
        let r = self.reach(joints);
        let c = if r.condition.is_finite() {
            r.condition.log10()
        } else {
            20.0
        };
        c + PENALTY * r.violation
    }
}

/// The series of a point of the unit cube: per joint the offset, then `L - 1` sine and
/// `L - 1` cosine coefficients; the last harmonic keeps the start at rest.
fn decode(x: &[f64], limits: &Limits, harmonics: usize, omega: f64) -> Vec<JointSeries> {
    let n = limits.position_min.len();
    let per = 2 * harmonics - 1;
    let ll = harmonics as f64;
    (0..n)
        .map(|i| {
            let v = &x[i * per..(i + 1) * per];
            let (lo, hi) = (limits.position_min[i], limits.position_max[i]);
            let offset = lo + (hi - lo) * v[0];
            let mut sin = Vec::with_capacity(harmonics);
            let mut cos = Vec::with_capacity(harmonics);
            for l in 1..harmonics {
                let bound = ((hi - lo) / 2.0).min(limits.velocity_max[i] / (l as f64 * omega)) / ll;
                sin.push(bound * (2.0 * v[l] - 1.0));
                cos.push(bound * (2.0 * v[harmonics - 1 + l] - 1.0));
            }
            let a_last = -sin
                .iter()
                .enumerate()
                .map(|(k, a)| (k + 1) as f64 * a)
                .sum::<f64>()
                / ll;
            let b_last = -cos
                .iter()
                .enumerate()
                .map(|(k, b)| ((k + 1) as f64).powi(2) * b)
                .sum::<f64>()
                / (ll * ll);
            sin.push(a_last);
            cos.push(b_last);
            JointSeries { offset, sin, cos }
        })
        .collect()
}

/// Searches an exciting trajectory for `scenario`.
///
/// # Errors
/// [`IdentifyError::Param`] for settings or limits that cannot be used,
/// [`IdentifyError::Fit`] when the swarm fails.
pub fn excite(scenario: &Scenario, settings: &ExciteSettings) -> Result<Excitation, IdentifyError> {
    let bad = |key: &str, message: &str| IdentifyError::Param {
        key: key.into(),
        message: message.into(),
    };
    if settings.harmonics < 2 {
        return Err(bad(
            "--harmonics",
            "needs at least 2 (the last one keeps the start at rest)",
        ));
    }
    if !(settings.frequency_hz.is_finite() && settings.frequency_hz > 0.0) {
        return Err(bad("--frequency-hz", "must be a positive number"));
    }
    if !(settings.command_margin > 0.0 && settings.command_margin <= 1.0) {
        return Err(bad("--command-margin", "must lie in (0, 1]"));
    }
    let regressor = IdentificationRegressor::new(scenario);
    let n = scenario.rig.dof();
    if settings.samples * n <= regressor.len() {
        return Err(bad(
            "--samples",
            "too few instants for the number of base parameters",
        ));
    }
    let limits = limits(scenario, settings)?;
    let omega = std::f64::consts::TAU * settings.frequency_hz;
    let base_parameters = regressor.names();
    let eval = Evaluator {
        scenario,
        regressor,
        limits: limits.clone(),
        omega,
        samples: settings.samples,
    };
    let dim = n * (2 * settings.harmonics - 1);
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut used = 0;
    // The swarm alone, for the whole budget (no Nelder–Mead polish).
    let pso = OptimizerSettings {
        particles: settings.particles,
        polish: 0.0,
        ..OptimizerSettings::default()
    };
    let mut evaluate = |_first: usize, _generation: usize, xs: &[Vec<f64>]| {
        use rayon::prelude::*;
        let costs: Vec<f64> = xs
            .par_iter()
            .map(|x| eval.cost(&decode(x, &eval.limits, settings.harmonics, omega)))
            .collect();
        for (x, &c) in xs.iter().zip(&costs) {
            if best.as_ref().is_none_or(|(b, _)| c < *b) {
                best = Some((c, x.clone()));
            }
        }
        used += xs.len();
        Ok::<_, std::convert::Infallible>(costs)
    };
    optimize::minimize(dim, settings.budget, &pso, settings.seed, &mut evaluate).map_err(|e| {
        IdentifyError::Fit {
            message: e.to_string(),
        }
    })?;
    let (_, x) = best.ok_or_else(|| IdentifyError::Fit {
        message: "no evaluation was made".into(),
    })?;
    let joints = decode(&x, &limits, settings.harmonics, omega);
    let reach = eval.reach(&joints);
    Ok(Excitation {
        frequency_hz: settings.frequency_hz,
        joints,
        limits,
        reach,
        base_parameters,
        evaluations: used,
    })
}

/// The scenario `scenario` (its own text, comments kept) with the excitation as its reference
/// for `periods` periods: `[trajectory]` replaced by one `fourier` series per joint, `[initial]`
/// at the series' start at rest, `[sim] duration` the periods' length, and a header of
/// comment lines saying how it was found.
///
/// # Errors
/// [`IdentifyError::Param`] when the text cannot be edited or the result does not read back.
pub fn excitation_scenario(
    scenario: &Scenario,
    base: Option<&std::path::Path>,
    ex: &Excitation,
    periods: usize,
) -> Result<String, IdentifyError> {
    use toml_edit::{Array, ArrayOfTables, DocumentMut, Item, Table, value};
    let bad = |message: String| IdentifyError::Param {
        key: "SCENARIO".into(),
        message,
    };
    let mut doc: DocumentMut = scenario
        .source
        .parse()
        .map_err(|e| bad(format!("{}: cannot be edited: {e}", scenario.origin)))?;
    let duration = periods as f64 / ex.frequency_hz;
    let omega = std::f64::consts::TAU * ex.frequency_hz;
    let round = |x: f64| (x * 1e9).round() / 1e9;
    let mut joints = ArrayOfTables::new();
    for s in &ex.joints {
        let mut t = Table::new();
        t.insert("kind", value("fourier"));
        t.insert("offset_deg", value(round(s.offset.to_degrees())));
        t.insert("frequency_hz", value(ex.frequency_hz));
        let deg = |v: &[f64]| -> Array { v.iter().map(|x| round(x.to_degrees())).collect() };
        t.insert("sin_deg", value(deg(&s.sin)));
        t.insert("cos_deg", value(deg(&s.cos)));
        t.insert("duration", value(duration));
        joints.push(t);
    }
    let mut trajectory = Table::new();
    trajectory.set_implicit(true);
    trajectory.insert("joint", Item::ArrayOfTables(joints));
    doc.insert("trajectory", Item::Table(trajectory));
    // The start of the written (rounded) series, read back below.
    let mut initial = Table::new();
    let q0: Array = ex
        .joints
        .iter()
        .map(|s| {
            let r = JointSeries {
                offset: round(s.offset.to_degrees()).to_radians(),
                sin: s
                    .sin
                    .iter()
                    .map(|x| round(x.to_degrees()).to_radians())
                    .collect(),
                cos: s
                    .cos
                    .iter()
                    .map(|x| round(x.to_degrees()).to_radians())
                    .collect(),
            };
            round(r.sample(omega, 0.0).0.to_degrees())
        })
        .collect();
    initial.insert("q_deg", value(q0));
    initial.insert(
        "qd_deg_s",
        value(ex.joints.iter().map(|_| 0.0).collect::<Array>()),
    );
    doc.insert("initial", Item::Table(initial));
    let sim = doc
        .get_mut("sim")
        .and_then(Item::as_table_like_mut)
        .ok_or_else(|| bad(format!("{}: has no [sim] table", scenario.origin)))?;
    sim.insert("duration", value(duration));
    if let Some(meta) = doc.get_mut("scenario").and_then(Item::as_table_like_mut) {
        meta.insert("name", value(format!("{}-excite", scenario.name)));
        meta.insert(
            "description",
            value(format!(
                "exciting trajectory for identification on {}",
                scenario.name
            )),
        );
    }
    if let Some(m) = doc.get_mut("metrics").and_then(Item::as_table_like_mut)
        && m.get("window_start")
            .and_then(Item::as_float)
            .is_some_and(|w| w >= duration)
    {
        m.insert("window_start", value(0.0));
    }
    let l = &ex.limits;
    let r = &ex.reach;
    let list = |v: &[f64], deg: bool| {
        v.iter()
            .map(|x| {
                crate::model::base_params::significant(if deg { x.to_degrees() } else { *x }, 4)
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let header = [
        format!(
            "Exciting trajectory by fuzzytrack excite from {}: {} harmonics per joint at {} Hz, {} periods ({} s).",
            scenario.origin,
            ex.joints.first().map_or(0, |s| s.sin.len()),
            ex.frequency_hz,
            periods,
            duration
        ),
        format!(
            "Condition number of the base regressor ({} parameters): {}.",
            ex.base_parameters.len(),
            crate::model::base_params::significant(r.condition, 4)
        ),
        format!(
            "Angles [deg]: {} to {} (limits {} to {}).",
            list(&r.position_min, true),
            list(&r.position_max, true),
            list(&l.position_min, true),
            list(&l.position_max, true)
        ),
        format!(
            "Speed [deg/s]: up to {} (limits {}).",
            list(&r.velocity_max, true),
            list(&l.velocity_max, true)
        ),
        format!(
            "Command of the nominal model: up to {} (limits with margin {}).",
            list(&r.command_max, false),
            list(&l.command_max, false)
        ),
    ];
    let mut text = String::new();
    for h in header {
        text.push_str("# ");
        text.push_str(&h);
        text.push('\n');
    }
    text.push('\n');
    text.push_str(&doc.to_string());
    Scenario::from_toml_in(&text, &format!("{} (excite)", scenario.origin), base)
        .map_err(|e| bad(format!("the excitation scenario does not read back: {e}")))?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoded_series_start_at_rest() {
        let limits = Limits {
            position_min: vec![-1.0, -0.5],
            position_max: vec![1.0, 0.8],
            velocity_max: vec![2.0, 3.0],
            command_max: vec![5.0, 5.0],
        };
        let omega = std::f64::consts::TAU * 0.1;
        let x: Vec<f64> = (0..18).map(|k| ((k * 37 % 11) as f64) / 10.0).collect();
        for s in decode(&x, &limits, 5, omega) {
            let (_, qd, qdd) = s.sample(omega, 0.0);
            assert!(qd.abs() < 1e-14 && qdd.abs() < 1e-14, "{qd} {qdd}");
            // And again after one period.
            let (_, qd, qdd) = s.sample(omega, 10.0);
            assert!(qd.abs() < 1e-12 && qdd.abs() < 1e-12, "{qd} {qdd}");
        }
    }
}
