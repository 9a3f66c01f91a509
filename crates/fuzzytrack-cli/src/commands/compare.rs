//! `fuzzytrack compare`: every controller of a scenario, side by side.

use std::process::ExitCode;

use anyhow::Context;
use fuzzytrack::scenario::{NamedController, Scenario};
use fuzzytrack::sim::{LogSink, Row};

use crate::output::OutputDir;
use crate::report::{self, RunResult};
use crate::timeseries::{self, CsvStream};
use crate::trace::Trace;
use crate::{CliError, RunOptions, plot, term};

/// Runs the comparison and writes its outputs (the time series thinned to every `every`-th
/// sample); with `digits`, also the perturbed runs that say how many digits of each measure
/// the model supports.
pub fn run(
    opts: &RunOptions,
    figures: bool,
    digits: bool,
    every: usize,
) -> Result<ExitCode, CliError> {
    let scenario = super::scenario_for(opts)?;
    super::warn_setup(&scenario, true);
    let controllers: Vec<_> = scenario.controllers.iter().collect();
    let dest = super::out_dir(opts, &scenario.name);
    crate::budget::check_streamed(
        &scenario,
        &controllers,
        !opts.no_files,
        super::limits(opts),
        &dest,
        &super::one_controller(opts),
        every,
    )?;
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
    let (mut runs, series) = run_streaming(&scenario, &controllers, out.as_ref(), figures, every)?;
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
    finish(
        &scenario, opts.ideal, &runs, series, out, opts.json, figures,
    )
}

/// Where the time series and the figures of runs come from.
pub enum Series {
    /// Each run's log ([`RunResult::log`]): the time series are written from it, the figures
    /// drawn from it.
    Logs,
    /// Streamed into the output folder as the runs went ([`run_streaming`]), thinned to every
    /// `every`-th sample; the figures are drawn from `traces`, one per run (none without
    /// figures), which saw every sample.
    Streamed {
        /// One per run, or none.
        traces: Vec<Trace>,
        /// Every how many samples a row of the time series was written.
        every: usize,
    },
}

/// What a run with files hands its rows to: its time series, streamed into the output folder,
/// and the data of its figures.
struct RunSink<'a> {
    csv: CsvStream<'a, crate::output::StreamFile>,
    trace: Option<Trace>,
}

impl LogSink for RunSink<'_> {
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]) {
        self.csv.begin(dof, internal_names);
        if let Some(t) = &mut self.trace {
            t.begin(dof, internal_names);
        }
    }

    #[inline]
    fn record(&mut self, row: &Row<'_>) {
        self.csv.record(row);
        if let Some(t) = &mut self.trace {
            t.record(row);
        }
    }
}

/// Runs `controllers` of `scenario` as `compare`, `run` and `run --trial` do, in memory that
/// does not depend on the runs' length: without an output folder each run keeps only its
/// measures (computed as it goes); with one, each run also streams its time series into
/// `timeseries-NAME.csv` as it goes ([`crate::timeseries`], every `every`-th sample) and, with
/// `figures`, gathers what its figures draw from every sample ([`Trace`]; a run that ended
/// early is traced again from its time series, read back, or, when that was thinned, run
/// again: the run is deterministic).
///
/// # Errors
/// A time series cannot be written or read back.
pub fn run_streaming(
    scenario: &Scenario,
    controllers: &[&NamedController],
    out: Option<&OutputDir>,
    figures: bool,
    every: usize,
) -> Result<(Vec<RunResult>, Series), CliError> {
    let Some(out) = out else {
        let runs = report::run_all_keeping(scenario, controllers, report::Record::Metrics);
        let traces = Vec::new();
        return Ok((runs, Series::Streamed { traces, every }));
    };
    let file = |name: &str| format!("timeseries-{name}.csv");
    let mut sinks = Vec::with_capacity(controllers.len());
    for c in controllers {
        sinks.push(RunSink {
            csv: CsvStream::every(out.stream(&file(&c.name))?, scenario, every),
            trace: figures.then(|| {
                Trace::new(
                    scenario.sim.samples(),
                    scenario.sim.period,
                    scenario.metrics.window_start,
                )
            }),
        });
    }
    let mut runs = Vec::with_capacity(controllers.len());
    let mut traces = Vec::new();
    let done = report::run_all_into(scenario, controllers, sinks);
    for ((run, sink), c) in done.into_iter().zip(controllers) {
        let path = out.path(&file(&run.name));
        sink.csv
            .finish()
            .with_context(|| format!("cannot write {}", path.display()))?;
        if let Some(trace) = sink.trace {
            traces.push(if trace.is_complete() {
                trace
            } else if every == 1 {
                let mut again = trace.again();
                timeseries::replay_csv(&path, trace.dof(), trace.internal_names(), &mut again)?;
                again
            } else {
                let again = vec![trace.again()];
                let (_, again) = report::run_all_into(scenario, &[*c], again).remove(0);
                again
            });
        }
        runs.push(run);
    }
    Ok((runs, Series::Streamed { traces, every }))
}

/// What every command that runs a scenario does with its runs: writes the output folder (if
/// any; the time series and figures from `series`) and moves it into place, prints the JSON
/// or the table, and picks the exit code.
pub fn finish(
    scenario: &Scenario,
    ideal: bool,
    runs: &[RunResult],
    series: Series,
    out: Option<OutputDir>,
    json_on_stdout: bool,
    figures: bool,
) -> Result<ExitCode, CliError> {
    let mut results = report::results(scenario, ideal, runs);
    if let Series::Streamed { every, .. } = &series {
        results.timeseries = fuzzytrack::scenario::report::TimeseriesInfo::every(scenario, *every);
    }
    let json = serde_json::to_string_pretty(&results).context("cannot encode the results")?;
    if let Some(out) = out {
        write_series(&out, scenario, runs, &json, figures, series)?;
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

/// Writes results, time series, the scenario and the figures of runs that kept their logs.
pub fn write_outputs(
    out: &OutputDir,
    scenario: &Scenario,
    runs: &[RunResult],
    json: &str,
    figures: bool,
) -> Result<(), CliError> {
    write_series(out, scenario, runs, json, figures, Series::Logs)
}

/// Writes results, the scenario, the time series (unless streamed) and the figures.
fn write_series(
    out: &OutputDir,
    scenario: &Scenario,
    runs: &[RunResult],
    json: &str,
    figures: bool,
    series: Series,
) -> Result<(), CliError> {
    out.write("results.json", format!("{json}\n").as_bytes())?;
    out.write(
        "results.csv",
        report::results_csv(scenario, runs).as_bytes(),
    )?;
    out.write("scenario.toml", scenario.source.as_bytes())?;
    // Each run's time series and figure are independent of the others': write them on
    // every core.
    let traces = match series {
        Series::Streamed { traces, .. } => traces,
        Series::Logs => {
            on_every_core(runs, |r| {
                out.write_with(&format!("timeseries-{}.csv", r.name), |w| {
                    report::write_timeseries_csv(w, scenario, &r.log)
                })
            })?;
            let window = scenario.metrics.window_start;
            let traced = |r: &RunResult| Trace::from_log(&r.log, scenario.sim.period, window);
            if figures {
                runs.iter().map(traced).collect()
            } else {
                Vec::new()
            }
        }
    };
    if figures {
        let pairs: Vec<(&RunResult, &Trace)> = runs.iter().zip(&traces).collect();
        on_every_core(&pairs, |(r, t)| write_run_figures(out, scenario, r, t))?;
        write_figures(out, scenario, runs, &traces)?;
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
    scenario: &Scenario,
    r: &RunResult,
    trace: &Trace,
) -> anyhow::Result<()> {
    let window = scenario.metrics.window_start;
    let limits = scenario.command_limits();
    let unit = report::command_unit(scenario);
    out.write(
        &format!("figures/tracking-{}.svg", r.name),
        plot::tracking(r, trace, &scenario.name, window)?.as_bytes(),
    )?;
    out.write(
        &format!("figures/command-{}.svg", r.name),
        plot::command(r, trace, &scenario.name, window, &limits, unit)?.as_bytes(),
    )?;
    Ok(())
}

/// The figures of all runs together (see [`plot`]): sliding surfaces and bars.
fn write_figures(
    out: &OutputDir,
    scenario: &Scenario,
    runs: &[RunResult],
    traces: &[Trace],
) -> Result<(), CliError> {
    let window = scenario.metrics.window_start;
    let all: Vec<&RunResult> = runs.iter().collect();
    let traced: Vec<&Trace> = traces.iter().collect();
    let bands: Vec<Option<Vec<f64>>> = runs
        .iter()
        .map(|r| boundary_layer(scenario, &r.name))
        .collect();
    if let Some(svg) = plot::internal_signal(
        &all,
        &traced,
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
fn boundary_layer(scenario: &Scenario, name: &str) -> Option<Vec<f64>> {
    use fuzzytrack::scenario::ControllerSpec;
    match &scenario.controller(name)?.spec {
        ControllerSpec::SmcConstant(g, ..) | ControllerSpec::SmcModel(g, ..) => {
            Some(g.boundary_layer.clone())
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's experiment for `duration` seconds, runaways above `runaway_velocity`.
    fn paper(duration: f64, runaway_velocity: f64) -> Scenario {
        let text = fuzzytrack::scenario::PAPER
            .replacen("duration = 10.0 ", &format!("duration = {duration:?} #"), 1)
            .replacen(
                "runaway_velocity = 100.0",
                &format!("runaway_velocity = {runaway_velocity:?}"),
                1,
            );
        Scenario::from_toml(&text, "test").expect("a valid scenario")
    }

    /// Every figure of the runs of `scenario`, streamed into a folder (the runs that end early
    /// traced again from their time series), is the figure drawn from the runs' whole logs.
    fn figures_match(scenario: &Scenario) -> usize {
        let dir = tempfile::tempdir().unwrap();
        let out = OutputDir::create(&dir.path().join("o"), false).unwrap();
        let controllers: Vec<&NamedController> = scenario.controllers.iter().collect();
        let (runs, series) = run_streaming(scenario, &controllers, Some(&out), true, 1).unwrap();
        let Series::Streamed { traces, .. } = series else {
            panic!("streamed")
        };
        let whole = report::run_all(scenario, &controllers);
        let window = scenario.metrics.window_start;
        let (limits, unit) = (scenario.command_limits(), report::command_unit(scenario));
        let logged: Vec<Trace> = whole
            .iter()
            .map(|w| Trace::from_log(&w.log, scenario.sim.period, window))
            .collect();
        let mut early = 0;
        for (((r, t), w), l) in runs.iter().zip(&traces).zip(&whole).zip(&logged) {
            assert_eq!(r.outcome, w.outcome, "{}", r.name);
            assert_eq!(r.samples, w.log.len(), "{}", r.name);
            early += usize::from(!w.outcome.is_completed());
            let name = &scenario.name;
            assert!(
                plot::tracking(r, t, name, window).unwrap()
                    == plot::tracking(w, l, name, window).unwrap(),
                "{}: tracking figure",
                r.name
            );
            assert!(
                plot::command(r, t, name, window, &limits, unit).unwrap()
                    == plot::command(w, l, name, window, &limits, unit).unwrap(),
                "{}: command figure",
                r.name
            );
        }
        let bands = vec![None; runs.len()];
        let all: Vec<&RunResult> = runs.iter().collect();
        let all_whole: Vec<&RunResult> = whole.iter().collect();
        let streamed = plot::internal_signal(
            &all,
            &traces.iter().collect::<Vec<_>>(),
            &bands,
            "s",
            "s",
            "s",
            window,
        );
        let from_logs = plot::internal_signal(
            &all_whole,
            &logged.iter().collect::<Vec<_>>(),
            &bands,
            "s",
            "s",
            "s",
            window,
        );
        assert!(streamed.unwrap() == from_logs.unwrap(), "sliding surfaces");
        early
    }

    #[test]
    fn figures_of_streamed_runs_are_those_of_their_whole_logs() {
        // 2 s: every sample drawn; 7 s: envelopes of 1500 columns of 5 samples.
        assert_eq!(figures_match(&paper(2.0, 100.0)), 0);
        assert_eq!(figures_match(&paper(7.0, 100.0)), 0);
        // Every run ends early, as a runaway (the reference reaches 0.118 rad/s).
        assert_eq!(figures_match(&paper(7.0, 0.05)), 4);
    }
}
