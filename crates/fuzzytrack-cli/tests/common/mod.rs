//! What the command-line tests share: the binary under test with a clean environment, its
//! stderr, the built-in robustness study shortened for tests, and running a hint the tool
//! printed, as printed. (Each test file uses its part.)
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary under test, without colour and without the settings of the environment that
/// change what it does (thread count, memory and disk limits).
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"));
    c.env("NO_COLOR", "1")
        .env_remove("SLURM_CPUS_PER_TASK")
        .env_remove("FUZZYTRACK_MAX_MEMORY")
        .env_remove("FUZZYTRACK_MAX_DISK");
    c
}

/// The binary under test run with `args`.
pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

/// What a run printed on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The built-in robustness study (the paper's scenario and its [study]), shortened to
/// `duration` s runs measured from a fifth of that, with `trials` trials (none: no trial
/// count in the file), written to `dir/name`.
pub fn short_study(dir: &Path, name: &str, duration: f64, trials: Option<usize>) -> PathBuf {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/robustness.toml"
    ))
    .unwrap();
    let trials_line = "trials = 2000               # `--trials` overrides";
    assert!(text.contains(trials_line));
    let text = text
        .replace(
            "duration = 10.0             # [s] [paper] 0 -> 45 deg in 10 s",
            &format!("duration = {duration:?}"),
        )
        .replace(
            "window_start = 2.0",
            &format!("window_start = {:?}", duration / 5.0),
        )
        .replace(
            trials_line,
            &trials.map_or_else(String::new, |t| format!("trials = {t}")),
        );
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The command `message` gives after `after` (between backquotes, or to the end of the line),
/// run by `sh` in `cwd` with the binary under test first on the `PATH` as `fuzzytrack`: a
/// "run this" hint has to work as printed, quoting and relative paths included.
///
/// # Panics
/// When the message has no such command.
pub fn run_hint(message: &str, after: &str, cwd: &Path, env: &[(&str, &str)]) -> Output {
    let at = message
        .find(after)
        .unwrap_or_else(|| panic!("no {after:?} in {message}"))
        + after.len();
    let rest = &message[at..];
    let cmd = match rest.strip_prefix('`') {
        Some(quoted) => quoted.split('`').next().unwrap(),
        None => rest.lines().next().unwrap().trim_end(),
    };
    assert!(cmd.starts_with("fuzzytrack "), "not a command: {cmd}");
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .parent()
        .unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut c = Command::new("sh");
    c.args(["-c", cmd])
        .current_dir(cwd)
        .env("PATH", path)
        .env("NO_COLOR", "1")
        .env_remove("SLURM_CPUS_PER_TASK")
        .env_remove("FUZZYTRACK_MAX_MEMORY");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}
