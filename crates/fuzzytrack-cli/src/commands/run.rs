//! `fuzzytrack run --controller NAME`: one controller of a scenario.

use std::process::ExitCode;

use anyhow::anyhow;

use crate::output::OutputDir;
use crate::report;
use crate::{CliError, RunOptions, term};

/// Runs one controller and writes its outputs.
pub fn run(name: &str, opts: &RunOptions) -> Result<ExitCode, CliError> {
    let scenario = super::scenario_for(opts)?;
    let controller = scenario
        .find_controller(name)
        .map_err(|e| CliError::BadInput(anyhow!(e)))?;
    crate::budget::check_runs(
        &scenario,
        &[controller],
        !opts.no_files,
        opts.max_memory.as_deref(),
    )?;
    let dest = super::out_dir(opts, &format!("{}-{}", scenario.name, controller.name));
    let out = if opts.no_files {
        None
    } else {
        Some(OutputDir::create(&dest, opts.force)?)
    };
    term::note(&format!(
        "fuzzytrack: running {} on {} ({}{})",
        controller.name,
        scenario.name,
        scenario.origin,
        if opts.ideal { ", idealised rig" } else { "" }
    ));
    let runs = vec![report::run_one(&scenario, controller)];
    term::note(&format!(
        "  {:<10} {} ({:.1} ms)",
        runs[0].name,
        runs[0].outcome,
        runs[0].wall_seconds * 1e3
    ));
    super::compare::finish(&scenario, opts.ideal, &runs, out, opts.json, true)
}

/// `fuzzytrack run --trial K`: replays trial `k` of the scenario's study exactly (the same
/// draws, hence the same measures as its rows in `results.csv`), for one controller or all.
/// The trial's own scenario is written as `scenario.toml`: `fuzzytrack compare` runs it again.
pub fn run_trial(
    k: usize,
    name: Option<&str>,
    trials: Option<usize>,
    seed: Option<u64>,
    opts: &RunOptions,
) -> Result<ExitCode, CliError> {
    if opts.ideal {
        return Err(CliError::BadInput(anyhow!(
            "--trial replays a study trial as drawn; --ideal would change it"
        )));
    }
    let arg = opts.scenario.as_deref().unwrap_or("paper");
    let (nominal, base) = super::sweep::load(arg)?;
    let study = fuzzytrack::study::Study::new(
        &nominal,
        base.as_deref(),
        fuzzytrack::study::StudyOptions { trials, seed },
    )
    .map_err(|e| CliError::BadInput(anyhow!(e)))?;
    let (draws, scenario) = study
        .trial_scenario(k)
        .map_err(|e| CliError::BadInput(anyhow!(e)))?;
    let controllers: Vec<_> = match name {
        Some(n) => match scenario.controller(n) {
            Some(c) => vec![c],
            None => {
                return Err(CliError::BadInput(anyhow!(
                    "{}: no controller called {n}",
                    nominal.origin
                )));
            }
        },
        None => scenario.controllers.iter().collect(),
    };
    let label = match name {
        Some(_) => format!("{}-{}", scenario.name, controllers[0].name),
        None => scenario.name.clone(),
    };
    crate::budget::check_runs(
        &scenario,
        &controllers,
        !opts.no_files,
        opts.max_memory.as_deref(),
    )?;
    let dest = super::out_dir(opts, &label);
    let out = if opts.no_files {
        None
    } else {
        Some(OutputDir::create(&dest, opts.force)?)
    };
    term::note(&format!(
        "fuzzytrack: trial {k} of {} ({}): {}",
        nominal.name,
        nominal.origin,
        study.describe(&draws)
    ));
    let runs = report::run_all(&scenario, &controllers);
    for r in &runs {
        term::note(&format!("  {:<10} {}", r.name, r.outcome));
    }
    super::compare::finish(&scenario, false, &runs, out, opts.json, true)
}
