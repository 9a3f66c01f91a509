//! `fuzzytrack scenario show | list | check | keys`.

use std::process::ExitCode;

use anyhow::anyhow;
use fuzzytrack::scenario::BUILTIN;

use crate::{CliError, term};

/// Prints a built-in scenario's TOML.
pub fn show(name: Option<String>) -> Result<ExitCode, CliError> {
    let name = name.as_deref().unwrap_or("paper");
    let Some((_, text)) = BUILTIN.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
        return Err(CliError::BadInput(anyhow!(
            "no built-in scenario called {name} (built-in: {})",
            names.join(", ")
        )));
    };
    term::print_stdout(text).map_err(|e| CliError::Failed(e.into()))?;
    Ok(ExitCode::SUCCESS)
}

/// Lists the built-in scenarios.
pub fn list() -> Result<ExitCode, CliError> {
    let mut s = String::new();
    for (name, text) in BUILTIN {
        let desc = fuzzytrack::scenario::Scenario::from_toml(text, name)
            .map(|s| s.description)
            .unwrap_or_default();
        s.push_str(&format!("{name:<12} {desc}\n"));
    }
    term::print_stdout(&s).map_err(|e| CliError::Failed(e.into()))?;
    Ok(ExitCode::SUCCESS)
}

/// Validates a scenario and summarises it; warns on stderr of what its set-up cannot do as it
/// asks and of what `compare` would take (the same warnings as the commands that run it).
pub fn check(arg: &str) -> Result<ExitCode, CliError> {
    let s = super::load_scenario(Some(arg))?;
    super::warn_setup(&s, true);
    let opts = crate::RunOptions {
        scenario: Some(arg.to_owned()),
        out: None,
        force: false,
        json: false,
        ideal: false,
        no_files: false,
        max_memory: None,
        max_disk: None,
    };
    let all: Vec<_> = s.controllers.iter().collect();
    let dest = super::out_dir(&opts, &s.name);
    if let Err(CliError::BadInput(e)) = crate::budget::check_streamed(
        &s,
        &all,
        true,
        (None, None),
        &dest,
        &super::one_controller(&opts),
        1,
    ) {
        term::note(&format!(
            "{} `fuzzytrack compare` would refuse it: {e:#}",
            term::yellow("warning:")
        ));
    }
    let names: Vec<&str> = s.controllers.iter().map(|c| c.name.as_str()).collect();
    let text = format!(
        "{}: valid\n  name: {}\n  joints: {}\n  duration: {} s at a {} ms period ({} samples)\n  controllers: {}\n  compare takes {}\n",
        s.origin,
        s.name,
        s.rig.dof(),
        s.sim.duration,
        s.sim.period * 1e3,
        s.sim.samples(),
        names.join(", "),
        crate::budget::describe_compare(&s, &dest)?
    );
    term::print_stdout(&text).map_err(|e| CliError::Failed(e.into()))?;
    Ok(ExitCode::SUCCESS)
}

/// Prints every key of a scenario file (or of one section), from the key table the files
/// are checked against (`fuzzytrack::scenario::keys`).
pub fn keys(section: Option<&str>) -> Result<ExitCode, CliError> {
    use fuzzytrack::scenario::keys::{Key, SECTIONS};
    let chosen: Vec<_> = SECTIONS
        .iter()
        .filter(|s| s.id != "root")
        .filter(|s| section.is_none_or(|w| s.path == w || s.id == w))
        .collect();
    if chosen.is_empty() {
        let known: Vec<&str> = SECTIONS
            .iter()
            .filter(|s| s.id != "root")
            .map(|s| s.path)
            .collect();
        return Err(CliError::BadInput(anyhow!(
            "no section {:?} (there are: {})",
            section.unwrap_or(""),
            known.join(", ")
        )));
    }
    let line = |k: &Key| {
        let unit = if k.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", k.unit)
        };
        let default = k
            .default
            .map_or_else(|| "required".to_owned(), |d| format!("default: {d}"));
        format!(
            "  {:<22} {}{unit}; {default}\n  {:<22} {}\n",
            k.name,
            k.ty.describe(),
            "",
            k.doc
        )
    };
    let mut s = String::new();
    for sec in chosen {
        s.push_str(&format!("[{}]  {}\n", sec.path, sec.doc));
        for k in sec.keys {
            s.push_str(&line(k));
        }
        if let Some((tag, kinds)) = sec.tag {
            for (kind, keys) in kinds {
                s.push_str(&format!("  {tag} = \"{kind}\"\n"));
                for k in *keys {
                    s.push_str(
                        &line(k)
                            .replace("\n  ", "\n      ")
                            .replacen("  ", "      ", 1),
                    );
                }
            }
        }
        s.push('\n');
    }
    term::print_stdout(&s).map_err(|e| CliError::Failed(e.into()))?;
    Ok(ExitCode::SUCCESS)
}
