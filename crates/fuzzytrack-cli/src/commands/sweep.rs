//! `fuzzytrack sweep SCENARIO`: run a robustness study (the scenario's `[study]`), every
//! controller on every trial, in parallel, streaming rows to a journal; `--resume` continues
//! a killed study, `--shard K/N` runs a deterministic slice for a batch scheduler.
//!
//! The folder (see `fuzzytrack::study::results`): `manifest.toml` and `scenario.toml` first,
//! `journal.csv` while running, `results.csv` when the shard is complete; for a whole study
//! (no shard, or after `fuzzytrack merge`) also `summary.md`, `summary.json` and `figures/`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, anyhow};
use clap::Args;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::results::{self, Blocks, Journal, Manifest};
use fuzzytrack::study::{Shard, Study, StudyOptions, run as study_run, summary};

use crate::output::marker;
use crate::{CliError, plot_study, term};

/// Options of `fuzzytrack sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// Scenario file with a [study] section (e.g. scenarios/robustness.toml), or a built-in name.
    pub scenario: String,
    /// Trials (random and lhs studies) [default: the study's `trials`; on --resume, the
    /// study's own].
    #[arg(long, value_name = "N")]
    pub trials: Option<usize>,
    /// Master seed [default: the study's `seed`; on --resume, the study's own].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Threads [default: SLURM_CPUS_PER_TASK when set, else every core].
    #[arg(long, short, value_name = "J")]
    pub jobs: Option<usize>,
    /// Study folder [default: results/<scenario name>-study].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the study in --out (refused if its scenario, program version or seed
    /// changed); starts it if the folder does not exist.
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Delete an existing study folder and start again.
    #[arg(long)]
    pub force: bool,
    /// Run only shard K of N (trials k with k mod N = K - 1); merge the shards with
    /// `fuzzytrack merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Print summary.json on stdout instead of summary.md.
    #[arg(long)]
    pub json: bool,
    /// Skip the SVG figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Refuse a study whose estimated memory exceeds SIZE (e.g. 8G) [default:
    /// $FUZZYTRACK_MAX_MEMORY, else half of the machine's memory].
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<String>,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(anyhow!("{e}"))
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(anyhow!("{e}"))
}

/// Loads a scenario and the folder its relative paths are relative to.
pub fn load(arg: &str) -> Result<(Scenario, Option<PathBuf>), CliError> {
    let s = super::load_scenario(Some(arg))?;
    let path = Path::new(arg);
    let base = if path.exists() {
        path.parent().map(Path::to_path_buf)
    } else {
        None
    };
    Ok((s, base))
}

/// Runs the sweep.
pub fn run(a: &SweepArgs) -> Result<ExitCode, CliError> {
    let (scenario, base) = load(&a.scenario)?;
    // Once, on the nominal scenario; not per trial.
    super::warn_setup(&scenario, true);
    let dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from("results").join(super::default_folder(&format!("{}-study", scenario.name)))
    });
    let shard_arg = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(|e| bad(format!("--shard {e}")))?;

    // On --resume, unspecified options take the study's own values.
    let previous = if a.resume && dir.join(results::MANIFEST).exists() {
        Some(Manifest::read(&dir).map_err(bad)?)
    } else {
        None
    };
    let mut options = StudyOptions {
        trials: a.trials,
        seed: a.seed,
    };
    let mut shard = shard_arg.unwrap_or(Shard::ALL);
    if let Some(p) = &previous {
        if options.seed.is_none() {
            options.seed = p.seed.parse().ok();
        }
        if options.trials.is_none() && p.sampling != "grid" {
            options.trials = Some(p.trials);
        }
        if shard_arg.is_none() {
            shard = Shard {
                index: p.shard.index,
                count: p.shard.count,
            };
        }
    }
    let study = Study::new(&scenario, base.as_deref(), options).map_err(bad)?;
    if shard.count > study.trials {
        return Err(bad(format!(
            "--shard {shard}: the study has only {} trials",
            study.trials
        )));
    }
    let manifest = Manifest::new(&study, shard);

    // The folder.
    let mut dir_real = dir.clone();
    let mut replace = None;
    if let Some(p) = &previous {
        let mut d = p.differences(&manifest);
        if p.shard.index != manifest.shard.index {
            d.push(format!(
                "shard: {}/{} here, {shard} asked",
                p.shard.index, p.shard.count
            ));
        }
        if !d.is_empty() {
            return Err(bad(format!(
                "{}: cannot resume: this folder holds another study ({}); start a new one with another --out, or --force",
                dir.display(),
                d.join("; ")
            )));
        }
    } else if std::fs::symlink_metadata(&dir).is_ok() {
        // Only a folder fuzzytrack wrote (or an empty one) is deleted or continued; through a
        // link, the folder it points to (the link is kept).
        match marker::inspect(&dir) {
            marker::Existing::Foreign(what) if a.force || a.resume => {
                return Err(bad(format!(
                    "{} is {what}: not {}, even with {} (fuzzytrack touches only the folders \
                     it wrote, which carry a {} file); choose another --out, or move it away \
                     yourself",
                    dir.display(),
                    if a.force { "deleted" } else { "written into" },
                    if a.force { "--force" } else { "--resume" },
                    marker::MARKER
                )));
            }
            marker::Existing::Ours { real } | marker::Existing::Empty { real } if a.force => {
                replace = Some(real.clone());
                dir_real = real;
            }
            _ if a.force || a.resume => {}
            _ => {
                return Err(bad(format!(
                    "study folder {} already exists; continue it with --resume, replace it with --force, or choose another --out",
                    dir.display()
                )));
            }
        }
    }
    study.check_supports().map_err(bad)?;
    let layout = study.layout();
    let shard_trials = study.shard_trials(shard);
    let threads = study_run::default_threads(a.jobs);
    crate::budget::check_sweep(a.max_memory.as_deref())?;
    // Every trial of the shard is built once before anything is written or run.
    study_run::validate(&study, &shard_trials, threads).map_err(bad)?;
    if previous.is_none() {
        if let Some(old) = &replace {
            std::fs::remove_dir_all(old)
                .with_context(|| format!("cannot delete {}", dir.display()))?;
        }
        std::fs::create_dir_all(&dir_real)
            .with_context(|| format!("cannot create {}", dir.display()))?;
    }
    // The marker first (also into a study folder of an earlier version being resumed).
    if !marker::is_marked(&dir_real) {
        results::write_atomic(
            &dir_real.join(marker::MARKER),
            marker::marker_text().as_bytes(),
        )
        .with_context(|| format!("cannot write into {}", dir.display()))?;
    }
    if previous.is_none() {
        results::write_atomic(&dir.join(results::SCENARIO), study.source.as_bytes())
            .with_context(|| format!("cannot write into {}", dir.display()))?;
        results::write_atomic(&dir.join(results::MANIFEST), manifest.to_text().as_bytes())
            .with_context(|| format!("cannot write into {}", dir.display()))?;
    }

    let blocks = if dir.join(results::RESULTS).exists() {
        term::note(&format!(
            "fuzzytrack: {} is complete ({} trials); rewriting its summary",
            dir.display(),
            shard_trials.len()
        ));
        results::read_results(&dir, &layout).map_err(failed)?
    } else {
        let (journal, done) = Journal::open(&dir, &layout).map_err(failed)?;
        let todo: Vec<usize> = shard_trials
            .iter()
            .copied()
            .filter(|t| !done.trials.contains_key(t))
            .collect();
        term::note(&format!(
            "fuzzytrack: study {} ({}): {} trials{}, {} controllers, {} sampling, seed {}; {} threads",
            scenario.name,
            scenario.origin,
            study.trials,
            if shard.count > 1 {
                format!(", shard {shard} = {} trials", shard_trials.len())
            } else {
                String::new()
            },
            layout.controllers.len(),
            study.spec.sampling.as_str(),
            study.seed,
            threads
        ));
        if !done.trials.is_empty() || done.dropped > 0 {
            term::note(&format!(
                "fuzzytrack: resuming: {} trials already done{}",
                done.trials.len(),
                if done.dropped > 0 {
                    format!(
                        ", {} torn rows dropped (their trials run again)",
                        done.dropped
                    )
                } else {
                    String::new()
                }
            ));
        }
        if !study.frozen.is_empty() {
            let names: Vec<&str> = study
                .frozen
                .iter()
                .map(|&i| layout.controllers[i].as_str())
                .collect();
            term::note(&format!(
                "fuzzytrack: {} keep the nominal robot as their model (uncertainty applies to the truth)",
                names.join(", ")
            ));
        }
        run_trials(
            &study,
            &todo,
            threads,
            journal,
            shard_trials.len(),
            done.trials.len(),
        )?;
        results::finish(&dir, &layout, &shard_trials).map_err(failed)?
    };

    if shard.count > 1 {
        term::note(&format!(
            "fuzzytrack: shard {shard} complete in {}; {}",
            dir.display(),
            merge_hint(&dir, &manifest, &scenario.name)
        ));
        return Ok(ExitCode::SUCCESS);
    }
    let text = report(&study, &blocks, !a.no_figures, &|rel, bytes| {
        let p = dir.join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)?;
        }
        results::write_atomic(&p, bytes).map_err(anyhow::Error::from)
    })?;
    term::note(&format!("fuzzytrack: study written to {}", dir.display()));
    print(&text, a.json)?;
    Ok(ExitCode::SUCCESS)
}

/// What to do with a complete shard: when every shard of the study is complete in the
/// folders beside it, the `merge` command that combines them, as it can be run; else which
/// shards are still to come.
fn merge_hint(dir: &Path, manifest: &Manifest, name: &str) -> String {
    let shards = results::sibling_shards(dir, manifest);
    let missing: Vec<usize> = (1..=shards.len())
        .filter(|&k| shards[k - 1].is_none())
        .collect();
    if missing.is_empty() {
        let parent = dir.parent().unwrap_or(Path::new(""));
        let out = parent.join(super::default_folder(&format!("{name}-study")));
        let dirs: Vec<String> = shards
            .iter()
            .flatten()
            .map(|p| results::shell_path(p))
            .collect();
        format!(
            "all {} shards are complete beside it: combine them with `fuzzytrack merge {} --out {}`",
            shards.len(),
            dirs.join(" "),
            results::shell_path(&out)
        )
    } else {
        format!(
            "shard{} {} of {} {} not complete beside it yet; once every shard is, combine them \
             with `fuzzytrack merge DIR... --out DIR` (the {} shard folders)",
            if missing.len() == 1 { "" } else { "s" },
            results::list(&missing),
            shards.len(),
            if missing.len() == 1 { "is" } else { "are" },
            shards.len()
        )
    }
}

/// Prints summary.md or summary.json.
pub fn print(text: &(String, String), json: bool) -> Result<(), CliError> {
    term::print_stdout(if json { &text.1 } else { &text.0 }).context("cannot write to stdout")?;
    Ok(())
}

/// Writes summary.md, summary.json and the figures through `write`; returns (markdown, json).
pub fn report(
    study: &Study,
    blocks: &Blocks,
    figures: bool,
    write: &dyn Fn(&str, &[u8]) -> anyhow::Result<()>,
) -> Result<(String, String), CliError> {
    let s = summary::summarise(study, blocks);
    let md = s.to_markdown();
    let json = serde_json::to_string_pretty(&s).context("cannot encode the summary")? + "\n";
    write("summary.md", md.as_bytes())?;
    write("summary.json", json.as_bytes())?;
    if figures {
        let layout = study.layout();
        let recs = summary::records(blocks, &layout);
        write(
            "figures/box-rms.svg",
            plot_study::boxes(
                &recs,
                &layout,
                |r, j| r.rms[j],
                &format!(
                    "RMS tracking error over {} trials ({})",
                    study.trials, study.scenario.name
                ),
            )?
            .as_bytes(),
        )?;
        write(
            "figures/box-emax.svg",
            plot_study::boxes(
                &recs,
                &layout,
                |r, j| r.max_abs[j],
                &format!(
                    "Maximum tracking error over {} trials ({})",
                    study.trials, study.scenario.name
                ),
            )?
            .as_bytes(),
        )?;
        for sens in &s.sensitivity {
            let name = crate::output::safe_name(&sens.param, "param");
            write(
                &format!("figures/sensitivity-{name}.svg"),
                plot_study::sensitivity(sens, layout.dof)?.as_bytes(),
            )?;
        }
    }
    Ok((md, json))
}

/// Progress on stderr: a bar on a terminal, a plain line every 10 s otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    last: Instant,
    total: usize,
    done: usize,
    before: usize,
}

impl Progress {
    fn new(total: usize, before: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} trials  {per_sec}  elapsed {elapsed}  ETA {eta}",
                )
                .expect("a valid template"),
            );
            b.set_position(before as u64);
            b.reset_eta();
            b
        });
        let now = Instant::now();
        Self {
            bar,
            start: now,
            last: now,
            total,
            done: before,
            before,
        }
    }

    fn tick(&mut self) {
        self.done += 1;
        if let Some(b) = &self.bar {
            b.inc(1);
        } else if self.last.elapsed().as_secs_f64() >= 10.0 || self.done == self.total {
            self.last = Instant::now();
            self.line();
        }
    }

    fn line(&self) {
        let elapsed = self.start.elapsed().as_secs_f64();
        let ran = self.done - self.before;
        let rate = if elapsed > 0.0 {
            ran as f64 / elapsed
        } else {
            0.0
        };
        let eta = if rate > 0.0 {
            (self.total - self.done) as f64 / rate
        } else {
            f64::NAN
        };
        term::note(&format!(
            "fuzzytrack: {}/{} trials ({:.1} %), {rate:.2} trials/s, elapsed {elapsed:.0} s, ETA {eta:.0} s",
            self.done,
            self.total,
            100.0 * self.done as f64 / self.total.max(1) as f64
        ));
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
        let elapsed = self.start.elapsed().as_secs_f64();
        let ran = self.done - self.before;
        term::note(&format!(
            "fuzzytrack: {ran} trials run in {elapsed:.1} s ({:.2} trials/s)",
            if elapsed > 0.0 {
                ran as f64 / elapsed
            } else {
                0.0
            }
        ));
    }
}

fn run_trials(
    study: &Study,
    todo: &[usize],
    threads: usize,
    mut journal: Journal,
    total: usize,
    before: usize,
) -> Result<(), CliError> {
    let mut progress = Progress::new(total, before);
    let r = study_run::execute(study, todo, threads, |t| {
        journal.append(&results::rows(study, &t))?;
        progress.tick();
        Ok::<(), std::io::Error>(())
    });
    journal.sync().ok();
    progress.finish();
    match r {
        Ok(()) => Ok(()),
        Err(study_run::ExecuteError::Study(e)) => Err(bad(e)),
        Err(e) => Err(failed(format!("cannot write the journal: {e}"))),
    }
}
