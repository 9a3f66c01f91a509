//! Running a scenario's controllers and describing the results: the data model of
//! `results.json`, the rows of `results.csv`, the per-controller time series, and the table
//! printed for a person.

use std::fmt::Write as _;
use std::time::Instant;

use fuzzytrack::metrics::{self, CommandMetrics, ErrorMetrics, JointMetrics};
use fuzzytrack::rig::ActuatorParams;
use fuzzytrack::scenario::{NamedController, Scenario};
use fuzzytrack::sim::{Channel, Log, Outcome};
use serde::Serialize;

use crate::float_text;

/// One controller's run.
pub struct RunResult {
    /// Controller name.
    pub name: String,
    /// How it ended.
    pub outcome: Outcome,
    /// Per-joint measures.
    pub metrics: Vec<JointMetrics>,
    /// The recording.
    pub log: Log,
    /// Wall-clock time of the simulation [s].
    pub wall_seconds: f64,
}

/// Runs the given controllers of `scenario`, in parallel (one thread per controller, at most
/// the machine's parallelism at a time), in the order given.
pub fn run_all(scenario: &Scenario, controllers: &[&NamedController]) -> Vec<RunResult> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results: Vec<Option<RunResult>> = (0..controllers.len()).map(|_| None).collect();
    for chunk_start in (0..controllers.len()).step_by(threads.max(1)) {
        let chunk = &controllers[chunk_start..(chunk_start + threads).min(controllers.len())];
        std::thread::scope(|s| {
            let handles: Vec<_> = chunk
                .iter()
                .map(|c| s.spawn(move || run_one(scenario, c)))
                .collect();
            for (i, h) in handles.into_iter().enumerate() {
                results[chunk_start + i] = Some(h.join().expect("a simulation thread panicked"));
            }
        });
    }
    results
        .into_iter()
        .map(|r| r.expect("every run finished"))
        .collect()
}

/// Runs one controller of `scenario`.
pub fn run_one(scenario: &Scenario, c: &NamedController) -> RunResult {
    let mut sim = scenario.simulation();
    let mut controller = c.build().expect("validated with the scenario");
    let start = Instant::now();
    let outcome = sim
        .run(controller.as_mut())
        .expect("controllers are built for the scenario's robot");
    let wall_seconds = start.elapsed().as_secs_f64();
    let metrics = metrics::from_log(
        sim.log(),
        scenario.sim.period,
        &scenario.command_limits(),
        &scenario.metrics,
    );
    RunResult {
        name: c.name.clone(),
        outcome,
        metrics,
        log: sim.log().clone(),
        wall_seconds,
    }
}

/// Unit of the commands: volts on a voltage-driven rig, N m on a torque drive.
pub fn command_unit(scenario: &Scenario) -> &'static str {
    match scenario.rig.joints.first().map(|j| &j.actuator) {
        Some(ActuatorParams::Torque(_)) => "N m",
        _ => "V",
    }
}

// ---------------------------------------------------------------------------------------------
// results.json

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
}

/// Builds `results.json` from the runs.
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
                samples: r.log.len(),
                joints: r
                    .metrics
                    .iter()
                    .enumerate()
                    .map(|(i, m)| JointResult {
                        joint: i + 1,
                        error: (&m.error).into(),
                        measured_error: (&m.measured_error).into(),
                        command: (&m.command).into(),
                    })
                    .collect(),
            })
            .collect(),
    }
}

// ---------------------------------------------------------------------------------------------
// CSV

/// A number for CSV: shortest round-trip form, empty for "none".
fn num(x: f64) -> String {
    if x.is_finite() {
        let mut s = Vec::new();
        float_text::push_exp(&mut s, x);
        String::from_utf8(s).expect("ASCII")
    } else {
        String::new()
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, num)
}

/// `results.csv`: one row per controller and joint.
pub fn results_csv(scenario: &Scenario, runs: &[RunResult]) -> String {
    let u = command_unit(scenario).replace(' ', "");
    let mut s = format!(
        "controller,joint,outcome,rms_rad,max_abs_rad,iae_rad_s,ise_rad2_s,itae_rad_s2,settling_time_s,\
         measured_rms_rad,measured_max_abs_rad,command_rms_{u},command_peak_{u},\
         command_peak_requested_{u},saturated_fraction,command_total_variation_{u}\n"
    );
    for r in runs {
        let outcome = r.outcome.status();
        for (i, m) in r.metrics.iter().enumerate() {
            let e = &m.error;
            let c = &m.command;
            let _ = writeln!(
                s,
                "{},{},{outcome},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.name,
                i + 1,
                num(e.rms),
                num(e.max_abs),
                num(e.iae),
                num(e.ise),
                num(e.itae),
                opt(e.settling_time),
                num(m.measured_error.rms),
                num(m.measured_error.max_abs),
                num(c.rms),
                num(c.peak),
                num(c.peak_requested),
                num(c.saturated_fraction),
                num(c.total_variation),
            );
        }
    }
    s
}

/// The time series of one run as CSV: `t` and every channel of every joint (`q_ref_1`, ...),
/// then the controller's internal signals; written to `w` row by row, without holding the
/// text in memory.
pub fn write_timeseries_csv(
    w: &mut dyn std::io::Write,
    scenario: &Scenario,
    log: &Log,
) -> std::io::Result<()> {
    let n = log.dof();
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
    for name in log.internal_names() {
        for i in 0..n {
            header.push(format!("{name}_{}", i + 1));
        }
    }
    writeln!(w, "{}", header.join(","))?;
    let columns: Vec<&[f64]> = Channel::ALL
        .iter()
        .flat_map(|&ch| (0..n).map(move |i| log.series(ch, i)))
        .chain(
            (0..log.internal_names().len()).flat_map(|k| (0..n).map(move |i| log.internal(k, i))),
        )
        .collect();
    let mut line = Vec::new();
    for (row, &t) in log.time().iter().enumerate() {
        line.clear();
        float_text::push_display(&mut line, t);
        for c in &columns {
            line.push(b',');
            float_text::push_display(&mut line, c[row]);
        }
        line.push(b'\n');
        w.write_all(&line)?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The table for a person

/// The comparison as text tables.
pub fn table(scenario: &Scenario, ideal: bool, runs: &[RunResult]) -> String {
    let mut s = String::new();
    let w = &scenario.metrics;
    let window = match w.window_end {
        Some(e) => format!("{} s to {e} s", w.window_start),
        None => format!("t >= {} s", w.window_start),
    };
    let _ = writeln!(
        s,
        "Scenario {} ({}){}: {} joints, {} s at {} ms",
        scenario.name,
        scenario.origin,
        if ideal { ", idealised rig" } else { "" },
        scenario.rig.dof(),
        scenario.sim.duration,
        scenario.sim.period * 1e3
    );
    let _ = writeln!(
        s,
        "\nTracking error of the true joint angle over {window} (RMS: eq. 29, e_max: eq. 30;\n\
         meas.: from the measured angle, as the rig's software sees it)\n"
    );
    let _ = writeln!(
        s,
        "{:<10} {:>5}  {:>11} {:>9}  {:>11} {:>11}  {:>15} {:>10}",
        "controller",
        "joint",
        "RMS [rad]",
        "RMS [deg]",
        "e_max [rad]",
        "e_max [deg]",
        "meas. RMS [deg]",
        "settle [s]"
    );
    for r in runs {
        for (i, m) in r.metrics.iter().enumerate() {
            let e = &m.error;
            let _ = writeln!(
                s,
                "{:<10} {:>5}  {:>11.4e} {:>9.4}  {:>11.4e} {:>11.4}  {:>15.4} {:>10}",
                r.name,
                i + 1,
                e.rms,
                e.rms.to_degrees(),
                e.max_abs,
                e.max_abs.to_degrees(),
                m.measured_error.rms.to_degrees(),
                e.settling_time
                    .map_or_else(|| "not settled".to_owned(), |t| format!("{t:.3}")),
            );
        }
    }
    let unit = command_unit(scenario);
    let _ = writeln!(s, "\nCommand over {window} [{unit}]\n");
    let _ = writeln!(
        s,
        "{:<10} {:>5}  {:>9} {:>9} {:>14} {:>10} {:>12}",
        "controller", "joint", "RMS", "peak", "peak requested", "saturated", "total var."
    );
    for r in runs {
        for (i, m) in r.metrics.iter().enumerate() {
            let c = &m.command;
            let _ = writeln!(
                s,
                "{:<10} {:>5}  {:>9.4} {:>9.4} {:>14.4e} {:>9.1}% {:>12.4e}",
                r.name,
                i + 1,
                c.rms,
                c.peak,
                c.peak_requested,
                100.0 * c.saturated_fraction,
                c.total_variation
            );
        }
    }
    let diverged: Vec<String> = runs
        .iter()
        .filter(|r| !r.outcome.is_completed())
        .map(|r| format!("{}: {}", r.name, r.outcome))
        .collect();
    if !diverged.is_empty() {
        let _ = writeln!(
            s,
            "\nRuns that did not complete (measures cover the samples before):"
        );
        for d in diverged {
            let _ = writeln!(s, "  {d}");
        }
    }
    s
}
