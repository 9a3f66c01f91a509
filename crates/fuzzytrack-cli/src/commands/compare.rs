//! `fuzzytrack compare`: every controller of a scenario, side by side.

use std::process::ExitCode;

use anyhow::Context;

use crate::output::OutputDir;
use crate::report::{self, RunResult};
use crate::{CliError, RunOptions, plot, term};

/// Runs the comparison and writes its outputs; with `digits`, also the perturbed runs that
/// say how many digits of each measure the model supports.
pub fn run(opts: &RunOptions, figures: bool, digits: bool) -> Result<ExitCode, CliError> {
    let scenario = super::scenario_for(opts)?;
    super::warn_setup(&scenario, true);
    let controllers: Vec<_> = scenario.controllers.iter().collect();
    crate::budget::check_runs(
        &scenario,
        &controllers,
        !opts.no_files,
        opts.max_memory.as_deref(),
        &super::one_controller(opts),
    )?;
    let dest = super::out_dir(opts, &scenario.name);
    // Refuse an existing folder before spending time on the runs.
    let out = if opts.no_files {
        None
    } else {
        Some(OutputDir::create(&dest, opts.force)?)
    };
    term::note(&format!(
        "fuzzytrack: running {} controllers on {} ({}{})",
        controllers.len(),
        scenario.name,
        scenario.origin,
        if opts.ideal { ", idealised rig" } else { "" }
    ));
    let mut runs = report::run_all_keeping(&scenario, &controllers, super::record(opts));
    if digits {
        term::note("fuzzytrack: rerunning under perturbations for --digits");
        report::add_spreads(&scenario, &mut runs);
    }
    for r in &runs {
        let status = if r.outcome.is_completed() {
            r.outcome.to_string()
        } else {
            term::red(&r.outcome.to_string())
        };
        term::note(&format!(
            "  {:<10} {status} ({:.1} ms)",
            r.name,
            r.wall_seconds * 1e3
        ));
    }
    finish(&scenario, opts.ideal, &runs, out, opts.json, figures)
}

/// What every command that runs a scenario does with its runs: writes the output folder (if
/// any) and moves it into place, prints the JSON or the table, and picks the exit code.
pub fn finish(
    scenario: &fuzzytrack::scenario::Scenario,
    ideal: bool,
    runs: &[RunResult],
    out: Option<OutputDir>,
    json_on_stdout: bool,
    figures: bool,
) -> Result<ExitCode, CliError> {
    let results = report::results(scenario, ideal, runs);
    let json = serde_json::to_string_pretty(&results).context("cannot encode the results")?;
    if let Some(out) = out {
        write_outputs(&out, scenario, runs, &json, figures)?;
        let dest = out.commit()?;
        term::note(&format!(
            "fuzzytrack: results written to {}",
            dest.display()
        ));
    }
    if json_on_stdout {
        term::print_stdout(&(json + "\n")).context("cannot write to stdout")?;
    } else {
        term::print_stdout(&report::table(scenario, ideal, runs))
            .context("cannot write to stdout")?;
    }
    Ok(exit_code(runs))
}

/// 0 when every run completed, 1 otherwise.
pub fn exit_code(runs: &[RunResult]) -> ExitCode {
    if runs.iter().all(|r| r.outcome.is_completed()) {
        ExitCode::SUCCESS
    } else {
        term::note(&format!(
            "{} not every run completed (see the outcome of each)",
            term::red("fuzzytrack:")
        ));
        ExitCode::from(1)
    }
}

/// Writes results, time series, the scenario and the figures.
pub fn write_outputs(
    out: &OutputDir,
    scenario: &fuzzytrack::scenario::Scenario,
    runs: &[RunResult],
    json: &str,
    figures: bool,
) -> Result<(), CliError> {
    out.write("results.json", format!("{json}\n").as_bytes())?;
    out.write(
        "results.csv",
        report::results_csv(scenario, runs).as_bytes(),
    )?;
    out.write("scenario.toml", scenario.source.as_bytes())?;
    // Each run's time series and figure are independent of the others': write them on
    // every core.
    on_every_core(runs, |r| {
        out.write_with(&format!("timeseries-{}.csv", r.name), |w| {
            report::write_timeseries_csv(w, scenario, &r.log)
        })?;
        if figures {
            write_run_figures(out, scenario, r)?;
        }
        Ok(())
    })?;
    if figures {
        write_figures(out, scenario, runs)?;
    }
    Ok(())
}

/// Calls `f` on every item, on as many threads as the machine has cores, and returns the error
/// of the first item (in order) that failed.
fn on_every_core<T: Sync>(
    items: &[T],
    f: impl Fn(&T) -> anyhow::Result<()> + Sync,
) -> anyhow::Result<()> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(items.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<(usize, anyhow::Result<()>)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(item) = items.get(i) else {
                            return done;
                        };
                        done.push((i, f(item)));
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("an output thread panicked"))
            .collect()
    });
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().try_for_each(|(_, r)| r)
}

/// The figures of one run (see [`plot`]): tracking and commands.
fn write_run_figures(
    out: &OutputDir,
    scenario: &fuzzytrack::scenario::Scenario,
    r: &RunResult,
) -> anyhow::Result<()> {
    let window = scenario.metrics.window_start;
    let limits = scenario.command_limits();
    let unit = report::command_unit(scenario);
    out.write(
        &format!("figures/tracking-{}.svg", r.name),
        plot::tracking(r, &scenario.name, window)?.as_bytes(),
    )?;
    out.write(
        &format!("figures/command-{}.svg", r.name),
        plot::command(r, &scenario.name, window, &limits, unit)?.as_bytes(),
    )?;
    Ok(())
}

/// The figures of all runs together (see [`plot`]): sliding surfaces and bars.
fn write_figures(
    out: &OutputDir,
    scenario: &fuzzytrack::scenario::Scenario,
    runs: &[RunResult],
) -> Result<(), CliError> {
    let window = scenario.metrics.window_start;
    let all: Vec<&RunResult> = runs.iter().collect();
    let bands: Vec<Option<Vec<f64>>> = runs
        .iter()
        .map(|r| boundary_layer(scenario, &r.name))
        .collect();
    if let Some(svg) = plot::internal_signal(
        &all,
        &bands,
        "s",
        "Sliding surfaces s = ed + c1 e + c2 ∫e",
        "s [rad/s]",
        window,
    )? {
        out.write("figures/sliding-surfaces.svg", svg.as_bytes())?;
    }
    if runs.len() > 1 {
        let bars = |value: fn(&fuzzytrack::metrics::JointMetrics) -> f64, what: &str, y: &str| {
            plot::bars(runs, value, &format!("{what} from t = {window} s"), y)
        };
        out.write(
            "figures/rms.svg",
            bars(|m| m.error.rms, "RMS tracking error", "RMS error [rad]")?.as_bytes(),
        )?;
        out.write(
            "figures/emax.svg",
            bars(
                |m| m.error.max_abs,
                "Maximum tracking error",
                "max |e| [rad]",
            )?
            .as_bytes(),
        )?;
    }
    Ok(())
}

/// The boundary layer `phi` per joint of the scenario's controller `name`, if it is a
/// sliding-mode controller.
fn boundary_layer(scenario: &fuzzytrack::scenario::Scenario, name: &str) -> Option<Vec<f64>> {
    use fuzzytrack::scenario::ControllerSpec;
    match &scenario.controller(name)?.spec {
        ControllerSpec::SmcConstant(g, ..) | ControllerSpec::SmcModel(g, ..) => {
            Some(g.boundary_layer.clone())
        }
        _ => None,
    }
}
