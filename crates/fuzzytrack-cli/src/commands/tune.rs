//! `fuzzytrack tune SCENARIO (--controller NAME | --all) --budget N`: tune each controller's
//! gains with the same number of closed-loop evaluations and the same optimizer settings,
//! nominally or over K trials of a study (`--robust STUDY --trials K`), then compare the
//! tuned controllers and validate them on fresh trials.
//!
//! The folder (journaled and resumable like `sweep`'s; see `fuzzytrack::tune::journal`):
//!
//! ```text
//! manifest.toml, scenario.toml       the tune's identity and the scenario text
//! journal-NAME.csv                   while NAME is searched; evaluations-NAME.csv when done
//! tuned.toml                         the scenario with the tuned gains, runnable
//! tune.md, tune.json                 gains, objective and constraints per controller
//! figures/convergence*.svg           best objective against evaluations
//! compare/                           `fuzzytrack compare tuned.toml` (with --ideal if tuned so)
//! holdout/                           tuned and given gains on fresh study trials: the paired
//!                                    statistics of `sweep` (summary.md, summary.json, figures)
//! ```

mod holdout;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::{ArgGroup, Args};
use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::results::write_atomic;
use fuzzytrack::study::run::default_threads;
use fuzzytrack::tune::journal::{self, BoxInfo, Journal, Manifest};
use fuzzytrack::tune::search::{self, Record, SearchSettings, ThreadPool};
use fuzzytrack::tune::setup::{self, Cases, TuneOptions};
use fuzzytrack::tune::{OptimizerSettings, Problem, Statistic, Status, TuneError};

use crate::output::OutputDir;
use crate::{CliError, plot_tune, report, term, tune_report};

/// Options of `fuzzytrack tune`.
#[derive(Args)]
#[command(group(ArgGroup::new("which").required(true).args(["controller", "all"])))]
pub struct TuneArgs {
    /// Scenario file or built-in name (e.g. paper).
    pub scenario: String,
    /// Tune this controller (by name; repeat for several).
    #[arg(long, short, value_name = "NAME")]
    pub controller: Vec<String>,
    /// Tune every controller of the scenario.
    #[arg(long)]
    pub all: bool,
    /// Evaluations per controller (each runs every case of --robust): the same for all.
    #[arg(long, value_name = "N")]
    pub budget: usize,
    /// What to minimise, over the measures of results.json, e.g. "sum(rms)",
    /// "max(itae) + 0.001*sum(tv)" [default: [tune] objective, else sum(error.rms_rad)].
    #[arg(long, value_name = "EXPR")]
    pub objective: Option<String>,
    /// A constraint, e.g. "max(tv) <= 200", "max(saturated) <= 0.05" (repeat; replaces the
    /// scenario's [tune] constraints). A diverged run is always infeasible.
    #[arg(long = "constraint", value_name = "EXPR <= X")]
    pub constraints: Vec<String>,
    /// A search range, NAME.GAIN[J]=LOW:HIGH[:log|linear] or NAME.GAIN=fixed (NAME: a
    /// controller's name or kind; repeat) [default: [g/100, 100 g] around the scenario's gain,
    /// log scale; see --span].
    #[arg(long = "bounds", value_name = "NAME.GAIN=LOW:HIGH")]
    pub bounds: Vec<String>,
    /// The default search range: this many decades either side of the scenario's gain
    /// [default: [tune] span_decades, else 2].
    #[arg(long, value_name = "DECADES")]
    pub span: Option<f64>,
    /// Tune over trials of a study: a scenario (file or built-in name) whose [study] section
    /// is applied to SCENARIO (it may be SCENARIO itself).
    #[arg(long, value_name = "STUDY")]
    pub robust: Option<String>,
    /// With --robust: trials per candidate (the first K trials of the study, the same for
    /// every candidate) [default: the study's trials].
    #[arg(long, value_name = "K", requires = "robust")]
    pub trials: Option<usize>,
    /// With --robust: the objective's statistic over the trials: mean, quantile:P or cvar:ALPHA.
    #[arg(long, value_name = "STAT", default_value = "mean")]
    pub statistic: String,
    /// The optimizer's seed (the same for every controller).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Particles of the swarm (the same for every controller).
    #[arg(long, value_name = "P", default_value_t = 20)]
    pub particles: usize,
    /// Share of the budget for the Nelder–Mead polish after the swarm, in [0, 1) (the same
    /// for every controller; 0: the swarm alone).
    #[arg(long, value_name = "SHARE", default_value_t = 0.6)]
    pub polish: f64,
    /// Nelder–Mead simplexes of the polish side by side, from the best distinct points of the
    /// swarm: their points are evaluated in parallel (a nominal polish then keeps M threads
    /// busy), each simplex gets a share of the polish's evaluations; the result depends on M,
    /// not on --jobs (the same for every controller).
    #[arg(long, value_name = "M", default_value_t = 1)]
    pub simplexes: usize,
    /// Threads [default: SLURM_CPUS_PER_TASK when set, else every core].
    #[arg(long, short, value_name = "J")]
    pub jobs: Option<usize>,
    /// Tune on the idealised rig (every imperfection off).
    #[arg(long)]
    pub ideal: bool,
    /// Tune folder [default: results/<scenario name>-tune].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the tune in --out (refused if anything that defines it changed).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Delete an existing tune folder and start again.
    #[arg(long)]
    pub force: bool,
    /// Hold-out trials: the tuned and the given gains on fresh trials of the study [default:
    /// 100 when there is a study (--robust, --holdout-study or the scenario's own); 0: none].
    #[arg(long, value_name = "N")]
    pub holdout: Option<usize>,
    /// The study of the hold-out validation [default: --robust's, else the scenario's own].
    #[arg(long, value_name = "STUDY")]
    pub holdout_study: Option<String>,
    /// The hold-out's master seed [default: the study's seed + 1, so no trial is reused].
    #[arg(long, value_name = "S")]
    pub holdout_seed: Option<u64>,
    /// Skip the SVG figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Print tune.json on stdout instead of tune.md.
    #[arg(long)]
    pub json: bool,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(anyhow!("{e}"))
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(anyhow!("{e}"))
}

fn tune_error(e: TuneError) -> CliError {
    match e {
        TuneError::Spec { .. } => bad(e),
        other => failed(other),
    }
}

/// What the folder's manifest says about the problems.
fn manifest(
    scenario: &Scenario,
    problems: &[Problem],
    cases: Option<&Cases>,
    a: &TuneArgs,
) -> Manifest {
    let p0 = &problems[0];
    Manifest {
        program: "fuzzytrack".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        scenario: scenario.name.clone(),
        scenario_sha256: fuzzytrack::study::sha256_hex(scenario.source.as_bytes()),
        study_sha256: cases.map_or_else(String::new, |c| c.study.source_sha256.clone()),
        cases: cases.map_or_else(
            || "nominal".into(),
            |c| format!("trials 0..{} of seed {}", c.trials, c.study.seed),
        ),
        plant: if a.ideal { "ideal" } else { "twin" }.into(),
        objective: p0.objective.to_string(),
        statistic: if cases.is_some() {
            p0.statistic.to_string()
        } else {
            "none (one case)".into()
        },
        constraints: p0.constraints.iter().map(ToString::to_string).collect(),
        budget: a.budget,
        particles: a.particles,
        polish: a.polish,
        simplexes: a.simplexes,
        seed: a.seed.to_string(),
        boxes: problems
            .iter()
            .map(|p| BoxInfo {
                controller: p.name.clone(),
                params: p
                    .params
                    .iter()
                    .map(|q| {
                        format!(
                            "{}: {:e}..{:e} ({})",
                            q.label(),
                            q.low,
                            q.high,
                            q.scale.as_str()
                        )
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// Prepares the folder: refuses another tune's folder on --resume, deletes only a tune
/// folder on --force. Returns whether a previous tune is continued.
fn prepare_folder(dir: &Path, m: &Manifest, a: &TuneArgs) -> Result<bool, CliError> {
    let has_manifest = dir.join(journal::MANIFEST).exists();
    if a.resume && has_manifest {
        let found = Manifest::read(dir).map_err(bad)?;
        let d = found.differences(m);
        if !d.is_empty() {
            return Err(bad(format!(
                "{}: cannot resume: this folder holds another tune ({}); start a new one with another --out, or --force",
                dir.display(),
                d.join("; ")
            )));
        }
        return Ok(true);
    }
    if dir.exists() {
        let empty = std::fs::read_dir(dir)
            .map(|mut r| r.next().is_none())
            .unwrap_or(false);
        if a.force {
            if !has_manifest && !empty {
                return Err(bad(format!(
                    "{}: exists and is not a tune folder; not deleting it",
                    dir.display()
                )));
            }
            std::fs::remove_dir_all(dir)
                .with_context(|| format!("cannot delete {}", dir.display()))?;
        } else if !a.resume && !empty {
            return Err(bad(format!(
                "tune folder {} already exists; continue it with --resume, replace it with --force, or choose another --out",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    Ok(false)
}

/// Searches one controller, journaling each generation; reuses what the folder holds.
fn search_one(
    dir: &Path,
    p: &Problem,
    settings: &SearchSettings,
    pool: &ThreadPool,
) -> Result<Vec<Record>, CliError> {
    let (known, complete, dropped) = journal::read(dir, p).map_err(failed)?;
    if !known.is_empty() {
        term::note(&format!(
            "fuzzytrack: {}: {} evaluations already in the folder{}",
            p.name,
            known.len(),
            if dropped > 0 {
                format!(", {dropped} torn lines dropped (run again)")
            } else {
                String::new()
            }
        ));
    }
    let start = Instant::now();
    let mut last = Instant::now();
    let mut done = known.len().min(settings.budget);
    let mut journal = if complete {
        None
    } else {
        Some(Journal::open(dir, p, &known).map_err(failed)?)
    };
    let name = p.name.clone();
    let budget = settings.budget;
    let mut best = f64::NAN;
    let records = search::search(p, settings, pool, &known, &mut |new| {
        if let Some(j) = journal.as_mut() {
            j.append(new)
                .map_err(|e| TuneError::Journal(format!("cannot write the journal: {e}")))?;
        }
        done += new.len();
        for r in new {
            if r.eval.status == Status::Feasible && (best.is_nan() || r.eval.objective < best) {
                best = r.eval.objective;
            }
        }
        if last.elapsed().as_secs_f64() >= 10.0 {
            last = Instant::now();
            term::note(&format!(
                "fuzzytrack: {name}: {done}/{budget} evaluations, best feasible objective {best:.4e}, {:.0} s",
                start.elapsed().as_secs_f64()
            ));
        }
        Ok(())
    })
    .map_err(tune_error)?;
    if !complete {
        journal::finish(dir, p, &records).map_err(failed)?;
    }
    term::note(&format!(
        "fuzzytrack: {}: {} evaluations ({} closed-loop runs) in {:.1} s",
        p.name,
        records.len(),
        records.len() * p.cases(),
        start.elapsed().as_secs_f64()
    ));
    Ok(records)
}

/// Runs the tune.
pub fn run(a: &TuneArgs) -> Result<ExitCode, CliError> {
    let (scenario, base) = super::sweep::load(&a.scenario)?;
    super::warn_setup(
        &if a.ideal {
            scenario.idealised()
        } else {
            scenario.clone()
        },
        true,
    );
    let statistic = Statistic::parse(&a.statistic).map_err(|m| bad(format!("--statistic: {m}")))?;
    let cases = match &a.robust {
        Some(name) => {
            let (study_scenario, _) = super::sweep::load(name)?;
            Some(
                setup::robust_cases(&scenario, base.as_deref(), &study_scenario, a.trials, None)
                    .map_err(tune_error)?,
            )
        }
        None => None,
    };
    let options = TuneOptions {
        controllers: a.controller.clone(),
        objective: a.objective.clone(),
        constraints: (!a.constraints.is_empty()).then(|| a.constraints.clone()),
        bounds: a.bounds.clone(),
        statistic,
        ideal: a.ideal,
        span_decades: a.span,
    };
    let problems = setup::problems(&scenario, base.as_deref(), &options, cases.as_ref())
        .map_err(tune_error)?;
    if a.simplexes == 0 {
        return Err(bad(format!(
            "--simplexes {}: must be at least 1",
            a.simplexes
        )));
    }
    if !(0.0..1.0).contains(&a.polish) {
        return Err(bad(format!(
            "--polish {}: must lie in [0, 1) (the share of the budget for Nelder–Mead)",
            a.polish
        )));
    }
    if a.budget < a.particles || a.particles == 0 {
        return Err(bad(format!(
            "--budget {}: must be at least the number of particles ({}, --particles)",
            a.budget, a.particles
        )));
    }
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("{}-tune", scenario.name)));
    let m = manifest(&scenario, &problems, cases.as_ref(), a);
    let holdout_plan = holdout::plan(a, &scenario, cases.as_ref())?;
    let resumed = prepare_folder(&dir, &m, a)?;
    if !resumed {
        write_atomic(&dir.join("scenario.toml"), scenario.source.as_bytes())
            .and_then(|()| write_atomic(&dir.join(journal::MANIFEST), m.to_text().as_bytes()))
            .with_context(|| format!("cannot write into {}", dir.display()))?;
    }
    let threads = default_threads(a.jobs);
    let pool = search::pool(threads).map_err(tune_error)?;
    let settings = SearchSettings {
        budget: a.budget,
        optimizer: OptimizerSettings {
            particles: a.particles,
            polish: a.polish,
            simplexes: a.simplexes,
            ..OptimizerSettings::default()
        },
        seed: a.seed,
    };
    term::note(&format!(
        "fuzzytrack: tuning {} of {} ({}{}): {} evaluations each{}, {}, seed {}; {} threads",
        problems
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        scenario.name,
        scenario.origin,
        if a.ideal { ", idealised rig" } else { "" },
        a.budget,
        cases.as_ref().map_or_else(String::new, |c| format!(
            " over {} study trials ({})",
            c.trials, problems[0].statistic
        )),
        optimizer_text(a, problems[0].params.len()),
        a.seed,
        threads
    ));

    let mut results = Vec::with_capacity(problems.len());
    for p in &problems {
        let records = search_one(&dir, p, &settings, &pool)?;
        let start: Vec<f64> = p.params.iter().map(|q| q.start).collect();
        let given = p.evaluate_many(&[start], &pool).remove(0);
        results.push((records, given));
    }
    finish(
        &dir,
        a,
        &scenario,
        base.as_deref(),
        &problems,
        &results,
        cases.as_ref(),
        &m,
        holdout_plan,
        &pool,
    )
}

/// The optimizer and its split of the budget, for the reports (`dim`: gains of one problem).
fn optimizer_text(a: &TuneArgs, dim: usize) -> String {
    let settings = OptimizerSettings {
        particles: a.particles,
        polish: a.polish,
        simplexes: a.simplexes,
        ..OptimizerSettings::default()
    };
    let (swarm, polish) = fuzzytrack::tune::optimize::split(a.budget, dim, &settings);
    let pso = format!(
        "argmin particle swarm (SPSO 2011 weights), {} particles, {} generations ({swarm} evaluations)",
        a.particles,
        fuzzytrack::tune::optimize::generations(swarm, a.particles) + 1
    );
    if polish == 0 {
        pso
    } else if a.simplexes == 1 {
        format!("{pso}, then argmin Nelder–Mead from the best point ({polish} evaluations)")
    } else {
        format!(
            "{pso}, then {} argmin Nelder–Mead simplexes side by side from the best distinct points ({polish} evaluations)",
            a.simplexes
        )
    }
}

/// The command that compares the tuned scenario `file` as it was tuned (`--ideal` if so),
/// runnable as printed from the current folder.
fn compare_hint(file: &Path, a: &TuneArgs) -> String {
    format!(
        "fuzzytrack compare {}{}",
        fuzzytrack::study::results::shell_path(file),
        if a.ideal { " --ideal" } else { "" }
    )
}

/// Writes the tuned scenario, the summary, the figures, the comparison and the hold-out.
#[allow(clippy::too_many_arguments)]
fn finish(
    dir: &Path,
    a: &TuneArgs,
    scenario: &Scenario,
    base: Option<&Path>,
    problems: &[Problem],
    results: &[(Vec<Record>, fuzzytrack::tune::Evaluation)],
    cases: Option<&Cases>,
    m: &Manifest,
    holdout_plan: Option<holdout::Plan>,
    pool: &ThreadPool,
) -> Result<ExitCode, CliError> {
    let write = |rel: &str, bytes: &[u8]| -> Result<(), CliError> {
        let p = dir.join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        write_atomic(&p, bytes).with_context(|| format!("cannot write {}", p.display()))?;
        Ok(())
    };
    let optimizer = optimizer_text(a, problems[0].params.len());
    let mut controllers = Vec::new();
    let mut tuned = Vec::new();
    for (p, (records, given)) in problems.iter().zip(results) {
        let best = search::best(records).expect("the budget is at least one generation");
        controllers.push(tune_report::controller(p, records, best, given));
        let index = scenario
            .controllers
            .iter()
            .position(|c| c.name == p.name)
            .expect("tuned controllers come from the scenario");
        let comment = if best.eval.status == Status::Feasible {
            vec![format!(
                "{}: gains tuned by `fuzzytrack tune` ({} evaluations, {}, seed {}): {} = {:.6e} ({} gains: {:.6e})",
                p.name,
                records.len(),
                m.cases,
                a.seed,
                p.objective,
                best.eval.objective,
                scenario.name,
                given.objective
            )]
        } else {
            vec![format!(
                "{}: `fuzzytrack tune` found no feasible gains in {} evaluations; these are the least infeasible ({}, violation {:.3e})",
                p.name,
                records.len(),
                best.eval.status.as_str(),
                best.eval.violation
            )]
        };
        tuned.push((index, p, best, comment));
    }
    let summary = tune_report::TuneSummary {
        program: "fuzzytrack",
        version: env!("CARGO_PKG_VERSION"),
        scenario: scenario.name.clone(),
        origin: scenario.origin.clone(),
        plant: if a.ideal { "ideal" } else { "twin" },
        objective: m.objective.clone(),
        statistic: m.statistic.clone(),
        cases: m.cases.clone(),
        cases_per_evaluation: problems[0].cases(),
        constraints: m.constraints.clone(),
        budget: a.budget,
        optimizer: optimizer.clone(),
        seed: a.seed,
        controllers,
    };
    let header = format!(
        "Tuned by `fuzzytrack tune` from {} ({}): objective {}{}, {} evaluations per controller, {}, seed {}; run it from its folder with `{}`.\n\
         Constraints: {}. Tuned gains are marked below; the rest of the file is unchanged.{}",
        scenario.origin,
        if a.ideal { "idealised rig" } else { "twin" },
        m.objective,
        if cases.is_some() {
            format!(" ({} over {})", m.statistic, m.cases)
        } else {
            String::new()
        },
        a.budget,
        optimizer,
        a.seed,
        compare_hint(Path::new("tuned.toml"), a),
        if m.constraints.is_empty() {
            "none beyond completing every run".to_owned()
        } else {
            m.constraints.join(", ")
        },
        match base {
            Some(b) if !b.as_os_str().is_empty() => format!(
                "\nRelative file names in it refer to the folder {}.",
                b.display()
            ),
            _ => String::new(),
        }
    );
    let tuned_text = tune_report::tuned_toml(&scenario.source, &header, &tuned);
    write("tuned.toml", tuned_text.as_bytes())?;
    if !a.no_figures {
        let runs: Vec<(&str, &[Record])> = problems
            .iter()
            .zip(results)
            .map(|(p, (r, _))| (p.name.as_str(), r.as_slice()))
            .collect();
        let title = format!(
            "{}: {} evaluations per controller ({})",
            scenario.name,
            a.budget,
            if a.ideal { "ideal" } else { "twin" }
        );
        write(
            "figures/convergence.svg",
            plot_tune::convergence(&runs, &m.objective, &title)?.as_bytes(),
        )?;
        for (i, (name, records)) in runs.iter().enumerate() {
            write(
                &format!("figures/convergence-{name}.svg"),
                plot_tune::convergence_one(name, i, records, &m.objective, name)?.as_bytes(),
            )?;
        }
    }

    // `fuzzytrack compare` on the tuned scenario.
    let origin = dir.join("tuned.toml").display().to_string();
    let tuned_scenario = Scenario::from_toml_in(&tuned_text, &origin, base)
        .map_err(|e| failed(format!("the tuned scenario does not load: {e}")))?;
    let tuned_scenario = if a.ideal {
        tuned_scenario.idealised()
    } else {
        tuned_scenario
    };
    let controllers: Vec<_> = tuned_scenario.controllers.iter().collect();
    let runs = report::run_all(&tuned_scenario, &controllers);
    let out = OutputDir::create(&dir.join("compare"), true)?;
    let results_json =
        serde_json::to_string_pretty(&report::results(&tuned_scenario, a.ideal, &runs))
            .context("cannot encode the results")?;
    super::compare::write_outputs(&out, &tuned_scenario, &runs, &results_json, !a.no_figures)?;
    out.commit()?;
    write(
        "compare.txt",
        report::table(&tuned_scenario, a.ideal, &runs).as_bytes(),
    )?;

    let mut md = summary.to_markdown();
    if let Some(plan) = holdout_plan {
        md.push_str(&holdout::run(
            dir,
            a,
            scenario,
            base,
            &tuned_text,
            problems,
            plan,
            pool,
        )?);
    }
    let json = serde_json::to_string_pretty(&summary).context("cannot encode the summary")? + "\n";
    write("tune.md", md.as_bytes())?;
    write("tune.json", json.as_bytes())?;
    term::note(&format!(
        "fuzzytrack: tune written to {}; run the tuned gains with `{}`",
        dir.display(),
        compare_hint(&dir.join("tuned.toml"), a)
    ));
    term::print_stdout(if a.json { &json } else { &md }).context("cannot write to stdout")?;
    let infeasible: Vec<&str> = summary
        .controllers
        .iter()
        .filter(|c| !c.found_feasible)
        .map(|c| c.name.as_str())
        .collect();
    if infeasible.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        term::note(&format!(
            "{} no feasible gains found for {} in {} evaluations: the constraints cannot be met in the search box (see tune.md); the least infeasible gains are in tuned.toml",
            term::red("fuzzytrack:"),
            infeasible.join(", "),
            a.budget
        ));
        Ok(ExitCode::from(1))
    }
}
