//! `fuzzytrack excite SCENARIO --out FILE`: an exciting trajectory for identification, a
//! finite Fourier series per joint optimised for the condition number of the identification
//! regressor within the scenario's joint, velocity and command limits, written as a runnable
//! scenario (the scenario's own text with the new `[trajectory]`, `[initial]` and duration).
//!
//! The file is written atomically. An existing file is replaced only with `--force`, and
//! only if `fuzzytrack excite` wrote it (its first line says so).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::anyhow;
use clap::Args;
use fuzzytrack::identify::{ExciteSettings, IdentifyError, excitation_scenario, excite};
use fuzzytrack::model::base_params::significant;
use fuzzytrack::study::results::write_atomic;

use crate::{CliError, term};

/// The first line of every file `fuzzytrack excite` writes.
const SIGNATURE: &str = "# Exciting trajectory by fuzzytrack excite";

/// Options of `fuzzytrack excite`.
#[derive(Args)]
pub struct ExciteArgs {
    /// Scenario file or built-in name: the rig, its limits and the nominal model.
    pub scenario: String,
    /// The scenario file to write (e.g. excite.toml).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Replace FILE if `fuzzytrack excite` wrote it.
    #[arg(long)]
    pub force: bool,
    /// Harmonics per joint.
    #[arg(long, value_name = "L", default_value_t = ExciteSettings::default().harmonics)]
    pub harmonics: usize,
    /// Base frequency [Hz]; one period lasts 1 / f.
    #[arg(long, value_name = "HZ", default_value_t = ExciteSettings::default().frequency_hz)]
    pub frequency_hz: f64,
    /// Periods the written scenario runs.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub periods: usize,
    /// Evaluations of the condition number (the particle swarm's budget).
    #[arg(long, value_name = "N", default_value_t = ExciteSettings::default().budget)]
    pub budget: usize,
    /// Seed of the particle swarm.
    #[arg(long, value_name = "S", default_value_t = ExciteSettings::default().seed)]
    pub seed: u64,
    /// Fraction of the command limit the nominal model may use (room for the controller).
    #[arg(long, value_name = "F", default_value_t = ExciteSettings::default().command_margin)]
    pub command_margin: f64,
    /// Lowest angle per joint [deg], comma-separated [default: [safety] position_min_deg,
    /// else 90 deg below the scenario's start].
    #[arg(
        long,
        value_name = "DEG,...",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub position_min_deg: Option<Vec<f64>>,
    /// Highest angle per joint [deg] [default: [safety] position_max_deg, else 90 deg above
    /// the scenario's start].
    #[arg(
        long,
        value_name = "DEG,...",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub position_max_deg: Option<Vec<f64>>,
    /// Speed limit per joint [deg/s] [default: [safety] velocity_max_deg_s, else the motor's
    /// no-load speed through the gear].
    #[arg(long, value_name = "DEG_S,...", value_delimiter = ',')]
    pub velocity_max_deg_s: Option<Vec<f64>>,
    /// Print the excitation as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(anyhow!("{e}"))
}

/// Runs the search and writes the scenario.
pub fn run(a: &ExciteArgs) -> Result<ExitCode, CliError> {
    let (scenario, base) = super::sweep::load(&a.scenario)?;
    if a.periods == 0 {
        return Err(bad("--periods: must be at least 1"));
    }
    if a.out.is_dir() {
        return Err(bad(format!(
            "--out {}: is a folder; name the scenario file to write",
            a.out.display()
        )));
    }
    if a.out.exists() {
        let ours = std::fs::read_to_string(&a.out)
            .map(|t| t.starts_with(SIGNATURE))
            .unwrap_or(false);
        match (a.force, ours) {
            (false, _) => {
                return Err(bad(format!(
                    "{} already exists; choose another --out or replace it with --force",
                    a.out.display()
                )));
            }
            (true, false) => {
                return Err(bad(format!(
                    "{} was not written by fuzzytrack excite: not replaced, even with --force",
                    a.out.display()
                )));
            }
            (true, true) => {}
        }
    }
    let rad = |v: &Option<Vec<f64>>| {
        v.as_ref()
            .map(|v| v.iter().map(|d| d.to_radians()).collect())
    };
    let settings = ExciteSettings {
        harmonics: a.harmonics,
        frequency_hz: a.frequency_hz,
        budget: a.budget,
        seed: a.seed,
        command_margin: a.command_margin,
        position_min: rad(&a.position_min_deg),
        position_max: rad(&a.position_max_deg),
        velocity_max: rad(&a.velocity_max_deg_s),
        ..ExciteSettings::default()
    };
    if settings.budget < settings.particles {
        return Err(bad(format!(
            "--budget {}: must be at least the swarm's {} particles",
            a.budget, settings.particles
        )));
    }
    term::note(&format!(
        "fuzzytrack: searching an excitation for {} ({} harmonics at {} Hz, {} evaluations)",
        scenario.name, a.harmonics, a.frequency_hz, a.budget
    ));
    let started = std::time::Instant::now();
    let ex = excite(&scenario, &settings).map_err(|e| match e {
        IdentifyError::Fit { .. } => CliError::Failed(anyhow!("{e}")),
        other => bad(other),
    })?;
    let r = &ex.reach;
    if r.violation > 0.0 {
        return Err(CliError::Failed(anyhow!(
            "the best excitation found ({} evaluations) breaks the limits (relative violation \
             {}; angles {:?} to {:?} rad, speeds {:?} rad/s, commands {:?} against {:?}): \
             nothing written; raise --budget, lower --harmonics or --frequency-hz, or widen \
             the limits",
            ex.evaluations,
            significant(r.violation, 3),
            r.position_min,
            r.position_max,
            r.velocity_max,
            r.command_max,
            ex.limits.command_max
        )));
    }
    let text = excitation_scenario(&scenario, base.as_deref(), &ex, a.periods).map_err(bad)?;
    debug_assert!(text.starts_with(SIGNATURE));
    write_atomic(&a.out, text.as_bytes())
        .map_err(|e| CliError::Failed(anyhow!("cannot write {}: {e}", a.out.display())))?;
    term::note(&format!(
        "  condition number {} over {} base parameters ({:.1} s)",
        significant(r.condition, 4),
        ex.base_parameters.len(),
        started.elapsed().as_secs_f64(),
    ));
    term::note(&format!("fuzzytrack: wrote {}", a.out.display()));
    if a.json {
        let json = serde_json::to_string_pretty(&ex).map_err(|e| CliError::Failed(e.into()))?;
        term::print_stdout(&(json + "\n")).map_err(|e| CliError::Failed(e.into()))?;
    }
    Ok(ExitCode::SUCCESS)
}
