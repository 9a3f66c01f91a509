//! One module per subcommand.

pub mod compare;
pub mod control;
pub mod excite;
pub mod fis;
pub mod identify;
pub mod merge;
pub mod rig;
pub mod robot;
pub mod rt_options;
pub mod run;
pub mod scenario;
pub mod sweep;
pub mod tune;

use std::path::PathBuf;

use anyhow::anyhow;
use fuzzytrack::scenario::Scenario;

use crate::{CliError, RunOptions};

/// Loads the scenario named on the command line: a file, or a built-in name; the paper's
/// experiment when none is given.
pub fn load_scenario(arg: Option<&str>) -> Result<Scenario, CliError> {
    fuzzytrack::scenario::load_named(arg.unwrap_or("paper"))
        .map_err(|e| CliError::BadInput(anyhow!(e)))
}

/// The scenario of `opts`, idealised if asked.
pub fn scenario_for(opts: &RunOptions) -> Result<Scenario, CliError> {
    let s = load_scenario(opts.scenario.as_deref())?;
    Ok(if opts.ideal { s.idealised() } else { s })
}

/// The output folder: `--out`, or `results/<name>` with `name` (taken from the scenario) made
/// safe as one folder name.
pub fn out_dir(opts: &RunOptions, default_name: &str) -> PathBuf {
    opts.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(default_folder(default_name)))
}

/// `name` as a folder name under `results/` (see [`crate::output::safe_name`]); says so when
/// it had to change it.
pub fn default_folder(name: &str) -> String {
    let safe = crate::output::safe_name(name, "scenario");
    if safe != name {
        crate::term::note(&format!(
            "fuzzytrack: the name {name:?} is not a plain folder name; writing to results/{safe} \
             (or choose with --out)"
        ));
    }
    safe
}

/// Prints on stderr what the scenario's set-up cannot do as it asks
/// ([`fuzzytrack::scenario::warnings`]): once, before anything runs, never on stdout. `lines`:
/// with the line of each key (false when the text is not the user's file, as for a study
/// trial built from it).
pub fn warn_setup(s: &Scenario, lines: bool) {
    for mut w in fuzzytrack::scenario::warnings::warnings(s) {
        if !lines {
            w.at = None;
        }
        crate::term::note(&format!(
            "{} {}: {w}",
            crate::term::yellow("warning:"),
            s.origin
        ));
    }
}

/// `text` as one word of a shell command line (see
/// [`fuzzytrack::study::results::shell_word`]).
pub fn word(text: &str) -> String {
    fuzzytrack::study::results::shell_word(text)
}

/// The command that runs one controller of the scenario of `opts` as `opts` asks (its
/// scenario, `--ideal`, `--max-memory`), for the hints of the memory check.
pub fn one_controller(opts: &RunOptions) -> impl Fn(&str) -> String + '_ {
    move |name: &str| {
        let mut cmd = format!("fuzzytrack run --controller {}", word(name));
        if let Some(s) = &opts.scenario {
            cmd.push(' ');
            cmd.push_str(&word(s));
        }
        cmd.push_str(&run_flags(opts));
        cmd
    }
}

/// ` --ideal --no-files --max-memory SIZE --max-disk SIZE`, as far as `opts` has them.
pub fn run_flags(opts: &RunOptions) -> String {
    let mut s = String::new();
    if opts.ideal {
        s.push_str(" --ideal");
    }
    if opts.no_files {
        s.push_str(" --no-files");
    }
    if let Some(m) = &opts.max_memory {
        s.push_str(" --max-memory ");
        s.push_str(&word(m));
    }
    if let Some(m) = &opts.max_disk {
        s.push_str(" --max-disk ");
        s.push_str(&word(m));
    }
    s
}

/// The memory and disk limits `opts` sets (`--max-memory`, `--max-disk`).
pub fn limits(opts: &RunOptions) -> (Option<&str>, Option<&str>) {
    (opts.max_memory.as_deref(), opts.max_disk.as_deref())
}
