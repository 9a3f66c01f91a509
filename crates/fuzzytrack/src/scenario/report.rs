//! The results of running a scenario's controllers: the runs themselves ([`RunResult`],
//! [`run_one`], [`run_all`]) and the data model of the command line's `results.json`
//! ([`Results`], built by [`results`]). One implementation, shared by the command line and the
//! Python package, so that both report the same numbers under the same keys.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::Serialize;

use super::{NamedController, Scenario};
use crate::control::Controller;
use crate::metrics::{self, CommandMetrics, ErrorMetrics, JointMetrics};
use crate::rig::ActuatorParams;
use crate::sim::{Channel, Log, LogSink, Outcome};

/// One controller's run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Controller name.
    pub name: String,
    /// How it ended.
    pub outcome: Outcome,
    /// Per-joint measures.
    pub metrics: Vec<JointMetrics>,
    /// Samples the run went through (the log's length when it was recorded).
    pub samples: usize,
    /// The recording; empty for a run under [`Record::Metrics`].
    pub log: Log,
    /// Wall-clock time of the simulation [s].
    pub wall_seconds: f64,
    /// Per joint, the relative spread of each measure under perturbations the model cannot
    /// resolve ([`add_spreads`], `compare --digits`, see [`crate::study::digits`]); `None`
    /// unless asked for.
    pub spread: Option<Vec<JointMetrics>>,
}

/// What a run keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Record {
    /// Every sample in the run's [`Log`], the measures from it.
    Log,
    /// Only the measures, computed as the run goes ([`metrics::OnlineMetrics`], the same
    /// numbers to the bit): memory independent of the run's length.
    Metrics,
}

/// Runs the given controllers of `scenario`, in parallel (one thread per controller, at most
/// the machine's parallelism at a time), in the order given.
#[must_use]
pub fn run_all(scenario: &Scenario, controllers: &[&NamedController]) -> Vec<RunResult> {
    run_all_with(scenario, controllers, Record::Log, None)
}

/// [`run_all`], keeping what `record` says.
#[must_use]
pub fn run_all_keeping(
    scenario: &Scenario,
    controllers: &[&NamedController],
    record: Record,
) -> Vec<RunResult> {
    run_all_with(scenario, controllers, record, None)
}

/// [`run_all`], cancelled when `cancel` is set: runs in flight end as
/// [`Outcome::Stopped`] (see [`Simulation::run_until`](crate::sim::Simulation::run_until)),
/// runs not yet started are not returned. The results of runs that were not cancelled are
/// those of [`run_all`], to the bit.
#[must_use]
pub fn run_all_until(
    scenario: &Scenario,
    controllers: &[&NamedController],
    cancel: &AtomicBool,
) -> Vec<RunResult> {
    run_all_with(scenario, controllers, Record::Log, Some(cancel))
}

fn run_all_with(
    scenario: &Scenario,
    controllers: &[&NamedController],
    record: Record,
    cancel: Option<&AtomicBool>,
) -> Vec<RunResult> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results: Vec<Option<RunResult>> = (0..controllers.len()).map(|_| None).collect();
    for chunk_start in (0..controllers.len()).step_by(threads.max(1)) {
        if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            break;
        }
        let chunk = &controllers[chunk_start..(chunk_start + threads).min(controllers.len())];
        std::thread::scope(|s| {
            let handles: Vec<_> = chunk
                .iter()
                .map(|c| s.spawn(move || run_one_with(scenario, c, record, cancel)))
                .collect();
            for (i, h) in handles.into_iter().enumerate() {
                results[chunk_start + i] = Some(h.join().expect("a simulation thread panicked"));
            }
        });
    }
    results.into_iter().flatten().collect()
}

/// Runs the given controllers of `scenario` as [`run_all`] does, handing every row of run `k`
/// to `sinks[k]` (a streamed time series, the data of a figure) instead of keeping it: each
/// result has its measures (computed as the run goes, [`metrics::OnlineMetrics`], the same
/// numbers to the bit as [`run_all`]'s) and an empty log, so the memory of the runs does not
/// depend on their length. Returns each result with its sink.
///
/// # Panics
/// If `sinks` and `controllers` differ in length.
#[must_use]
pub fn run_all_into<S: LogSink + Send>(
    scenario: &Scenario,
    controllers: &[&NamedController],
    sinks: Vec<S>,
) -> Vec<(RunResult, S)> {
    assert_eq!(sinks.len(), controllers.len(), "one sink per controller");
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut pending: Vec<_> = controllers.iter().zip(sinks).collect();
    let mut results = Vec::with_capacity(pending.len());
    while !pending.is_empty() {
        let rest = pending.split_off(threads.min(pending.len()));
        std::thread::scope(|s| {
            let handles: Vec<_> = pending
                .drain(..)
                .map(|(c, mut sink)| {
                    s.spawn(move || {
                        let mut controller = c.instantiate().expect("validated with the scenario");
                        let r = run_controller_into(scenario, &c.name, &mut controller, &mut sink);
                        (r, sink)
                    })
                })
                .collect();
            for h in handles {
                results.push(h.join().expect("a simulation thread panicked"));
            }
        });
        pending = rest;
    }
    results
}

/// Runs `controller` in the closed loop of `scenario`, measuring it as it goes and handing
/// every row to `sink` too; the result is called `name` and keeps no samples.
fn run_controller_into<C: Controller + ?Sized, S: LogSink + ?Sized>(
    scenario: &Scenario,
    name: &str,
    controller: &mut C,
    sink: &mut S,
) -> RunResult {
    let mut sim = scenario.simulation();
    let mut both = (
        metrics::OnlineMetrics::new(
            scenario.sim.period,
            &scenario.command_limits(),
            &scenario.metrics,
        ),
        sink,
    );
    let start = Instant::now();
    let outcome = sim
        .run_into(controller, &mut both, None)
        .expect("controllers are built for the scenario's robot");
    let wall_seconds = start.elapsed().as_secs_f64();
    RunResult {
        name: name.to_owned(),
        outcome,
        metrics: both.0.finish(),
        samples: both.0.rows(),
        log: Log::with_capacity(scenario.rig.dof(), 0),
        wall_seconds,
        spread: None,
    }
}

/// Runs one controller of `scenario`.
#[must_use]
pub fn run_one(scenario: &Scenario, c: &NamedController) -> RunResult {
    run_one_with(scenario, c, Record::Log, None)
}

/// [`run_one`], keeping what `record` says.
#[must_use]
pub fn run_one_keeping(scenario: &Scenario, c: &NamedController, record: Record) -> RunResult {
    run_one_with(scenario, c, record, None)
}

/// [`run_one`], cancelled when `cancel` is set (the outcome is then [`Outcome::Stopped`]).
#[must_use]
pub fn run_one_until(scenario: &Scenario, c: &NamedController, cancel: &AtomicBool) -> RunResult {
    run_one_with(scenario, c, Record::Log, Some(cancel))
}

/// The controller is called without a vtable (see [`super::ScenarioController`]).
fn run_one_with(
    scenario: &Scenario,
    c: &NamedController,
    record: Record,
    cancel: Option<&AtomicBool>,
) -> RunResult {
    let mut controller = c.instantiate().expect("validated with the scenario");
    run_controller_with(scenario, &c.name, &mut controller, record, cancel)
}

/// Runs `controller` (any controller for the scenario's joints, e.g. one built outside it) in
/// the closed loop of `scenario` and measures it; the result is called `name`.
///
/// # Panics
/// If the controller drives another number of joints than the scenario's robot has.
pub fn run_controller(
    scenario: &Scenario,
    name: &str,
    controller: &mut dyn Controller,
) -> RunResult {
    run_controller_with(scenario, name, controller, Record::Log, None)
}

/// [`run_controller`], cancelled when `cancel` is set (the outcome is then
/// [`Outcome::Stopped`]).
///
/// # Panics
/// As [`run_controller`].
pub fn run_controller_until(
    scenario: &Scenario,
    name: &str,
    controller: &mut dyn Controller,
    cancel: &AtomicBool,
) -> RunResult {
    run_controller_with(scenario, name, controller, Record::Log, Some(cancel))
}

fn run_controller_with<C: Controller + ?Sized>(
    scenario: &Scenario,
    name: &str,
    controller: &mut C,
    record: Record,
    cancel: Option<&AtomicBool>,
) -> RunResult {
    let mut sim = scenario.simulation();
    if record == Record::Metrics {
        let mut online = metrics::OnlineMetrics::new(
            scenario.sim.period,
            &scenario.command_limits(),
            &scenario.metrics,
        );
        let start = Instant::now();
        let outcome = sim
            .run_into(controller, &mut online, cancel)
            .expect("controllers are built for the scenario's robot");
        return RunResult {
            name: name.to_owned(),
            outcome,
            metrics: online.finish(),
            samples: online.rows(),
            log: Log::with_capacity(scenario.rig.dof(), 0),
            wall_seconds: start.elapsed().as_secs_f64(),
            spread: None,
        };
    }
    let start = Instant::now();
    let outcome = match cancel {
        None => sim.run(controller),
        Some(cancel) => sim.run_until(controller, cancel),
    }
    .expect("controllers are built for the scenario's robot");
    let wall_seconds = start.elapsed().as_secs_f64();
    let metrics = metrics::from_log(
        sim.log(),
        scenario.sim.period,
        &scenario.command_limits(),
        &scenario.metrics,
    );
    RunResult {
        name: name.to_owned(),
        outcome,
        metrics,
        samples: sim.log().len(),
        log: sim.log().clone(),
        wall_seconds,
        spread: None,
    }
}

/// Fills in every run's [`RunResult::spread`]: reruns `scenario` under each perturbation of
/// [`crate::study::digits`] (in parallel) and compares the measures with `runs`, which must
/// be the scenario's controllers in order.
pub fn add_spreads(scenario: &Scenario, runs: &mut [RunResult]) {
    let nominal: Vec<(bool, Vec<JointMetrics>)> = runs
        .iter()
        .map(|r| (r.outcome.is_completed(), r.metrics.clone()))
        .collect();
    let spreads = crate::study::digits::spreads(scenario, &nominal);
    for (r, s) in runs.iter_mut().zip(spreads) {
        r.spread = Some(s);
    }
}

/// Unit of the commands: volts on a voltage-driven rig, N m on a torque drive.
#[must_use]
pub fn command_unit(scenario: &Scenario) -> &'static str {
    match scenario.rig.joints.first().map(|j| &j.actuator) {
        Some(ActuatorParams::Torque(_)) => "N m",
        _ => "V",
    }
}

/// `results.json`.
#[derive(Serialize)]
pub struct Results {
    /// Program that wrote it.
    pub program: &'static str,
    /// Its version.
    pub version: &'static str,
    /// The scenario.
    pub scenario: ScenarioInfo,
    /// Units of the fields.
    pub units: Units,
    /// The measure window.
    pub metrics_window: Window,
    /// One entry per controller, in the scenario's order.
    pub controllers: Vec<ControllerResult>,
    /// How the time series were thinned, when they were (`--log-every K`, K > 1); absent
    /// when they hold every sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timeseries: Option<TimeseriesInfo>,
}

/// The time series of a run thinned to every `every`-th sample.
#[derive(Serialize)]
pub struct TimeseriesInfo {
    /// Every how many samples a row is kept: the rows are samples `0, every, 2 every, ...`.
    pub every: usize,
    /// Time between two rows [s]: `every` control periods.
    pub row_period_s: f64,
    /// What the thinning leaves alone.
    pub note: &'static str,
}

impl TimeseriesInfo {
    /// The time series of `scenario` thinned to every `every`-th sample; `None` for every
    /// sample (`every` 1).
    #[must_use]
    pub fn every(scenario: &Scenario, every: usize) -> Option<Self> {
        (every > 1).then_some(Self {
            every,
            row_period_s: every as f64 * scenario.sim.period,
            note: "timeseries-NAME.csv keeps samples 0, every, 2 every, ...; the measures and \
                   the figures are computed from every sample",
        })
    }
}

/// Which scenario ran.
#[derive(Serialize)]
pub struct ScenarioInfo {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// File or built-in.
    pub origin: String,
    /// `twin` (as written) or `ideal` (every rig imperfection off).
    pub plant: &'static str,
    /// Joints.
    pub joints: usize,
    /// Run length [s].
    pub duration_s: f64,
    /// Control period [s].
    pub period_s: f64,
}

/// Units of the results.
#[derive(Serialize)]
pub struct Units {
    /// Errors.
    pub error: &'static str,
    /// Commands.
    pub command: &'static str,
    /// Times.
    pub time: &'static str,
}

/// The window of the measures.
#[derive(Serialize)]
pub struct Window {
    /// [s]
    pub start_s: f64,
    /// [s]; null for the end of the run.
    pub end_s: Option<f64>,
}

/// One controller's results.
#[derive(Serialize)]
pub struct ControllerResult {
    /// Name.
    pub name: String,
    /// How the run ended.
    pub outcome: OutcomeInfo,
    /// Simulated samples.
    pub samples: usize,
    /// Per-joint measures.
    pub joints: Vec<JointResult>,
}

/// How a run ended.
#[derive(Serialize)]
pub struct OutcomeInfo {
    /// `completed`, `diverged`, `tripped` (safety supervisor), `fault` (hardware) or
    /// `stopped` (a signal).
    pub status: &'static str,
    /// When it ended early [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
    /// On which joint (1-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<usize>,
    /// Why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cause: Option<String>,
}

impl OutcomeInfo {
    fn new(o: &Outcome) -> Self {
        Self {
            status: o.status(),
            time_s: o.time(),
            joint: o.joint().map(|j| j + 1),
            cause: o.cause(),
        }
    }
}

/// Error measures, with units in the names.
#[derive(Serialize)]
pub struct ErrorResult {
    /// eq. (29) [rad]
    pub rms_rad: f64,
    /// eq. (30) [rad]
    pub max_abs_rad: f64,
    /// [rad s]
    pub iae_rad_s: f64,
    /// [rad² s]
    pub ise_rad2_s: f64,
    /// [rad s²]
    pub itae_rad_s2: f64,
    /// [s]; null if it never settles.
    pub settling_time_s: Option<f64>,
}

impl From<&ErrorMetrics> for ErrorResult {
    fn from(m: &ErrorMetrics) -> Self {
        Self {
            rms_rad: m.rms,
            max_abs_rad: m.max_abs,
            iae_rad_s: m.iae,
            ise_rad2_s: m.ise,
            itae_rad_s2: m.itae,
            settling_time_s: m.settling_time,
        }
    }
}

/// Command measures (in the unit of `units.command`).
#[derive(Serialize)]
pub struct CommandResult {
    /// RMS of the applied command.
    pub rms: f64,
    /// Peak applied command.
    pub peak: f64,
    /// Peak requested command, before the DAC limit.
    pub peak_requested: f64,
    /// Fraction of samples at the limit [-].
    pub saturated_fraction: f64,
    /// Total variation (chattering).
    pub total_variation: f64,
}

impl From<&CommandMetrics> for CommandResult {
    fn from(m: &CommandMetrics) -> Self {
        Self {
            rms: m.rms,
            peak: m.peak,
            peak_requested: m.peak_requested,
            saturated_fraction: m.saturated_fraction,
            total_variation: m.total_variation,
        }
    }
}

/// One joint's measures.
#[derive(Serialize)]
pub struct JointResult {
    /// 1-based joint number.
    pub joint: usize,
    /// From the true angle.
    pub error: ErrorResult,
    /// From the measured angle (what the rig's software sees).
    pub measured_error: ErrorResult,
    /// The command.
    pub command: CommandResult,
    /// With `compare --digits`: the largest relative change of each measure above under
    /// perturbations the model cannot resolve (same keys; see [`crate::study::digits`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_spread: Option<SpreadResult>,
}

/// The relative spreads of one joint's measures.
#[derive(Serialize)]
pub struct SpreadResult {
    /// Of the true-angle error measures.
    pub error: ErrorResult,
    /// Of the measured-angle error measures.
    pub measured_error: ErrorResult,
    /// Of the command measures.
    pub command: CommandResult,
}

/// Builds `results.json` from the runs.
#[must_use]
pub fn results(scenario: &Scenario, ideal: bool, runs: &[RunResult]) -> Results {
    Results {
        program: "fuzzytrack",
        version: env!("CARGO_PKG_VERSION"),
        scenario: ScenarioInfo {
            name: scenario.name.clone(),
            description: scenario.description.clone(),
            origin: scenario.origin.clone(),
            plant: if ideal { "ideal" } else { "twin" },
            joints: scenario.rig.dof(),
            duration_s: scenario.sim.duration,
            period_s: scenario.sim.period,
        },
        units: Units {
            error: "rad",
            command: command_unit(scenario),
            time: "s",
        },
        metrics_window: Window {
            start_s: scenario.metrics.window_start,
            end_s: scenario.metrics.window_end,
        },
        controllers: runs
            .iter()
            .map(|r| ControllerResult {
                name: r.name.clone(),
                outcome: OutcomeInfo::new(&r.outcome),
                samples: r.samples,
                joints: r
                    .metrics
                    .iter()
                    .enumerate()
                    .map(|(i, m)| JointResult {
                        joint: i + 1,
                        error: (&m.error).into(),
                        measured_error: (&m.measured_error).into(),
                        command: (&m.command).into(),
                        relative_spread: r.spread.as_ref().map(|s| SpreadResult {
                            error: (&s[i].error).into(),
                            measured_error: (&s[i].measured_error).into(),
                            command: (&s[i].command).into(),
                        }),
                    })
                    .collect(),
            })
            .collect(),
        timeseries: None,
    }
}

/// The column names of a run's time series (`timeseries-NAME.csv`): `t_s`, then every channel
/// of every joint with its unit (`q_ref_1_rad`, ..., `command_2_V`), then the controller's
/// internal signals (`V_1`, `s_2`, ...).
#[must_use]
pub fn timeseries_columns(scenario: &Scenario, log: &Log) -> Vec<String> {
    timeseries_header(scenario, log.dof(), log.internal_names())
}

/// [`timeseries_columns`] of a run of `dof` joints whose controller has the internal signals
/// `internal_names`.
#[must_use]
pub fn timeseries_header(scenario: &Scenario, dof: usize, internal_names: &[&str]) -> Vec<String> {
    let n = dof;
    let unit = command_unit(scenario);
    let torque = unit == "N m";
    let mut header = vec!["t_s".to_owned()];
    for ch in Channel::ALL {
        for i in 0..n {
            header.push(format!(
                "{}_{}_{}",
                ch.name(),
                i + 1,
                ch.unit(unit, torque)
                    .replace(' ', "")
                    .replace('/', "_per_")
                    .replace("^2", "2")
            ));
        }
    }
    for name in internal_names {
        for i in 0..n {
            header.push(format!("{name}_{}", i + 1));
        }
    }
    header
}
