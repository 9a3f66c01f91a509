//! Hold-out validation of a tune: the tuned controllers and the scenario's own (named
//! `NAME-given`; a controller that was not tuned is left out, and the report says so) on fresh
//! trials of a study (its seed + 1 by default, so no tuning trial is
//! reused), every controller on every trial (paired), with `sweep`'s statistics: win rates
//! with Wilson intervals, Wilcoxon signed-rank tests, bootstrap intervals. The folder
//! `holdout/` is a study folder like `sweep`'s (journaled, resumable), on the idealised rig
//! when the tune was.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, anyhow};
use fuzzytrack::metrics;
use fuzzytrack::scenario::{Scenario, default_controller_name};
use fuzzytrack::study::results::{self, Journal, Manifest};
use fuzzytrack::study::{ControllerRun, Shard, Study, StudyOptions, TrialResult, summary};
use fuzzytrack::tune::search::ThreadPool;
use fuzzytrack::tune::{Cases, Problem};
use rayon::prelude::*;
use toml::{Table, Value};

use super::TuneArgs;
use crate::{CliError, term};

/// Which study, how many trials, which seed.
pub struct Plan {
    study: Table,
    origin: String,
    trials: usize,
    seed: u64,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(anyhow!("{e}"))
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(anyhow!("{e}"))
}

/// The hold-out to run after the tune, checked before the tune starts; `None` when there is
/// no study or `--holdout 0`.
pub fn plan(
    a: &TuneArgs,
    scenario: &Scenario,
    cases: Option<&Cases>,
) -> Result<Option<Plan>, CliError> {
    let trials = a.holdout.unwrap_or(100);
    if trials == 0 {
        return Ok(None);
    }
    let source = match (&a.holdout_study, &a.robust) {
        (Some(s), _) | (None, Some(s)) => Some(super::super::sweep::load(s)?.0),
        (None, None) => scenario.study.is_some().then(|| scenario.clone()),
    };
    let Some(source) = source else {
        if a.holdout.is_some() {
            return Err(bad(
                "--holdout: no study to draw trials from: give --holdout-study STUDY or --robust STUDY",
            ));
        }
        term::note(
            "fuzzytrack: no hold-out validation (no study: give --holdout-study STUDY to validate on fresh trials)",
        );
        return Ok(None);
    };
    // The study must apply to this scenario; its seed gives the hold-out's default.
    let c = match cases {
        Some(c) if a.holdout_study.is_none() => c.clone(),
        _ => fuzzytrack::tune::setup::robust_cases(scenario, None, &source, Some(trials), None)
            .map_err(|e| bad(format!("--holdout-study: {e}")))?,
    };
    let seed = a.holdout_seed.unwrap_or(c.study.seed.wrapping_add(1));
    Ok(Some(Plan {
        study: source.study.clone().expect("checked above"),
        origin: source.origin.clone(),
        trials,
        seed,
    }))
}

/// The hold-out scenario: the tuned controllers of the tuned scenario (not the others: their
/// gains are the scenario's, and under their plain names they would pass for tuned), the
/// scenario's own version of each, renamed `NAME-given`, and the study.
fn scenario_text(
    tuned: &str,
    original: &str,
    problems: &[Problem],
    plan: &Plan,
) -> Result<String, CliError> {
    let mut t: Table = tuned
        .parse()
        .map_err(|e| failed(format!("tuned.toml: {e}")))?;
    let o: Table = original
        .parse()
        .map_err(|e| failed(format!("scenario: {e}")))?;
    let given: Vec<Value> = o
        .get("controller")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    if let Some(Value::Array(cs)) = t.get_mut("controller") {
        cs.retain(|c| {
            let name = c
                .get("name")
                .and_then(Value::as_str)
                .map_or_else(|| default_name(c), str::to_owned);
            problems.iter().any(|p| p.name == name)
        });
        for p in problems {
            let Some(i) = given.iter().position(|c| {
                c.get("name").and_then(Value::as_str).map(str::to_owned) == Some(p.name.clone())
                    || default_name(c) == p.name
            }) else {
                continue;
            };
            let mut c = given[i].clone();
            if let Value::Table(ct) = &mut c {
                ct.insert("name".into(), Value::String(format!("{}-given", p.name)));
            }
            cs.push(c);
        }
    }
    if let Some(Value::Table(meta)) = t.get_mut("scenario") {
        let name = meta
            .get("name")
            .and_then(Value::as_str)
            .unwrap_or("scenario")
            .to_owned();
        meta.insert("name".into(), Value::String(format!("{name}-holdout")));
    }
    t.insert("study".into(), Value::Table(plan.study.clone()));
    toml::to_string(&t).map_err(|e| failed(format!("hold-out scenario: {e}")))
}

/// The name a `[[controller]]` table gets without a `name` key: the scenario's own rule.
fn default_name(c: &Value) -> String {
    default_controller_name(c.get("kind").and_then(Value::as_str).unwrap_or("")).to_owned()
}

/// Every controller on trial `k` (on the idealised rig if `ideal`).
fn run_trial(study: &Study, k: usize, ideal: bool) -> Result<TrialResult, CliError> {
    let (draws, s) = study.trial_scenario(k).map_err(bad)?;
    let s = if ideal { s.idealised() } else { s };
    let mut sim = s.simulation();
    let limits = s.command_limits();
    let runs = s
        .controllers
        .iter()
        .map(|c| {
            let mut controller = c.build().expect("validated with the trial's scenario");
            let outcome = sim
                .run(controller.as_mut())
                .expect("controllers are built for the scenario's robot");
            ControllerRun {
                name: c.name.clone(),
                outcome,
                metrics: metrics::from_log(sim.log(), s.sim.period, &limits, &s.metrics),
            }
        })
        .collect();
    Ok(TrialResult { draws, runs })
}

/// Runs (or resumes) the hold-out in `dir/holdout`; returns a section for tune.md.
#[allow(clippy::too_many_arguments)]
pub fn run(
    dir: &Path,
    a: &TuneArgs,
    scenario: &Scenario,
    base: Option<&Path>,
    tuned: &str,
    problems: &[Problem],
    plan: Plan,
    pool: &ThreadPool,
) -> Result<String, CliError> {
    let text = scenario_text(tuned, &scenario.source, problems, &plan)?;
    let hdir = dir.join("holdout");
    let origin = hdir.join("scenario.toml").display().to_string();
    let s = Scenario::from_toml_in(&text, &origin, base).map_err(failed)?;
    let study = Study::new(
        &s,
        base,
        StudyOptions {
            trials: Some(plan.trials),
            seed: Some(plan.seed),
        },
    )
    .map_err(bad)?;
    study.check_supports().map_err(bad)?;
    let manifest = Manifest::new(&study, Shard::ALL);
    if hdir.join(results::MANIFEST).exists() {
        let same = Manifest::read(&hdir)
            .map(|m| m.differences(&manifest).is_empty())
            .unwrap_or(false);
        if !same {
            std::fs::remove_dir_all(&hdir)
                .with_context(|| format!("cannot delete the stale {}", hdir.display()))?;
        }
    }
    std::fs::create_dir_all(&hdir).with_context(|| format!("cannot create {}", hdir.display()))?;
    results::write_atomic(&hdir.join(results::SCENARIO), study.source.as_bytes())
        .and_then(|()| {
            results::write_atomic(&hdir.join(results::MANIFEST), manifest.to_text().as_bytes())
        })
        .with_context(|| format!("cannot write into {}", hdir.display()))?;
    let layout = study.layout();
    let all: Vec<usize> = (0..study.trials).collect();
    let blocks = if hdir.join(results::RESULTS).exists() {
        results::read_results(&hdir, &layout).map_err(failed)?
    } else {
        let (mut journal, done) = Journal::open(&hdir, &layout).map_err(failed)?;
        let todo: Vec<usize> = all
            .iter()
            .copied()
            .filter(|t| !done.trials.contains_key(t))
            .collect();
        term::note(&format!(
            "fuzzytrack: hold-out: {} controllers on {} fresh trials of the study of {} (seed {}){}",
            layout.controllers.len(),
            study.trials,
            plan.origin,
            study.seed,
            if done.trials.is_empty() {
                String::new()
            } else {
                format!(", {} already done", done.trials.len())
            }
        ));
        let chunk = 4 * pool.current_num_threads().max(1);
        for part in todo.chunks(chunk) {
            let rs: Vec<Result<TrialResult, CliError>> = pool.install(|| {
                part.par_iter()
                    .map(|&k| run_trial(&study, k, a.ideal))
                    .collect()
            });
            let mut text = String::new();
            for r in rs {
                text.push_str(&results::rows(&study, &r?));
            }
            journal
                .append(&text)
                .map_err(|e| failed(format!("cannot write the hold-out journal: {e}")))?;
        }
        journal.sync().ok();
        results::finish(&hdir, &layout, &all).map_err(failed)?
    };
    super::super::sweep::report(&study, &blocks, !a.no_figures, &|rel, bytes| {
        let p = hdir.join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)?;
        }
        results::write_atomic(&p, bytes).map_err(anyhow::Error::from)
    })?;
    let untuned: Vec<&str> = scenario
        .controllers
        .iter()
        .map(|c| c.name.as_str())
        .filter(|n| problems.iter().all(|p| p.name != *n))
        .collect();
    Ok(section(
        &summary::summarise(&study, &blocks),
        problems,
        &untuned,
    ))
}

/// The hold-out's headline: tuned against given gains, and tuned against tuned; `untuned`:
/// the scenario's controllers that were not tuned (and so not validated).
fn section(s: &summary::Summary, problems: &[Problem], untuned: &[&str]) -> String {
    let tuned: Vec<&str> = problems.iter().map(|p| p.name.as_str()).collect();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n## Hold-out validation\n\n{} fresh trials of the study (seed {}), not used for tuning; every controller on every trial. `NAME-given` is the scenario's own gains. Full statistics in `holdout/summary.md`.\n",
        s.trials, s.seed
    );
    if !untuned.is_empty() {
        let _ = writeln!(
            out,
            "Not tuned, so not in the hold-out: {}.\n",
            untuned.join(", ")
        );
    }
    let _ = writeln!(
        out,
        "| controller | joint | median RMS [deg] | 95 % RMS [deg] | mean RMS [deg] [95 % bootstrap CI] | failed |\n|---|---|---|---|---|---|"
    );
    for c in &s.controllers {
        for j in &c.joints {
            let m = &j.rms_rad;
            let _ = writeln!(
                out,
                "| {} | {} | {:.4} | {:.4} | {:.4} [{:.4}, {:.4}] | {} of {} |",
                c.name,
                j.joint,
                m.median.to_degrees(),
                m.p95.to_degrees(),
                m.mean.to_degrees(),
                m.mean_ci95[0].to_degrees(),
                m.mean_ci95[1].to_degrees(),
                c.failed,
                c.runs
            );
        }
    }
    let _ = writeln!(
        out,
        "\nPaired comparisons of the RMS error (win rate of A: share of the trials where A's error is smaller, Wilson 95 % interval; Wilcoxon signed-rank p):\n\n| A | B | joint | win rate of A [95 % CI] | median A − B [deg] | p |\n|---|---|---|---|---|---|"
    );
    for c in s.comparisons.iter().filter(|c| c.metric == "rms_rad") {
        let relevant = (tuned.contains(&c.a.as_str()) && tuned.contains(&c.b.as_str()))
            || c.b.strip_suffix("-given") == Some(c.a.as_str())
            || c.a.strip_suffix("-given") == Some(c.b.as_str());
        if !relevant {
            continue;
        }
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.1} % [{:.1}, {:.1}] | {:.4} | {:.2e} |",
            c.a,
            c.b,
            c.joint,
            100.0 * c.win_rate_a,
            100.0 * c.win_rate_a_ci95[0],
            100.0 * c.win_rate_a_ci95[1],
            c.median_difference.to_degrees(),
            c.wilcoxon.p_value
        );
    }
    out
}
