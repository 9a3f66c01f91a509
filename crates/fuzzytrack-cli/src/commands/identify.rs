//! `fuzzytrack identify LOG... --scenario SCENARIO --params KEY... [--validate LOG...] --out
//! DIR`: the twin's parameters from logged runs (output error), the arm's base inertial
//! parameters (linear least squares), validation on held-out logs.
//!
//! The folder:
//!
//! ```text
//! report.md, report.json   parameter table (estimate, standard error, 95 % interval,
//!                          correlations, what the logs cannot determine), fit and validation
//!                          RMS side by side, the inertial least squares
//! identified.toml          the scenario (or --apply-to's) with the identified values written
//!                          in, each marked `[identified ± std]`: runnable
//! simulated/KIND-K-NAME.csv per log: time, measured, simulated angle and residual per joint
//! figures/KIND-K-NAME.svg  per log: measured against simulated angles, and the residuals
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::anyhow;
use clap::{Args, ValueEnum};
use fuzzytrack::identify::scenario_out::{self, IdentifiedKey};
use fuzzytrack::identify::{
    FitSettings, IdentifyError, InertialSettings, InitialMode, ParamSpec, RunLog, Twin, fit,
    fit_inertial, floor,
};
use fuzzytrack::scenario::Scenario;

use crate::identify_report::{self, LogRun, Report};
use crate::output::{OutputDir, safe_name};
use crate::{CliError, plot_identify, term};

/// Where the simulated runs start.
#[derive(Clone, Copy, ValueEnum)]
pub enum InitialArg {
    /// The scenario's [initial] (a simulated experiment that started there).
    Scenario,
    /// The first logged angle, seen through the candidate's sensor, at rest (a real rig).
    Log,
}

/// Options of `fuzzytrack identify`.
#[derive(Args)]
pub struct IdentifyArgs {
    /// Logged runs to fit: the timeseries-NAME.csv of `fuzzytrack run`/`compare`, or a plain
    /// CSV with columns t, q1.. (or q1_deg..) and u1.. (commands in the drive's unit).
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<PathBuf>,
    /// The scenario of the rig that made the logs (file or built-in name): its values are the
    /// start of the fit and the fixed values of everything not identified.
    #[arg(long, short, value_name = "SCENARIO")]
    pub scenario: String,
    /// Parameters to identify by key path, KEY or KEY=START, e.g. rig.all.drive.gain
    /// rig.joint[0].sensor.offset_volts=0 (robot.*, rig.*, initial.*; list or repeat).
    #[arg(long, value_name = "KEY[=START]", num_args = 1..)]
    pub params: Vec<String>,
    /// Held-out logs: simulated with the identified values, not fitted.
    #[arg(long, value_name = "LOG", num_args = 1..)]
    pub validate: Vec<PathBuf>,
    /// The scenario of the held-out logs, when not --scenario's (another start, another
    /// period): the identified values are applied to it for the validation runs.
    #[arg(long, value_name = "SCENARIO", requires = "validate")]
    pub validate_scenario: Option<String>,
    /// Write the identified values into this scenario (file or built-in name) instead of
    /// --scenario's, e.g. the experiment to run with the identified rig.
    #[arg(long, value_name = "SCENARIO")]
    pub apply_to: Option<String>,
    /// Where each simulated run starts.
    #[arg(long, value_enum, default_value = "scenario")]
    pub initial: InitialArg,
    /// Most trial points of Levenberg-Marquardt, per parameter and one.
    #[arg(long, value_name = "N", default_value_t = FitSettings::default().patience)]
    pub max_evaluations: usize,
    /// Skip the linear least squares of the arm's base inertial parameters.
    #[arg(long)]
    pub no_inertial: bool,
    /// Cut-off of the zero-phase filter of the inertial least squares [Hz].
    #[arg(long, value_name = "HZ", default_value_t = InertialSettings::default().cutoff_hz)]
    pub cutoff_hz: f64,
    /// Cut-off of the inertial least squares' parallel filter of torques and regressor [Hz].
    #[arg(long, value_name = "HZ", default_value_t = InertialSettings::default().parallel_hz)]
    pub parallel_hz: f64,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace the output folder if it exists (only a folder fuzzytrack wrote).
    #[arg(long)]
    pub force: bool,
    /// Print report.json on stdout instead of report.md.
    #[arg(long)]
    pub json: bool,
    /// Skip the SVG figures.
    #[arg(long)]
    pub no_figures: bool,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(anyhow!("{e}"))
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(anyhow!("{e}"))
}

/// Bad input (a log, a key, values that cannot be simulated) exits 2; a fit that breaks
/// down exits 1.
fn identify_error(e: IdentifyError) -> CliError {
    match e {
        IdentifyError::Fit { .. } => failed(e),
        other => bad(other),
    }
}

fn read_logs(paths: &[PathBuf], dof: usize) -> Result<Vec<RunLog>, CliError> {
    paths
        .iter()
        .map(|p| RunLog::read(p, dof).map_err(bad))
        .collect()
}

/// A short name of a log for file names: its file stem, made safe.
fn stem(p: &Path) -> String {
    let s = p
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    safe_name(&s, "log")
}

/// Runs the identification.
pub fn run(a: &IdentifyArgs) -> Result<ExitCode, CliError> {
    let started = Instant::now();
    let (scenario, base) = super::sweep::load(&a.scenario)?;
    let target: Option<(Scenario, Option<PathBuf>)> =
        a.apply_to.as_deref().map(super::sweep::load).transpose()?;
    if let Some((t, _)) = &target
        && t.rig.dof() != scenario.rig.dof()
    {
        return Err(bad(format!(
            "--apply-to {}: has {} joints, the scenario of the logs {}",
            t.origin,
            t.rig.dof(),
            scenario.rig.dof()
        )));
    }
    for (option, v) in [
        ("--cutoff-hz", a.cutoff_hz),
        ("--parallel-hz", a.parallel_hz),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(format!("{option} {v}: must be a positive number")));
        }
    }
    if a.max_evaluations == 0 {
        return Err(bad("--max-evaluations: must be at least 1"));
    }
    if a.params.is_empty() && a.no_inertial {
        return Err(bad(
            "nothing to identify: name --params, or drop --no-inertial",
        ));
    }
    let specs: Vec<ParamSpec> = a
        .params
        .iter()
        .map(|s| s.parse().map_err(|m| bad(format!("--params {m}"))))
        .collect::<Result<_, _>>()?;
    let dof = scenario.rig.dof();
    let fit_logs = read_logs(&a.logs, dof)?;
    let val_logs = read_logs(&a.validate, dof)?;
    let initial = match a.initial {
        InitialArg::Scenario => InitialMode::Scenario,
        InitialArg::Log => InitialMode::Log,
    };
    let twin = Twin::new(&scenario, base.as_deref(), &specs, initial).map_err(identify_error)?;
    let val_twin = match &a.validate_scenario {
        Some(name) => {
            let (s, b) = super::sweep::load(name)?;
            if s.rig.dof() != dof {
                return Err(bad(format!(
                    "--validate-scenario {}: has {} joints, the scenario of the logs {dof}",
                    s.origin,
                    s.rig.dof()
                )));
            }
            Some(
                Twin::new(&s, b.as_deref(), &specs, initial)
                    .map_err(|e| bad(format!("--validate-scenario {}: {e}", s.origin)))?,
            )
        }
        None => None,
    };
    let out = OutputDir::create(&a.out, a.force)?;

    let settings = FitSettings {
        patience: a.max_evaluations,
        ..FitSettings::default()
    };
    let output_error = if specs.is_empty() {
        None
    } else {
        term::note(&format!(
            "fuzzytrack: fitting {} parameter{} to {} log{} ({} samples) by output error",
            specs.len(),
            if specs.len() == 1 { "" } else { "s" },
            fit_logs.len(),
            if fit_logs.len() == 1 { "" } else { "s" },
            fit_logs.iter().map(RunLog::len).sum::<usize>()
        ));
        let f = fit(&twin, &fit_logs, &settings).map_err(identify_error)?;
        term::note(&format!(
            "  {} after {} simulations ({:.1} s)",
            f.termination, f.simulations, f.seconds
        ));
        Some(f)
    };
    let theta = output_error
        .as_ref()
        .map_or_else(|| twin.start(), |f| f.estimate.clone());

    // Every log simulated at the start values and at the estimate.
    let mut runs = Vec::new();
    for (kind, logs, paths, sim_twin) in [
        ("fit", &fit_logs, &a.logs, &twin),
        (
            "validation",
            &val_logs,
            &a.validate,
            val_twin.as_ref().unwrap_or(&twin),
        ),
    ] {
        for (k, (log, path)) in logs.iter().zip(paths).enumerate() {
            let simulate = |x: &[f64]| {
                sim_twin
                    .simulate(x, log)
                    .map_err(|f| format!("{}: {f}", path.display()))
            };
            let at_start = simulate(&twin.start());
            let at_estimate = simulate(&theta);
            runs.push(LogRun::new(
                kind,
                k + 1,
                &path.display().to_string(),
                &stem(path),
                log,
                at_start,
                at_estimate,
            ));
        }
    }
    if output_error.is_some() {
        let val_failed: Vec<&LogRun> = runs
            .iter()
            .filter(|r| r.kind == "validation" && r.simulated.is_err())
            .collect();
        for r in val_failed {
            term::note(&format!(
                "fuzzytrack: warning: validation log {} cannot be simulated with the identified values: {}",
                r.file,
                r.simulated.as_ref().err().map_or("", String::as_str)
            ));
        }
    }
    // A residual well above what the sensors leave: the model lacks something the rig has.
    let mut residual_warnings = Vec::new();
    for r in &runs {
        if let Some(rms) = r.rms(&r.simulated) {
            residual_warnings.extend(floor::residual_warnings(
                &scenario.rig.joints,
                &r.file,
                r.kind,
                &rms,
            ));
        }
    }
    for w in &residual_warnings {
        term::note(&format!("fuzzytrack: warning: {}", w.describe()));
    }
    // The inertial least squares is reported, not fatal, when the logs cannot carry it (too
    // few rows, a cut-off above what the sampling allows is bad input). After an output-error
    // fit it processes the logs with the rig's identified values (the drive and sensor
    // values that turn commands and readings into torques and angles) and holds what it
    // cannot determine at them.
    let inertial_scenario = match &output_error {
        Some(f) => match twin.scenario_at(&f.estimate, &fit_logs[0]) {
            Ok(s) => Some(s),
            Err(e) => {
                term::note(&format!(
                    "fuzzytrack: warning: the inertial least squares uses the scenario's values: \
                     the identified ones do not make a scenario: {e}"
                ));
                None
            }
        },
        None => None,
    };
    let inertial = if a.no_inertial {
        None
    } else {
        let s = InertialSettings {
            cutoff_hz: a.cutoff_hz,
            parallel_hz: a.parallel_hz,
            ..InertialSettings::default()
        };
        match fit_inertial(
            inertial_scenario.as_ref().unwrap_or(&scenario),
            &fit_logs,
            &s,
        ) {
            Ok(f) => Some(Ok(f)),
            Err(e @ IdentifyError::Param { .. }) => return Err(bad(e)),
            Err(e) => {
                term::note(&format!(
                    "fuzzytrack: warning: no inertial least squares: {e}"
                ));
                Some(Err(e.to_string()))
            }
        }
    };

    let keys: Vec<IdentifiedKey> = output_error
        .as_ref()
        .map(|f| {
            f.names
                .iter()
                .zip(&f.estimate)
                .zip(&f.uncertainty.std)
                .map(|((k, &v), &s)| IdentifiedKey {
                    key: k.clone(),
                    value: v,
                    std: s,
                })
                .collect()
        })
        .unwrap_or_default();
    let (apply_scenario, apply_base) = match &target {
        Some((s, b)) => (s, b.as_deref()),
        None => (&scenario, base.as_deref()),
    };
    let header = identify_report::scenario_header(a, &scenario, output_error.as_ref(), &runs);
    let identified = if keys.is_empty() {
        None
    } else {
        Some(
            scenario_out::write(apply_scenario, apply_base, &keys, &header)
                .map_err(identify_error)?,
        )
    };

    let mut report = Report::new(
        a,
        &scenario,
        apply_scenario,
        &twin,
        output_error.as_ref(),
        inertial.as_ref(),
        &runs,
        started.elapsed().as_secs_f64(),
    );
    report.residual_warnings = residual_warnings;
    if let Some(i) = &mut report.inertial {
        i.after_output_error = inertial_scenario.is_some();
    }
    let json = serde_json::to_string_pretty(&report).map_err(failed)? + "\n";
    let md = report.markdown();
    out.write("report.json", json.as_bytes())?;
    out.write("report.md", md.as_bytes())?;
    if let Some(text) = &identified {
        out.write("identified.toml", text.as_bytes())?;
    }
    for r in &runs {
        out.write_with(&format!("simulated/{}.csv", r.label()), |w| r.write_csv(w))?;
        if !a.no_figures {
            let svg = plot_identify::log_figure(r).map_err(failed)?;
            out.write(&format!("figures/{}.svg", r.label()), svg.as_bytes())?;
        }
    }
    let dest = out.commit()?;
    term::note(&format!("fuzzytrack: wrote {}", dest.display()));
    term::print_stdout(if a.json { &json } else { &md }).map_err(failed)?;
    Ok(ExitCode::SUCCESS)
}
