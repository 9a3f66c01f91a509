//! The twin as a function of the parameters being identified: a scenario whose numbers at
//! some key paths are free, simulated open loop with a log's commands.
//!
//! A parameter is named by its key path in the scenario (`rig.joint[0].friction.coulomb`,
//! `rig.all.drive.gain` for one value shared by every joint, `robot.mass[1]`,
//! `initial.q_deg[0]`), the paths of `fuzzytrack sweep` (see [`crate::study::apply`]). For a
//! candidate `θ` the scenario's expanded table gets `θ` at those paths and is built and
//! validated as any scenario; a candidate that breaks a rule (a negative resistance, Coulomb
//! friction above static friction) is reported as such, never simulated.
//!
//! The simulated twin differs from the scenario's in two ways, both because the logs already
//! hold one realisation of them: the ADC draws no noise and does not quantise (the simulated
//! angle is the converter's expected reading, offset and gain error included), and the
//! commands come from a [`Playback`] of the log instead of a controller. The run lasts as long
//! as the log, on the scenario's sampling period, and the simulated angles are compared with
//! the logged ones at the log's times (linear interpolation between samples when the grids
//! differ).
//!
//! The initial state is the scenario's `[initial]` ([`InitialMode::Scenario`]), or the first
//! logged angle seen through the candidate's sensor, at rest ([`InitialMode::Log`]): on a
//! real rig, where the start is only known from the sensors.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use super::IdentifyError;
use super::log::RunLog;
use super::playback::Playback;
use crate::model::Robot;
use crate::scenario::{Scenario, ScenarioError, expand};
use crate::sim::{Channel, Outcome, Simulation};
use crate::study::apply::{self, KeyPath, Step};

/// Sections whose numbers can be identified: the rest do not act in a playback.
const FREE_ROOTS: &[&str] = &["robot", "rig", "initial"];

/// The scale of a parameter whose start value is zero.
pub const ZERO_START_SCALE: f64 = 1e-3;

/// A parameter to identify as given on the command line: `KEY` or `KEY=START`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Key path.
    pub key: String,
    /// Start value, when not the scenario's.
    pub start: Option<f64>,
}

impl std::str::FromStr for ParamSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once('=') {
            None => Ok(Self {
                key: s.trim().to_owned(),
                start: None,
            }),
            Some((k, v)) => {
                let start: f64 = v
                    .trim()
                    .parse()
                    .map_err(|_| format!("{s}: the start value {v:?} is not a number"))?;
                if !start.is_finite() {
                    return Err(format!("{s}: the start value must be finite"));
                }
                Ok(Self {
                    key: k.trim().to_owned(),
                    start: Some(start),
                })
            }
        }
    }
}

/// A free parameter of the twin.
#[derive(Debug, Clone, PartialEq)]
pub struct FitParam {
    /// Its key path as given.
    pub key: String,
    /// The concrete paths it sets (one per joint for `rig.all...`).
    pub(crate) targets: Vec<Vec<Step>>,
    /// The value in the scenario, if it has one.
    pub nominal: Option<f64>,
    /// Where the fit starts.
    pub start: f64,
    /// Its typical size: `|start|`, or [`ZERO_START_SCALE`] for a start at zero.
    pub scale: f64,
}

/// Where a simulated run starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "scenario", derive(serde::Serialize))]
#[cfg_attr(feature = "scenario", serde(rename_all = "snake_case"))]
pub enum InitialMode {
    /// The scenario's `[initial]`.
    #[default]
    Scenario,
    /// The first logged angle through the candidate's sensor, at rest.
    Log,
}

/// Why a candidate could not be simulated.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The scenario with these values breaks a rule.
    Invalid(String),
    /// The run diverged.
    Diverged(String),
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Invalid(m) | Self::Diverged(m) => f.write_str(m),
        }
    }
}

/// The twin with free parameters.
#[derive(Debug, Clone)]
pub struct Twin {
    table: Table,
    origin: String,
    base: Option<PathBuf>,
    params: Vec<FitParam>,
    initial: InitialMode,
    dof: usize,
}

impl Twin {
    /// The twin of `scenario` (whose relative file names are relative to `base`) with the
    /// parameters `specs` free.
    ///
    /// # Errors
    /// [`IdentifyError::Param`] naming the key when a path does not lead to a number of the
    /// scenario (or leads to a list), names a section that does not act in a playback, or is
    /// given twice; [`IdentifyError::Scenario`] when the scenario does not expand.
    pub fn new(
        scenario: &Scenario,
        base: Option<&Path>,
        specs: &[ParamSpec],
        initial: InitialMode,
    ) -> Result<Self, IdentifyError> {
        let mut table = expand(&scenario.source, &scenario.origin, base)?;
        table.remove("study");
        let dof = scenario.rig.dof();
        quiet_sensors(&mut table, dof);
        // The scenario's controllers do not act in a playback; one trivial one keeps the
        // table a valid scenario without building theirs (rule-base files, models) each time.
        let mut pd = Table::new();
        pd.insert("kind".into(), Value::String("pd".into()));
        pd.insert("name".into(), Value::String("playback".into()));
        pd.insert("kp".into(), Value::Float(0.0));
        pd.insert("kd".into(), Value::Float(0.0));
        table.insert("controller".into(), Value::Array(vec![Value::Table(pd)]));
        let mut params: Vec<FitParam> = Vec::with_capacity(specs.len());
        for spec in specs {
            let bad = |message: String| IdentifyError::Param {
                key: format!("--params {}", spec.key),
                message,
            };
            if params.iter().any(|p| p.key == spec.key) {
                return Err(bad("is given twice".into()));
            }
            let path = KeyPath::parse(&spec.key).map_err(bad)?;
            match path.steps.first() {
                Some(Step::Key(root)) if FREE_ROOTS.contains(&root.as_str()) => {}
                _ => {
                    return Err(bad(
                        "does not act when logged commands are played back: only robot.*, \
                         rig.* and initial.* can be identified"
                            .into(),
                    ));
                }
            }
            let targets = path.targets(&table);
            if targets.is_empty() {
                return Err(bad("names no joint".into()));
            }
            let mut nominal = None;
            for t in &targets {
                match apply::get(&table, t) {
                    Some(v @ (Value::Float(_) | Value::Integer(_))) => {
                        nominal.get_or_insert(apply::as_number(v).expect("a number"));
                    }
                    Some(Value::Array(_)) => {
                        return Err(bad(format!(
                            "{} is a list: name one element, e.g. {}[0]",
                            apply::render(t),
                            apply::render(t)
                        )));
                    }
                    Some(other) => {
                        return Err(bad(format!(
                            "{} holds {}, not a number",
                            apply::render(t),
                            other.type_str()
                        )));
                    }
                    None if spec.start.is_none() => {
                        return Err(bad(format!(
                            "{} is not in the scenario; give it a start value, {}=VALUE, if it \
                             is an optional key",
                            apply::render(t),
                            spec.key
                        )));
                    }
                    None => {}
                }
            }
            let start = spec.start.or(nominal).expect("checked above");
            params.push(FitParam {
                key: spec.key.clone(),
                targets,
                nominal,
                start,
                scale: if start == 0.0 {
                    ZERO_START_SCALE
                } else {
                    start.abs()
                },
            });
        }
        Ok(Self {
            table,
            origin: scenario.origin.clone(),
            base: base.map(Path::to_path_buf),
            params,
            initial,
            dof,
        })
    }

    /// The free parameters.
    #[must_use]
    pub fn params(&self) -> &[FitParam] {
        &self.params
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Where runs start.
    #[must_use]
    pub fn initial_mode(&self) -> InitialMode {
        self.initial
    }

    /// The start values.
    #[must_use]
    pub fn start(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.start).collect()
    }

    /// The expanded table with `theta` at the free parameters (sensor noise off, playback
    /// controller).
    ///
    /// # Errors
    /// Why a path cannot be set.
    pub fn table_at(&self, theta: &[f64]) -> Result<Table, String> {
        let mut t = self.table.clone();
        for (p, &x) in self.params.iter().zip(theta) {
            for target in &p.targets {
                apply::update(&mut t, target, self.dof, &mut |_| Ok(Value::Float(x)))
                    .map_err(|m| format!("{}: {m}", p.key))?;
            }
        }
        Ok(t)
    }

    /// The validated scenario at `theta`, set up to play back `log`: its duration covers the
    /// log and its initial state follows [`InitialMode`].
    ///
    /// # Errors
    /// [`Failure::Invalid`] with the scenario's message when a value breaks a rule.
    pub fn scenario_at(&self, theta: &[f64], log: &RunLog) -> Result<Scenario, Failure> {
        let mut t = self.table_at(theta).map_err(Failure::Invalid)?;
        // Validate with a one-period run; the real length is set below.
        if let Some(Value::Table(sim)) = t.get_mut("sim") {
            let period = sim.get("period").and_then(apply::as_number).unwrap_or(1e-3);
            sim.insert("duration".into(), Value::Float(period));
        }
        let mut s = Scenario::from_table(t, &self.origin, self.base.as_deref())
            .map_err(|e| Failure::Invalid(describe(&e, &self.params, theta)))?;
        let dt = s.sim.period;
        let span = log.duration() / dt;
        s.sim.duration = (span + 1e-6).ceil().max(0.0) * dt + dt;
        if self.initial == InitialMode::Log {
            for i in 0..self.dof {
                s.initial.q[i] = s.rig.joints[i].unmeasure(log.q_meas[i][0]);
                s.initial.qd[i] = 0.0;
            }
        }
        Ok(s)
    }

    /// The simulated measured angles at `theta` at the times of `log`, per joint [rad].
    ///
    /// # Errors
    /// A [`Failure`] when the candidate is invalid or its run diverges.
    pub fn simulate(&self, theta: &[f64], log: &RunLog) -> Result<Vec<Vec<f64>>, Failure> {
        let s = self.scenario_at(theta, log)?;
        let dt = s.sim.period;
        let mut sim = Simulation::new(s.robot, s.rig, s.trajectory, s.initial, s.sim)
            .map_err(|e| Failure::Invalid(e.to_string()))?;
        let mut playback = Playback::new(&log.time, &log.command);
        let outcome = run(&mut sim, &mut playback);
        if let Outcome::Diverged { .. } = outcome {
            return Err(Failure::Diverged(outcome.to_string()));
        }
        let slog = sim.log();
        let t0 = log.time[0];
        Ok((0..self.dof)
            .map(|i| {
                let q = slog.series(Channel::QMeas, i);
                log.time
                    .iter()
                    .map(|&t| interpolate(q, (t - t0) / dt))
                    .collect()
            })
            .collect())
    }

    /// The residuals `simulated - logged` of every log, joint after joint, into `out`.
    ///
    /// # Errors
    /// The first [`Failure`].
    pub fn residuals(&self, theta: &[f64], logs: &[RunLog]) -> Result<Vec<f64>, Failure> {
        use rayon::prelude::*;
        let sims: Vec<Result<Vec<Vec<f64>>, Failure>> =
            logs.par_iter().map(|l| self.simulate(theta, l)).collect();
        let mut out = Vec::with_capacity(logs.iter().map(|l| l.len() * l.dof()).sum());
        for (sim, log) in sims.into_iter().zip(logs) {
            let sim = sim?;
            for (s, m) in sim.iter().zip(&log.q_meas) {
                out.extend(s.iter().zip(m).map(|(a, b)| a - b));
            }
        }
        Ok(out)
    }
}

/// Runs the playback (the controller's joint count is the plant's by construction).
fn run(sim: &mut Simulation<Robot>, playback: &mut Playback) -> Outcome {
    sim.run(playback)
        .expect("the playback drives as many joints as the log, checked against the robot")
}

/// `q[k]` at fractional index `x`, linear between samples, held beyond the ends.
fn interpolate(q: &[f64], x: f64) -> f64 {
    let last = q.len().saturating_sub(1);
    let k = x.round();
    if (x - k).abs() < 1e-6 {
        return q[(k.max(0.0) as usize).min(last)];
    }
    let k0 = (x.floor().max(0.0) as usize).min(last);
    let k1 = (k0 + 1).min(last);
    let f = (x - k0 as f64).clamp(0.0, 1.0);
    q[k0] + f * (q[k1] - q[k0])
}

/// Sensor noise off and ADC quantisation off on every potentiometer channel.
fn quiet_sensors(table: &mut Table, dof: usize) {
    for i in 0..dof {
        for (key, v) in [
            ("noise_rms_volts", Value::Float(0.0)),
            ("adc_bits", Value::Integer(0)),
        ] {
            let path = vec![
                Step::Key("rig".into()),
                Step::Key("joint".into()),
                Step::Index(i),
                Step::Key("sensor".into()),
                Step::Key(key.into()),
            ];
            let is_pot = apply::get(table, &path[..4])
                .and_then(|s| s.get("kind"))
                .and_then(Value::as_str)
                == Some("potentiometer");
            if is_pot {
                let _ = apply::update(table, &path, dof, &mut |_| Ok(v.clone()));
            }
        }
    }
}

/// A scenario error at a candidate, with the candidate's values.
fn describe(e: &ScenarioError, params: &[FitParam], theta: &[f64]) -> String {
    let values: Vec<String> = params
        .iter()
        .zip(theta)
        .map(|(p, x)| format!("{} = {x}", p.key))
        .collect();
    format!("{e} (at {})", values.join(", "))
}
