//! `fuzzytrack`: reproduce the paper's experiment, compare controllers, inspect scenarios.
//!
//! Exit codes: 0 success, 1 a run failed (diverged, tripped) or output could not be written, 2 bad
//! input (command line, scenario file, existing output folder), 3 a rig could not be had
//! (`control`), 128 + the signal for a `control` run stopped by SIGINT or SIGTERM.

mod budget;
mod commands;
mod figure;
mod float_text;
mod identify_report;
mod output;
mod plot;
mod plot_fis;
mod plot_identify;
mod plot_study;
mod plot_tune;
mod report;
mod term;
mod timeseries;
mod trace;
mod tune_report;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

/// An error with its exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit code 2.
    BadInput(anyhow::Error),
    /// A failed run or I/O: exit code 1.
    Failed(anyhow::Error),
    /// The rig or the real-time set-up could not be had (`control`; nothing ran): exit code 3.
    Unavailable(anyhow::Error),
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        Self::Failed(e)
    }
}

#[derive(Parser)]
#[command(
    name = "fuzzytrack",
    version,
    about = "Robust trajectory-tracking control of robot manipulators",
    long_about = "Robust trajectory-tracking control of robot manipulators: a digital twin of \
                  the paper's two-link test rig, PD, fuzzy (FLC), computed-torque (CTC) and \
                  sliding-mode (SMC) control, the paper's measures and figures.\n\n\
                  Start with `fuzzytrack compare`: it runs the paper's experiment on the \
                  built-in default scenario."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every controller of a scenario and compare them (table, JSON, CSV, figures).
    Compare(CompareArgs),
    /// Run one controller of a scenario (or every controller of one study trial, --trial).
    Run(RunArgs),
    /// Run a robustness study (the scenario's [study]): every controller on every trial.
    Sweep(commands::sweep::SweepArgs),
    /// Run one controller in real time against a rig: the twin paced by the wall clock, or a
    /// plant over UDP (exit code 3: the rig or the real-time set-up could not be had).
    Control(commands::control::ControlArgs),
    /// Serve the scenario's digital twin as a device over UDP (docs/protocol.md), for
    /// `control --rig udp://HOST:PORT`.
    #[command(subcommand)]
    Rig(commands::rig::RigCommand),
    /// Tune the controllers' gains with an equal budget (nominal or over a study's trials),
    /// then compare them and validate them on fresh trials.
    Tune(commands::tune::TuneArgs),
    /// An exciting trajectory for identification (a Fourier series per joint, optimised for
    /// the regressor's condition number within the rig's limits), as a runnable scenario.
    Excite(Box<commands::excite::ExciteArgs>),
    /// Identify the twin's parameters from logged runs (output error, base inertial
    /// parameters), validate on held-out logs, write the identified scenario.
    Identify(Box<commands::identify::IdentifyArgs>),
    /// Combine the shard folders of a study (`sweep --shard K/N`) into one.
    Merge(commands::merge::MergeArgs),
    /// Show, list or check scenarios.
    #[command(subcommand)]
    Scenario(ScenarioCommand),
    /// Look at a fuzzy rule base (.fis or .toml): show, evaluate, plot.
    #[command(subcommand)]
    Fis(commands::fis::FisCommand),
    /// List the built-in robots.
    Robots,
    /// Dynamics of a robot at one state: M, C, g, bias, and tau (from --qdd) or qdd (from --tau).
    Dynamics(commands::robot::DynamicsArgs),
}

/// Options shared by the commands that run a scenario.
#[derive(Args, Clone)]
pub struct RunOptions {
    /// Scenario file, or the name of a built-in scenario [default: paper].
    pub scenario: Option<String>,
    /// Output folder [default: results/<scenario name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace the output folder if it exists.
    #[arg(long)]
    pub force: bool,
    /// Print the results as JSON on stdout (messages stay on stderr).
    #[arg(long)]
    pub json: bool,
    /// Run on the idealised rig: every imperfection off (quantisation, noise, offsets,
    /// friction, backlash, dead zone, delay; exact sensors), actuators and limits kept.
    #[arg(long)]
    pub ideal: bool,
    /// Write no files; only print.
    #[arg(long, conflicts_with_all = ["out", "force"])]
    pub no_files: bool,
    /// Refuse a run whose estimated memory exceeds SIZE (e.g. 8G; K, M, G, T are powers of
    /// 1024) [default: $FUZZYTRACK_MAX_MEMORY, else half of the machine's memory]. A run
    /// keeps no samples in memory (its time series streams to disk), except under `control`.
    #[arg(long, value_name = "SIZE")]
    pub max_memory: Option<String>,
    /// Refuse a run whose time series (streamed to disk as it goes) would exceed SIZE (e.g.
    /// 20G) [default: $FUZZYTRACK_MAX_DISK, else 95 % of the free space where it is written].
    #[arg(long, value_name = "SIZE")]
    pub max_disk: Option<String>,
}

#[derive(Args)]
struct CompareArgs {
    #[command(flatten)]
    run: RunOptions,
    /// Skip the SVG figures.
    #[arg(long)]
    no_figures: bool,
    /// Print each number to the digits the model supports: rerun under 1e-6 changes of the
    /// rig's assumed constants and of the initial angle and under other noise seeds (about
    /// ten times the runs) and drop every digit they move by more than one unit.
    #[arg(long)]
    digits: bool,
    #[command(flatten)]
    log: timeseries::LogEvery,
}

#[derive(Args)]
struct RunArgs {
    /// Name of the controller in the scenario (case-insensitive), e.g. FLC [default with
    /// --trial: every controller].
    #[arg(long, short, required_unless_present = "trial")]
    controller: Option<String>,
    /// Replay trial K of the scenario's [study] exactly (same draws as `fuzzytrack sweep`).
    #[arg(long, value_name = "K")]
    trial: Option<usize>,
    /// With --trial: the study's trial count, if `sweep --trials` changed it (it moves the
    /// draws of a Latin hypercube).
    #[arg(long, value_name = "N", requires = "trial")]
    trials: Option<usize>,
    /// With --trial: the study's seed, if `sweep --seed` changed it.
    #[arg(long, value_name = "S", requires = "trial")]
    seed: Option<u64>,
    /// With --trial: the study folder `sweep` wrote; its trials, sampling, seed and scenario
    /// (checked by its SHA-256) are replayed. SCENARIO is then optional.
    #[arg(long, value_name = "DIR", requires = "trial", conflicts_with_all = ["trials", "seed"])]
    study: Option<PathBuf>,
    #[command(flatten)]
    run: RunOptions,
    #[command(flatten)]
    log: timeseries::LogEvery,
}

#[derive(Subcommand)]
enum ScenarioCommand {
    /// Print a built-in scenario's TOML (copy it to write your own).
    Show {
        /// Built-in name [default: paper].
        name: Option<String>,
    },
    /// List the built-in scenarios.
    List,
    /// Check a scenario file and summarise it.
    Check {
        /// Scenario file or built-in name.
        scenario: String,
    },
    /// Every key of a scenario file, with its type, unit and default.
    Keys {
        /// Only this section, e.g. sim, rig.all.motor, controller [default: every section].
        section: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Compare(a) => commands::compare::run(&a.run, !a.no_figures, a.digits, a.log.every),
        Command::Run(a) => match a.trial {
            Some(trial) => commands::run::run_trial(
                &commands::run::TrialArgs {
                    trial,
                    controller: a.controller.as_deref(),
                    trials: a.trials,
                    seed: a.seed,
                    study: a.study.as_deref(),
                    every: a.log.every,
                },
                &a.run,
            ),
            None => commands::run::run(
                a.controller.as_deref().unwrap_or_default(),
                &a.run,
                a.log.every,
            ),
        },
        Command::Sweep(a) => commands::sweep::run(&a),
        Command::Control(a) => commands::control::run(&a),
        Command::Excite(a) => commands::excite::run(&a),
        Command::Identify(a) => commands::identify::run(&a),
        Command::Rig(c) => commands::rig::run(&c),
        Command::Merge(a) => commands::merge::run(&a),
        Command::Tune(a) => commands::tune::run(&a),
        Command::Scenario(ScenarioCommand::Show { name }) => commands::scenario::show(name),
        Command::Scenario(ScenarioCommand::List) => commands::scenario::list(),
        Command::Scenario(ScenarioCommand::Check { scenario }) => {
            commands::scenario::check(&scenario)
        }
        Command::Scenario(ScenarioCommand::Keys { section }) => {
            commands::scenario::keys(section.as_deref())
        }
        Command::Fis(c) => commands::fis::run(c),
        Command::Robots => commands::robot::robots(),
        Command::Dynamics(a) => commands::robot::dynamics(&a),
    };
    match result {
        Ok(code) => code,
        Err(CliError::BadInput(e)) => {
            term::note(&format!("{} {e:#}", term::red("error:")));
            ExitCode::from(2)
        }
        Err(CliError::Failed(e)) => {
            term::note(&format!("{} {e:#}", term::red("error:")));
            ExitCode::from(1)
        }
        Err(CliError::Unavailable(e)) => {
            term::note(&format!("{} {e:#}", term::red("error:")));
            ExitCode::from(3)
        }
    }
}
