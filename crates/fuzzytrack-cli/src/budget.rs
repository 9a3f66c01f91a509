//! The memory and disk a run will take, estimated before anything is allocated or written,
//! against a limit.
//!
//! **Disk** (`compare`, `run`, `run --trial`, [`check_streamed`]): a run keeps no samples in
//! memory. Its measures are computed as it goes (`fuzzytrack::metrics::OnlineMetrics`), its
//! time series streams into `timeseries-NAME.csv` as it goes (`crate::timeseries`) and its
//! figures keep a bounded envelope (`crate::trace`), so its memory does not depend on its
//! length and what a long run needs is disk: about [`CSV_BYTES_PER_VALUE`] bytes per value
//! written. The limit is `--max-disk SIZE`, else the environment variable
//! `FUZZYTRACK_MAX_DISK`, else 95 % of the free space of the file system the output folder is
//! written to. Without files (`--no-files`) nothing is written and nothing is refused.
//!
//! **Memory** (`control`, [`check_runs`]): a run on a rig records one row per control sample
//! ([`fuzzytrack::sim::Log::bytes_for`]) and keeps it until the outputs are written, against
//! `--max-memory SIZE`, else `FUZZYTRACK_MAX_MEMORY`, else half of the machine's memory (or
//! of the process's control-group limit, when lower). Commands that keep no samples still
//! check that a limit given is a valid size.
//!
//! A run above a limit is refused (bad input, exit code 2) with the estimate and every way out
//! that really brings it under the limit, each checked before it is printed: a shorter run, a
//! longer control period, one controller at a time, no files, a higher limit (only while the
//! estimate fits in the machine's memory or the file system's free space).

use std::path::Path;

use anyhow::anyhow;
use fuzzytrack::scenario::{NamedController, Scenario};
use fuzzytrack::sim::{Log, SimConfig, Simulation};

use crate::{CliError, term};

/// The environment variable that sets the memory limit.
pub const ENV: &str = "FUZZYTRACK_MAX_MEMORY";

/// The environment variable that sets the disk limit of the time series.
pub const DISK_ENV: &str = "FUZZYTRACK_MAX_DISK";

/// Bytes in a CSV time series per value written (a number and its comma), measured on the
/// paper's runs (18-21 bytes); an estimate, a little high, for the disk limit.
const CSV_BYTES_PER_VALUE: u64 = 21;

/// A time series larger than this gets a warning before the run.
const CSV_WARN: u64 = 1 << 30;

/// The memory limit in force and where it comes from.
#[derive(Debug, Clone)]
pub struct Limit {
    /// [bytes]
    pub bytes: u64,
    /// Where it comes from, for a person.
    pub from: String,
    /// The machine's memory [bytes], if it could be read.
    pub physical: Option<u64>,
}

/// A size for a person: `512 B`, `3.4 KiB`, `1.9 GiB`.
#[must_use]
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// A size as written on the command line: bytes, or a number with `K`, `M`, `G` or `T`
/// (powers of 1024; `KB`, `KiB`, ... are the same).
#[must_use]
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let x: f64 = num.parse().ok()?;
    let unit = unit.trim().to_ascii_uppercase();
    let unit = unit
        .strip_suffix("IB")
        .or_else(|| unit.strip_suffix('B'))
        .unwrap_or(&unit);
    let exp = match unit {
        "" => 0,
        "K" => 1,
        "M" => 2,
        "G" => 3,
        "T" => 4,
        _ => return None,
    };
    let bytes = x * 1024f64.powi(exp);
    (x.is_finite() && (1.0..1.8e19).contains(&bytes)).then_some(bytes as u64)
}

/// The machine's memory and, when lower, the control group's limit [bytes].
#[must_use]
pub fn physical_memory() -> Option<(u64, &'static str)> {
    let mut best: Option<(u64, &'static str)> = None;
    #[cfg(unix)]
    {
        // SAFETY: sysconf reads a system constant.
        let (pages, size) = unsafe {
            (
                libc::sysconf(libc::_SC_PHYS_PAGES),
                libc::sysconf(libc::_SC_PAGESIZE),
            )
        };
        if pages > 0 && size > 0 {
            best = Some(((pages as u64).saturating_mul(size as u64), "memory"));
        }
    }
    for file in [
        "/sys/fs/cgroup/memory.max",
        "/sys/fs/cgroup/memory/memory.limit_in_bytes",
    ] {
        if let Some(v) = std::fs::read_to_string(file)
            .ok()
            .and_then(|t| t.trim().parse::<u64>().ok())
            && best.is_none_or(|(b, _)| v < b)
        {
            best = Some((v, "control-group memory limit"));
        }
    }
    best
}

/// A size limit the user gave: the command-line `flag` (named `flag_name`), else the
/// environment variable `env` when it is set and not blank, with where it came from; `None`
/// when neither is given. `example` is the size the error message suggests.
///
/// # Errors
/// Bad input when the given text is not a size.
fn given_size(
    flag: Option<&str>,
    flag_name: &str,
    env: &str,
    example: &str,
) -> Result<Option<(u64, String)>, CliError> {
    let parse = |text: &str, what: &str| {
        parse_size(text).ok_or_else(|| {
            CliError::BadInput(anyhow!(
                "{what} {text:?}: not a size (give bytes, or a number with K, M, G or T, e.g. {example})"
            ))
        })
    };
    if let Some(f) = flag {
        return Ok(Some((parse(f, flag_name)?, format!("set by {flag_name}"))));
    }
    match std::env::var(env).ok().filter(|v| !v.trim().is_empty()) {
        Some(v) => Ok(Some((parse(&v, env)?, format!("set by {env}")))),
        None => Ok(None),
    }
}

/// The limit in force: `flag` (`--max-memory`), else [`ENV`], else half the memory.
///
/// # Errors
/// Bad input when the flag or the variable is not a size.
pub fn limit(flag: Option<&str>) -> Result<Limit, CliError> {
    let physical = physical_memory();
    let (bytes, from) = if let Some(given) = given_size(flag, "--max-memory", ENV, "8G")? {
        given
    } else if let Some((m, what)) = physical {
        (
            m / 2,
            format!("half of this machine's {} of {what}", human(m)),
        )
    } else {
        (
            8 << 30,
            "a default: this machine's memory could not be read".to_owned(),
        )
    };
    Ok(Limit {
        bytes,
        from,
        physical: physical.map(|p| p.0),
    })
}

/// The memory of running `logs` (one log size per run, in order) `threads` at a time and
/// keeping every log: the logs of earlier runs, plus two copies of each log in flight.
fn peak_kept(logs: &[u64], threads: usize) -> u64 {
    let mut kept = 0u64;
    let mut peak = 0u64;
    for chunk in logs.chunks(threads.max(1)) {
        let s: u64 = chunk.iter().sum();
        peak = peak.max(kept + 2 * s);
        kept += s;
    }
    peak
}

/// Rounds `x` to two significant digits, down or up.
fn round2(x: f64, up: bool) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powf(x.log10().floor() - 1.0);
    let r = if up {
        (x / scale).ceil()
    } else {
        (x / scale).floor()
    };
    // Printing through a string strips the binary noise of the product.
    format!("{:.12e}", r * scale).parse().unwrap_or(x)
}

/// Whether `scenario` accepts run settings `sim` (the length and the period; the checks run
/// on one period, as loading does).
fn accepts(scenario: &Scenario, sim: &SimConfig) -> bool {
    sim.validate().is_ok()
        && Simulation::new(
            scenario.robot.clone(),
            scenario.rig.clone(),
            scenario.trajectory.clone(),
            scenario.initial.clone(),
            SimConfig {
                duration: sim.period,
                ..sim.clone()
            },
        )
        .is_ok()
}

/// How a refused run could fit: (text, how to apply it) lines.
struct WaysOut(Vec<String>);

/// `[sim]` changes that bring `bytes_per_sample * samples` under `limit`, checked.
fn sim_ways(scenario: &Scenario, bytes_per_sample: f64, limit: u64, ways: &mut WaysOut) {
    let s = &scenario.sim;
    let fit_samples = (limit as f64 / bytes_per_sample).floor();
    let duration = round2(fit_samples * s.period, false);
    let shorter = SimConfig {
        duration,
        ..s.clone()
    };
    if duration >= s.period && accepts(scenario, &shorter) {
        ways.0.push(format!(
            "a shorter run: set sim.duration = {duration} (seconds) or less in the scenario"
        ));
    }
    if fit_samples >= 1.0 {
        let period = round2(s.duration / fit_samples, true);
        let substeps = ((s.substeps as f64) * period / s.period).ceil() as usize;
        let longer = SimConfig {
            period,
            substeps,
            ..s.clone()
        };
        if period > s.period && accepts(scenario, &longer) {
            ways.0.push(format!(
                "a longer control period (it changes the experiment): set sim.period = {period} \
                 and sim.substeps = {substeps} (the same integration step) in the scenario"
            ));
        }
    }
}

/// The higher limit that fits `need`, if the machine has the memory for it.
/// The ways out that need less of the limited resource, whatever it is: one controller at a
/// time (when `need[i]`, controller `i`'s share, of the largest fits under `limit`), and no
/// files at all.
fn smaller_ways(
    controllers: &[&NamedController],
    need: &[u64],
    limit: u64,
    one_at_a_time: &dyn Fn(&str) -> String,
    ways: &mut WaysOut,
) {
    let largest = need.iter().enumerate().max_by_key(|(_, b)| **b);
    if let Some((i, _)) = largest.filter(|&(_, &one)| controllers.len() > 1 && one <= limit) {
        ways.0.push(format!(
            "one controller at a time, e.g. {}",
            one_at_a_time(&controllers[i].name)
        ));
    }
    ways.0.push(
        "no time series or figures: --no-files (only the measures are kept, computed as \
         each run goes)"
            .to_owned(),
    );
}

fn higher_limit(need: u64, limit: &Limit, ways: &mut WaysOut) {
    if limit
        .physical
        .is_some_and(|p| (need as f64) < 0.8 * p as f64)
    {
        let mib = need.div_ceil(1 << 20) + 1;
        let text = if mib >= 10 * 1024 {
            format!("{}G", mib.div_ceil(1024))
        } else {
            format!("{mib}M")
        };
        ways.0.push(format!(
            "a higher limit: --max-memory {text} (or {ENV}={text})"
        ));
    }
}

fn refuse(scenario: &Scenario, need: u64, what: &str, limit: &Limit, ways: &WaysOut) -> CliError {
    let text = format!(
        "{}: this would need about {} of memory ({what}), over the limit of {} ({}; change it with --max-memory SIZE or {ENV})",
        scenario.origin,
        human(need),
        human(limit.bytes),
        limit.from
    );
    refusal(text, ways)
}

fn refusal(mut text: String, ways: &WaysOut) -> CliError {
    if ways.0.is_empty() {
        text.push_str("; no shorter run or longer period of this scenario fits");
    } else {
        text.push_str(". Ways out:");
        for w in &ways.0 {
            text.push_str("\n  - ");
            text.push_str(w);
        }
    }
    CliError::BadInput(anyhow!(text))
}

/// Internal signals of a controller (the extra log channels per joint).
fn internals(c: &NamedController) -> usize {
    c.build().map_or(0, |b| b.internal_names().len())
}

/// The threads `compare` and `run` use (see `report::run_all`).
fn run_threads() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// Checks that running `controllers` of `scenario` keeping every sample (as `control` does)
/// fits the memory limit, and warns of large time series when `files` are written.
/// `one_at_a_time` gives the command that runs only the named controller, for the ways out.
///
/// # Errors
/// Bad input, with the estimate and the ways out, when it does not fit.
pub fn check_runs(
    scenario: &Scenario,
    controllers: &[&NamedController],
    files: bool,
    max_memory: Option<&str>,
    one_at_a_time: &dyn Fn(&str) -> String,
) -> Result<(), CliError> {
    let limit = limit(max_memory)?;
    if !files {
        // Only the measures are kept, whatever the run's length.
        return Ok(());
    }
    let samples = scenario.sim.samples();
    let (need, logs) = runs_need(scenario, controllers);
    if need > limit.bytes {
        let mut ways = WaysOut(Vec::new());
        sim_ways(
            scenario,
            need as f64 / samples as f64,
            limit.bytes,
            &mut ways,
        );
        let in_flight: Vec<u64> = logs.iter().map(|b| 2 * b).collect();
        smaller_ways(
            controllers,
            &in_flight,
            limit.bytes,
            one_at_a_time,
            &mut ways,
        );
        higher_limit(need, &limit, &mut ways);
        let what = format!(
            "{} run{} of {samples} samples, {} per log, every log kept for the outputs",
            controllers.len(),
            if controllers.len() == 1 { "" } else { "s" },
            human(logs.iter().copied().max().unwrap_or(0))
        );
        return Err(refuse(scenario, need, &what, &limit, &ways));
    }
    let csv = csv_bytes(scenario, controllers);
    if csv > CSV_WARN {
        term::note(&format!(
            "{} this will write about {} of time series (timeseries-*.csv); --no-files writes none",
            term::yellow("warning:"),
            human(csv)
        ));
    }
    if need > limit.bytes / 2 {
        term::note(&format!(
            "{} this will use about {} of memory (the limit is {})",
            term::yellow("warning:"),
            human(need),
            human(limit.bytes)
        ));
    }
    Ok(())
}

/// The memory of running `controllers` of `scenario` keeping every log, and each run's log
/// [bytes].
fn runs_need(scenario: &Scenario, controllers: &[&NamedController]) -> (u64, Vec<u64>) {
    let dof = scenario.rig.dof();
    let samples = scenario.sim.samples();
    let logs: Vec<u64> = controllers
        .iter()
        .map(|c| Log::bytes_for(dof, samples, internals(c)))
        .collect();
    (peak_kept(&logs, run_threads()), logs)
}

/// The estimated size of the time series of `controllers` [bytes].
fn csv_bytes(scenario: &Scenario, controllers: &[&NamedController]) -> u64 {
    csv_bytes_every(scenario, controllers, 1)
}

/// [`csv_bytes`] of time series that keep every `every`-th sample (`--log-every`).
fn csv_bytes_every(scenario: &Scenario, controllers: &[&NamedController], every: usize) -> u64 {
    let dof = scenario.rig.dof();
    let values: u64 = controllers
        .iter()
        .map(|c| 1 + ((fuzzytrack::sim::Channel::ALL.len() + internals(c)) * dof) as u64)
        .sum();
    let rows = scenario.sim.samples().div_ceil(every.max(1)) as u64 + 1;
    values * rows * CSV_BYTES_PER_VALUE
}

/// The disk limit in force and where it comes from.
#[derive(Debug, Clone)]
pub struct DiskLimit {
    /// [bytes]
    pub bytes: u64,
    /// Where it comes from, for a person.
    pub from: String,
    /// The free space of the destination's file system [bytes], if it could be read.
    pub free: Option<u64>,
}

/// The free space [bytes] an unprivileged writer has on the file system of `path` (or of its
/// nearest existing ancestor).
#[must_use]
pub fn free_space(path: &Path) -> Option<u64> {
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    let mut at = path.as_path();
    while std::fs::symlink_metadata(at).is_err() {
        at = at.parent()?;
    }
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(at.as_os_str().as_bytes()).ok()?;
        // SAFETY: statvfs writes only the struct it is given; `c` is a valid C string.
        let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
        if unsafe { libc::statvfs(c.as_ptr(), &raw mut st) } != 0 {
            return None;
        }
        #[allow(clippy::unnecessary_cast)]
        Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
    }
    #[cfg(not(unix))]
    {
        let _ = at;
        None
    }
}

/// The disk limit in force for time series written to `dest`: `flag` (`--max-disk`), else
/// [`DISK_ENV`], else 95 % of the free space of its file system.
///
/// # Errors
/// Bad input when the flag or the variable is not a size.
pub fn disk_limit(flag: Option<&str>, dest: &Path) -> Result<DiskLimit, CliError> {
    let free = free_space(dest);
    let (bytes, from) = if let Some(given) = given_size(flag, "--max-disk", DISK_ENV, "20G")? {
        given
    } else if let Some(f) = free {
        (
            f / 20 * 19,
            format!(
                "95 % of the {} free on the file system of {}",
                human(f),
                dest.display()
            ),
        )
    } else {
        (
            u64::MAX,
            "none: the free space of the destination could not be read".to_owned(),
        )
    };
    Ok(DiskLimit { bytes, from, free })
}

/// Checks that running `controllers` of `scenario` as `compare`, `run` and `run --trial` do
/// (streaming each time series into `dest` when `files` are written) fits the disk limit;
/// warns of large time series. The memory limit, if given, is checked for a valid size: these
/// runs keep no samples in memory. `one_at_a_time` gives the command that runs only the named
/// controller, for the ways out; `every` is `--log-every` (the time series keep every
/// `every`-th sample).
///
/// # Errors
/// Bad input, with the estimate and the ways out, when it does not fit.
pub fn check_streamed(
    scenario: &Scenario,
    controllers: &[&NamedController],
    files: bool,
    limits: (Option<&str>, Option<&str>),
    dest: &Path,
    one_at_a_time: &dyn Fn(&str) -> String,
    every: usize,
) -> Result<(), CliError> {
    let (max_memory, max_disk) = limits;
    limit(max_memory)?;
    if !files {
        return Ok(());
    }
    let disk = disk_limit(max_disk, dest)?;
    let sizes: Vec<u64> = controllers
        .iter()
        .map(|c| csv_bytes_every(scenario, &[*c], every))
        .collect();
    let need: u64 = sizes.iter().sum();
    let samples = scenario.sim.samples();
    if need > disk.bytes {
        let mut ways = WaysOut(Vec::new());
        sim_ways(
            scenario,
            need as f64 / samples as f64,
            disk.bytes,
            &mut ways,
        );
        smaller_ways(controllers, &sizes, disk.bytes, one_at_a_time, &mut ways);
        // A thinner time series: the smallest K that fits, if one does.
        let fits = |k: usize| csv_bytes_every(scenario, controllers, k) <= disk.bytes;
        if let Some(k) = (1..=12)
            .map(|p| 1usize << p)
            .filter(|&k| k > every)
            .find(|&k| fits(k))
        {
            ways.0.push(format!(
                "a time series of one sample in {k}: --log-every {k} (the measures and \
                 figures still use every sample)"
            ));
        }
        if disk.free.is_some_and(|f| need < f / 20 * 19) {
            let mib = need.div_ceil(1 << 20) + 1;
            let text = if mib >= 10 * 1024 {
                format!("{}G", mib.div_ceil(1024))
            } else {
                format!("{mib}M")
            };
            ways.0.push(format!(
                "a higher limit: --max-disk {text} (or {DISK_ENV}={text})"
            ));
        }
        let text = format!(
            "{}: this would write about {} of time series ({} run{} of {samples} samples, up to \
             {} each), over the limit of {} ({}; change it with --max-disk SIZE or {DISK_ENV})",
            scenario.origin,
            human(need),
            controllers.len(),
            if controllers.len() == 1 { "" } else { "s" },
            human(sizes.iter().copied().max().unwrap_or(0)),
            human(disk.bytes),
            disk.from
        );
        return Err(refusal(text, &ways));
    }
    if need > CSV_WARN {
        term::note(&format!(
            "{} this will write about {} of time series (timeseries-*.csv); --no-files writes none",
            term::yellow("warning:"),
            human(need)
        ));
    } else if need > disk.bytes / 2 {
        term::note(&format!(
            "{} this will write about {} of time series, over half of the limit of {} ({})",
            term::yellow("warning:"),
            human(need),
            human(disk.bytes),
            disk.from
        ));
    }
    Ok(())
}

/// What `compare` writes and holds, for a person, against the disk limit for `dest`:
/// `about 21.3 MiB of time series (the limit is 30.1 GiB, ...); ...`.
///
/// # Errors
/// Bad input when the limit set is not a size.
pub fn describe_compare(scenario: &Scenario, dest: &Path) -> Result<String, CliError> {
    let disk = disk_limit(None, dest)?;
    let all: Vec<&NamedController> = scenario.controllers.iter().collect();
    Ok(format!(
        "about {} of time series (the limit is {}, {}); its memory does not depend on the run's \
         length (the time series stream to disk as the runs go)",
        human(csv_bytes(scenario, &all)),
        human(disk.bytes),
        disk.from
    ))
}

/// Checks the memory limit of a study: a trial keeps only its measures (computed as each run
/// goes), so a study's memory does not depend on the run's length and only the limit's syntax
/// is checked.
///
/// # Errors
/// Bad input when `max_memory` (or the environment variable) is not a size.
pub fn check_sweep(max_memory: Option<&str>) -> Result<(), CliError> {
    limit(max_memory).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_powers_of_1024() {
        assert_eq!(parse_size("512"), Some(512));
        assert_eq!(parse_size("8M"), Some(8 << 20));
        assert_eq!(parse_size("8 MiB"), Some(8 << 20));
        assert_eq!(parse_size("1.5g"), Some(3 << 29));
        assert_eq!(parse_size("2TB"), Some(2 << 40));
        for bad in ["", "M", "-1G", "1X", "nan", "0"] {
            assert_eq!(parse_size(bad), None, "{bad}");
        }
        assert_eq!(human(512), "512 B");
        assert_eq!(human(3 << 29), "1.5 GiB");
    }

    #[test]
    fn kept_logs_and_the_copies_in_flight() {
        // Two threads, four runs of 10: 2*(10+10) for the first pair, 20 + 2*(10+10) after.
        assert_eq!(peak_kept(&[10, 10, 10, 10], 2), 60);
        assert_eq!(peak_kept(&[10], 8), 20);
        assert_eq!(peak_kept(&[5, 1, 1], 1), 10);
        assert_eq!(peak_kept(&[1, 1, 5], 1), 12);
    }

    #[test]
    fn two_significant_digits() {
        assert_eq!(round2(4734.2, false), 4700.0);
        assert_eq!(round2(0.02131, true), 0.022);
        assert_eq!(round2(0.001, true), 0.001);
    }
}
