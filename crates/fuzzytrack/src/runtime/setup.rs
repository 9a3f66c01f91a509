//! Real-time set-up of the control thread: memory locked (`mlockall`), `SCHED_FIFO` at a
//! priority, pinned to one CPU. Each can be refused by the system (no `CAP_SYS_NICE`, an
//! `RLIMIT_MEMLOCK` too small, a CPU not in the process's set); the [`RtPolicy`] says whether
//! that stops the run, is reported, or is ignored.

/// What to do when a real-time setting cannot be applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RtPolicy {
    /// Refuse to run.
    Enforce,
    /// Run, and say what could not be set and why (the default).
    #[default]
    Warn,
    /// Run without trying.
    Ignore,
}

impl std::str::FromStr for RtPolicy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "enforce" => Ok(Self::Enforce),
            "warn" => Ok(Self::Warn),
            "ignore" => Ok(Self::Ignore),
            other => Err(format!(
                "unknown real-time policy {other:?}: enforce, warn or ignore"
            )),
        }
    }
}

/// The settings asked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RtConfig {
    /// What to do when a setting is refused.
    pub policy: RtPolicy,
    /// `SCHED_FIFO` priority (1-99); `None` keeps the normal scheduler.
    pub priority: Option<i32>,
    /// CPU to pin the control thread to; `None` leaves it free.
    pub cpu: Option<usize>,
    /// Lock all current and future memory.
    pub lock_memory: bool,
}

impl Default for RtConfig {
    /// `SCHED_FIFO` 80 (cyclictest's customary priority), memory locked, on the last CPU the
    /// process may use.
    fn default() -> Self {
        Self {
            policy: RtPolicy::Warn,
            priority: Some(80),
            cpu: last_allowed_cpu(),
            lock_memory: true,
        }
    }
}

/// One setting and how it went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RtItem {
    /// `mlockall`, `SCHED_FIFO`, `affinity`.
    pub what: &'static str,
    /// What was asked (`priority 80`, `CPU 1`, ...).
    pub asked: String,
    /// `Ok(())`, or why not (the system's error).
    pub result: Result<(), String>,
}

/// What [`apply`] did.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RtReport {
    /// Every setting tried, in order.
    pub items: Vec<RtItem>,
}

impl RtReport {
    /// The settings that could not be applied.
    pub fn refused(&self) -> impl Iterator<Item = &RtItem> {
        self.items.iter().filter(|i| i.result.is_err())
    }
}

fn errno_text() -> String {
    let e = std::io::Error::last_os_error();
    let hint = match e.raw_os_error() {
        Some(libc::EPERM) => {
            " (needs root or CAP_SYS_NICE; for memory locking CAP_IPC_LOCK or `ulimit -l unlimited`)"
        }
        Some(libc::ENOMEM) => " (RLIMIT_MEMLOCK too small: `ulimit -l unlimited`)",
        Some(libc::EINVAL) => " (not available on this system or CPU set)",
        _ => "",
    };
    format!("{e}{hint}")
}

/// Applies `config` to the calling thread (and, for `mlockall`, the process).
///
/// # Errors
/// With [`RtPolicy::Enforce`], the report of a setting that was refused.
pub fn apply(config: &RtConfig) -> Result<RtReport, RtReport> {
    let mut report = RtReport::default();
    if config.policy == RtPolicy::Ignore {
        return Ok(report);
    }
    if config.lock_memory {
        // SAFETY: plain system call on flags.
        let r = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        report.items.push(RtItem {
            what: "mlockall",
            asked: "current and future memory".into(),
            result: if r == 0 { Ok(()) } else { Err(errno_text()) },
        });
    }
    if let Some(cpu) = config.cpu {
        let result = if cpu >= libc::CPU_SETSIZE as usize {
            Err(format!("CPU {cpu} is beyond the system's CPU set"))
        } else {
            // SAFETY: a zeroed cpu_set_t is valid; the macros write within it; pid 0 is the
            // calling thread.
            unsafe {
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                libc::CPU_SET(cpu, &mut set);
                if libc::sched_setaffinity(
                    0,
                    std::mem::size_of::<libc::cpu_set_t>(),
                    &raw const set,
                ) == 0
                {
                    Ok(())
                } else {
                    Err(errno_text())
                }
            }
        };
        report.items.push(RtItem {
            what: "affinity",
            asked: format!("CPU {cpu}"),
            result,
        });
    }
    if let Some(priority) = config.priority {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: `param` is valid; pid 0 is the calling thread.
        let r = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &raw const param) };
        report.items.push(RtItem {
            what: "SCHED_FIFO",
            asked: format!("priority {priority}"),
            result: if r == 0 { Ok(()) } else { Err(errno_text()) },
        });
    }
    if config.policy == RtPolicy::Enforce && report.refused().next().is_some() {
        return Err(report);
    }
    Ok(report)
}

/// Undoes the scheduling of [`apply`] on the calling thread (back to `SCHED_OTHER`), so that
/// the work after the run (writing files) does not run at real-time priority.
pub fn restore_normal_scheduling() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: `param` is valid; pid 0 is the calling thread.
    unsafe {
        libc::sched_setscheduler(0, libc::SCHED_OTHER, &raw const param);
        libc::munlockall();
    }
}

/// The CPUs the process may run on, lowest first (empty when the system does not say).
#[must_use]
pub fn allowed_cpus() -> Vec<usize> {
    // SAFETY: a zeroed cpu_set_t is valid and large enough for the call.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &raw mut set) != 0 {
            return Vec::new();
        }
        (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect()
    }
}

/// The highest-numbered CPU the process may run on.
#[must_use]
pub fn last_allowed_cpu() -> Option<usize> {
    allowed_cpus().last().copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CPU beyond any system's set is refused whatever the privileges: the policy decides.
    #[test]
    fn a_refused_setting_is_reported_or_refuses_the_run_by_policy() {
        let ask = |policy| RtConfig {
            policy,
            priority: None,
            cpu: Some(5000),
            lock_memory: false,
        };
        let warned = apply(&ask(RtPolicy::Warn)).unwrap();
        let refused: Vec<_> = warned.refused().collect();
        assert_eq!(refused.len(), 1);
        assert_eq!(
            (refused[0].what, refused[0].asked.as_str()),
            ("affinity", "CPU 5000")
        );
        assert!(refused[0].result.as_ref().unwrap_err().contains("beyond"));
        let enforced = apply(&ask(RtPolicy::Enforce)).unwrap_err();
        assert_eq!(enforced.refused().count(), 1);
        assert!(apply(&ask(RtPolicy::Ignore)).unwrap().items.is_empty());
        assert!(allowed_cpus().contains(&last_allowed_cpu().unwrap()));
    }
}
