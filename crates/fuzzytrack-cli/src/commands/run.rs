//! `fuzzytrack run --controller NAME`: one controller of a scenario; `run --trial K`: one
//! trial of a study, replayed exactly.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::anyhow;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::results::{self, Manifest};
use fuzzytrack::study::{ControllerRun, Sampling, Shard, Study, StudyOptions, TrialResult};

use super::word;
use crate::output::OutputDir;
use crate::{CliError, RunOptions, term};

fn bad(message: impl std::fmt::Display) -> CliError {
    CliError::BadInput(anyhow!("{message}"))
}

/// Runs one controller and writes its outputs (the time series thinned to every `every`-th
/// sample).
pub fn run(name: &str, opts: &RunOptions, every: usize) -> Result<ExitCode, CliError> {
    let scenario = super::scenario_for(opts)?;
    let controller = scenario
        .find_controller(name)
        .map_err(|e| CliError::BadInput(anyhow!(e)))?;
    super::warn_setup(&scenario, true);
    let dest = super::out_dir(opts, &format!("{}-{}", scenario.name, controller.name));
    crate::budget::check_streamed(
        &scenario,
        &[controller],
        !opts.no_files,
        super::limits(opts),
        &dest,
        &super::one_controller(opts),
        every,
    )?;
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
    let (runs, series) =
        super::compare::run_streaming(&scenario, &[controller], out.as_ref(), true, every)?;
    term::note(&format!(
        "  {:<10} {} ({:.1} ms)",
        runs[0].name,
        runs[0].outcome,
        runs[0].wall_seconds * 1e3
    ));
    super::compare::finish(&scenario, opts.ideal, &runs, series, out, opts.json, true)
}

/// What `run --trial` was asked for.
pub struct TrialArgs<'a> {
    /// The trial.
    pub trial: usize,
    /// One controller (by name) or every one.
    pub controller: Option<&'a str>,
    /// `--trials`: the study's trial count.
    pub trials: Option<usize>,
    /// `--seed`: the study's master seed.
    pub seed: Option<u64>,
    /// `--study DIR`: the study folder to take trials, sampling, seed and scenario from.
    pub study: Option<&'a Path>,
    /// `--log-every K`: the time series keep every K-th sample.
    pub every: usize,
}

impl TrialArgs<'_> {
    /// This command line with `--controller NAME` (for the memory check's ways out).
    fn command(&self, opts: &RunOptions, controller: Option<&str>) -> String {
        let mut cmd = format!("fuzzytrack run --trial {}", self.trial);
        if let Some(c) = controller.or(self.controller) {
            cmd.push_str(&format!(" --controller {}", word(c)));
        }
        if let Some(s) = &opts.scenario {
            cmd.push_str(&format!(" {}", word(s)));
        }
        if let Some(d) = self.study {
            cmd.push_str(&format!(" --study {}", results::shell_path(d)));
        }
        if let Some(n) = self.trials {
            cmd.push_str(&format!(" --trials {n}"));
        }
        if let Some(s) = self.seed {
            cmd.push_str(&format!(" --seed {s}"));
        }
        cmd + &super::run_flags(opts)
    }
}

/// The study a trial is replayed from: its nominal scenario and the folder its relative file
/// names refer to, the options that fix its trials, and its folder when it was given.
struct Source {
    scenario: Scenario,
    base: Option<PathBuf>,
    options: StudyOptions,
    folder: Option<(PathBuf, Manifest)>,
}

/// `--study DIR`: the study as its folder records it. A scenario given with it must be the
/// study's own (the SHA-256 of its text); without one the study's own copy is used.
fn from_folder(dir: &Path, t: &TrialArgs, opts: &RunOptions) -> Result<Source, CliError> {
    if !dir.join(results::MANIFEST).is_file() {
        return Err(bad(format!(
            "--study {}: not a study folder (it has no {}); give the folder `fuzzytrack sweep` \
             wrote (--out of the sweep)",
            dir.display(),
            results::MANIFEST
        )));
    }
    let m = Manifest::read(dir).map_err(bad)?;
    let (scenario, base) = if let Some(arg) = &opts.scenario {
        let (s, base) = super::sweep::load(arg)?;
        if fuzzytrack::study::sha256_hex(s.source.as_bytes()) != m.scenario_sha256 {
            let mut o = opts.clone();
            o.scenario = None;
            return Err(bad(format!(
                "{arg} is not the scenario of the study in {} (the SHA-256 of its text is not \
                 the one in {}: it was edited since, or it is another scenario); replay with \
                 the study's own copy: {}",
                dir.display(),
                results::MANIFEST,
                t.command(&o, None)
            )));
        }
        (s, base)
    } else {
        let Some(found) = results::study_scenario(dir, &m) else {
            return Err(bad(format!(
                "{}: missing, or not the text whose SHA-256 the manifest records",
                dir.join(results::SCENARIO).display()
            )));
        };
        let s = match &found.path {
            Some(p) => {
                let text =
                    std::fs::read_to_string(p).map_err(|e| bad(format!("{}: {e}", p.display())))?;
                Scenario::from_toml_in(&text, &p.display().to_string(), found.base.as_deref())
                    .map_err(bad)?
            }
            None => m
                .scenario_file
                .as_deref()
                .and_then(|f| f.strip_prefix("builtin:"))
                .and_then(Scenario::builtin)
                .ok_or_else(|| bad(format!("{}: no such built-in scenario", dir.display())))?,
        };
        (s, found.base)
    };
    let seed = m.seed.parse().map_err(|_| {
        bad(format!(
            "{}: seed {:?} is not a number",
            dir.display(),
            m.seed
        ))
    })?;
    let options = StudyOptions {
        trials: (m.sampling != Sampling::Grid.as_str()).then_some(m.trials),
        seed: Some(seed),
    };
    Ok(Source {
        scenario,
        base,
        options,
        folder: Some((dir.to_path_buf(), m)),
    })
}

/// A scenario without its study folder: refused when the trial depends on a setting the
/// scenario does not fix (a Latin hypercube's trial count), else drawn with the scenario's
/// own settings, which are said.
fn from_scenario(t: &TrialArgs, opts: &RunOptions) -> Result<Source, CliError> {
    let arg = opts.scenario.as_deref().unwrap_or("paper");
    let (scenario, base) = super::sweep::load(arg)?;
    let options = StudyOptions {
        trials: t.trials,
        seed: t.seed,
    };
    let study = Study::new(&scenario, base.as_deref(), options).map_err(bad)?;
    let default_folder = PathBuf::from("results").join(crate::output::safe_name(
        &format!("{}-study", scenario.name),
        "scenario",
    ));
    let found = Manifest::read(&default_folder)
        .ok()
        .filter(|m| m.scenario_sha256 == study.source_sha256);
    let with_study = |dir: &str| {
        let mut o = opts.clone();
        o.scenario = None;
        TrialArgs {
            study: Some(Path::new(dir)),
            trials: None,
            seed: None,
            ..*t
        }
        .command(&o, None)
    };
    // The study this scenario's sweep wrote by default, run with other settings: its trial K
    // is another trial than the one these settings draw.
    if let Some(m) = &found
        && (m.seed != study.seed.to_string()
            || (study.spec.sampling == Sampling::Lhs && m.trials != study.trials))
    {
        return Err(bad(format!(
            "{}: the study in {} was swept with seed {} and {} trials, this would draw trial {} \
             with seed {} and {} trials, another trial; replay the study's: {}",
            scenario.origin,
            default_folder.display(),
            m.seed,
            m.trials,
            t.trial,
            study.seed,
            study.trials,
            with_study(&default_folder.display().to_string())
        )));
    }
    if study.spec.sampling == Sampling::Lhs && t.trials.is_none() {
        let example = match &found {
            Some(_) => format!(
                "; the study in {} is one: {}",
                default_folder.display(),
                with_study(&default_folder.display().to_string())
            ),
            None => String::new(),
        };
        return Err(bad(format!(
            "{}: trial {} of a Latin hypercube study depends on the study's trial count, which \
             `sweep --trials` changes and the scenario alone does not fix: add --study DIR, the \
             folder `fuzzytrack sweep` wrote (it records the trials, sampling and seed), or \
             --trials N with the study's trial count (the scenario's own is {}){example}",
            scenario.origin, t.trial, study.trials
        )));
    }
    term::note(&format!(
        "fuzzytrack: trial {} drawn with {} sampling, seed {}{} ({}); a study swept with \
         another --seed{} is replayed with --study DIR",
        t.trial,
        study.spec.sampling.as_str(),
        study.seed,
        if study.spec.sampling == Sampling::Lhs {
            format!(", {} trials", study.trials)
        } else {
            String::new()
        },
        if t.seed.is_some() {
            "--seed"
        } else {
            "the scenario's seed"
        },
        if study.spec.sampling == Sampling::Lhs {
            " or --trials"
        } else {
            ""
        }
    ));
    Ok(Source {
        scenario,
        base,
        options,
        folder: None,
    })
}

/// Refuses a study folder whose manifest does not describe its scenario; warns when another
/// program version wrote it.
fn check_folder(study: &Study, dir: &Path, m: &Manifest) -> Result<(), CliError> {
    let expected = Manifest::new(
        study,
        Shard {
            index: m.shard.index,
            count: m.shard.count,
        },
    );
    let (version, other): (Vec<String>, Vec<String>) = m
        .differences(&expected)
        .into_iter()
        .partition(|d| d.starts_with("program version"));
    if !other.is_empty() {
        return Err(bad(format!(
            "{}: its manifest does not describe its scenario ({})",
            dir.display(),
            other.join("; ")
        )));
    }
    if !version.is_empty() {
        term::note(&format!(
            "{} {}: written by fuzzytrack {}, this is {}: the replay may differ from its rows",
            term::yellow("warning:"),
            dir.display(),
            m.version,
            env!("CARGO_PKG_VERSION")
        ));
    }
    Ok(())
}

/// `fuzzytrack run --trial K`: replays trial `k` of a study exactly (the same draws, hence the
/// same measures as its rows in `results.csv`), for one controller or all. With `--study DIR`
/// the trials, sampling, seed and scenario are the study folder's. The trial's own scenario
/// is written as `scenario.toml` (`fuzzytrack compare` runs it again) and its rows, as the
/// study writes them, as `trial.csv`.
pub fn run_trial(t: &TrialArgs, opts: &RunOptions) -> Result<ExitCode, CliError> {
    if opts.ideal {
        return Err(bad(
            "--trial replays a study trial as drawn; --ideal would change it",
        ));
    }
    let source = match t.study {
        Some(dir) => from_folder(dir, t, opts)?,
        None => from_scenario(t, opts)?,
    };
    let nominal = &source.scenario;
    let study = Study::new(nominal, source.base.as_deref(), source.options).map_err(bad)?;
    if let Some((dir, m)) = &source.folder {
        check_folder(&study, dir, m)?;
    }
    let (draws, scenario) = study.trial_scenario(t.trial).map_err(bad)?;
    let controllers: Vec<_> = match t.controller {
        Some(n) => match scenario.controller(n) {
            Some(c) => vec![c],
            None => {
                return Err(bad(format!("{}: no controller called {n}", nominal.origin)));
            }
        },
        None => scenario.controllers.iter().collect(),
    };
    let label = match t.controller {
        Some(_) => format!("{}-{}", scenario.name, controllers[0].name),
        None => scenario.name.clone(),
    };
    super::warn_setup(&scenario, false);
    let dest = super::out_dir(opts, &label);
    crate::budget::check_streamed(
        &scenario,
        &controllers,
        !opts.no_files,
        super::limits(opts),
        &dest,
        &|c| t.command(opts, Some(c)),
        t.every,
    )?;
    let out = if opts.no_files {
        None
    } else {
        Some(OutputDir::create(&dest, opts.force)?)
    };
    term::note(&format!(
        "fuzzytrack: trial {} of {} ({}): {}",
        t.trial,
        nominal.name,
        nominal.origin,
        study.describe(&draws)
    ));
    let (runs, series) =
        super::compare::run_streaming(&scenario, &controllers, out.as_ref(), true, t.every)?;
    for r in &runs {
        term::note(&format!("  {:<10} {}", r.name, r.outcome));
    }
    let rows = results::rows(
        &study,
        &TrialResult {
            draws,
            runs: runs
                .iter()
                .map(|r| ControllerRun {
                    name: r.name.clone(),
                    outcome: r.outcome,
                    metrics: r.metrics.clone(),
                })
                .collect(),
        },
    );
    if let Some((dir, m)) = &source.folder {
        compare_rows(t.trial, &rows, dir, m);
    }
    if let Some(out) = &out {
        out.write("trial.csv", (study.layout().header() + &rows).as_bytes())?;
    }
    super::compare::finish(&scenario, false, &runs, series, out, opts.json, true)
}

/// Says whether the replayed `rows` of `trial` are the study folder's, byte for byte.
fn compare_rows(trial: usize, rows: &str, dir: &Path, m: &Manifest) {
    let held = match results::read_rows(dir, &m.layout()) {
        Ok(b) => b,
        Err(e) => {
            term::note(&format!(
                "{} cannot read the study's rows to compare: {e}",
                term::yellow("warning:")
            ));
            return;
        }
    };
    let Some(block) = held.trials.get(&trial) else {
        term::note(&format!(
            "fuzzytrack: trial {trial} is not in {} yet (not run, or in another shard's folder)",
            dir.display()
        ));
        return;
    };
    let differ: Vec<&str> = rows
        .lines()
        .filter(|line| !block.lines().any(|l| l == *line))
        .filter_map(|line| line.split(',').nth(1))
        .collect();
    if differ.is_empty() {
        term::note(&format!(
            "fuzzytrack: the replay matches trial {trial}'s rows in {}, byte for byte",
            dir.display()
        ));
    } else {
        term::note(&format!(
            "{} the replay of trial {trial} differs from its rows in {} for {} (another machine \
             or program version?)",
            term::yellow("warning:"),
            dir.display(),
            differ.join(", ")
        ));
    }
}
