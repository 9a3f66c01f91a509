//! What the command-line tests share: running a hint the tool printed, as printed.

use std::path::Path;
use std::process::{Command, Output};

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
