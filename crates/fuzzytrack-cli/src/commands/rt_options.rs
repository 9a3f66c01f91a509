//! The real-time set-up options that `fuzzytrack control` and `fuzzytrack rig serve` share
//! (`--rt enforce|warn|ignore`, `--priority`, `--cpu`), applied with
//! [`fuzzytrack::runtime::setup::apply`], and how the outcome is told.

use anyhow::anyhow;
use clap::Args;
use fuzzytrack::runtime::{self, RtConfig, RtPolicy, RtReport};

use crate::{CliError, term};

/// `--rt`, `--priority`, `--cpu`.
#[derive(Args, Debug, Clone)]
pub struct RtArgs {
    /// What to do when memory locking, SCHED_FIFO or the CPU affinity is refused: refuse to
    /// run (exit code 3), run and say what could not be set and why, or not try [default:
    /// warn; for `rig serve --lockstep`, whose periods do not depend on time, ignore].
    #[arg(long, value_name = "enforce|warn|ignore")]
    pub rt: Option<String>,
    /// SCHED_FIFO priority (1-99), or `none`.
    #[arg(long, default_value = "80", value_name = "N|none")]
    pub priority: String,
    /// CPU to pin to, or `none` [default: `control` the last CPU, `rig serve` the first, so
    /// that the two ends of a loopback link do not share one].
    #[arg(long, value_name = "N|none")]
    pub cpu: Option<String>,
}

fn bad(message: String) -> CliError {
    CliError::BadInput(anyhow!(message))
}

impl RtArgs {
    /// The settings asked for, with the command's defaults for what was not given.
    ///
    /// # Errors
    /// [`CliError::BadInput`] naming the option.
    pub fn config(
        &self,
        default_policy: RtPolicy,
        default_cpu: Option<usize>,
    ) -> Result<RtConfig, CliError> {
        let policy = match self.rt.as_deref() {
            None => default_policy,
            Some(p) => p.parse().map_err(|e: String| bad(format!("--rt: {e}")))?,
        };
        let priority = match self.priority.as_str() {
            "none" => None,
            p => Some(
                p.parse::<i32>()
                    .ok()
                    .filter(|p| (1..=99).contains(p))
                    .ok_or_else(|| {
                        bad(format!("--priority {p}: a number from 1 to 99, or none"))
                    })?,
            ),
        };
        let cpu = match self.cpu.as_deref() {
            None => default_cpu,
            Some("none") => None,
            Some(c) => Some(
                c.parse::<usize>()
                    .map_err(|_| bad(format!("--cpu {c}: a CPU number, or none")))?,
            ),
        };
        Ok(RtConfig {
            policy,
            priority,
            cpu,
            lock_memory: true,
        })
    }
}

/// The lowest-numbered CPU the process may run on.
#[must_use]
pub fn first_allowed_cpu() -> Option<usize> {
    runtime::setup::allowed_cpus().first().copied()
}

/// Says on stderr what could not be set and why (nothing when all was granted or nothing was
/// tried).
pub fn warn_refused(report: &RtReport) {
    for item in report.refused() {
        term::note(&format!(
            "{} could not set {} ({}): {}",
            term::red("fuzzytrack: warning:"),
            item.what,
            item.asked,
            item.result.clone().unwrap_err()
        ));
    }
}

/// What was granted, for a start-up line: `memory locked, SCHED_FIFO priority 80, CPU 0`, or
/// `no real-time set-up`.
#[must_use]
pub fn granted(report: &RtReport) -> String {
    let got: Vec<String> = report
        .items
        .iter()
        .filter(|i| i.result.is_ok())
        .map(|i| match i.what {
            "mlockall" => "memory locked".to_owned(),
            "SCHED_FIFO" => format!("SCHED_FIFO {}", i.asked),
            _ => i.asked.clone(),
        })
        .collect();
    if got.is_empty() {
        "no real-time set-up".into()
    } else {
        got.join(", ")
    }
}

/// The error of `--rt enforce` when something was refused (exit code 3).
#[must_use]
pub fn enforce_error(refused: &RtReport) -> CliError {
    CliError::Unavailable(anyhow!(
        "--rt enforce: {}",
        refused
            .refused()
            .map(|i| format!(
                "{} ({}): {}",
                i.what,
                i.asked,
                i.result.clone().unwrap_err()
            ))
            .collect::<Vec<_>>()
            .join("; ")
    ))
}
