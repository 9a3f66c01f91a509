//! No run keeps its samples, so the resident memory does not grow with the run's length: the
//! peak resident set of the process (getrusage of the waited-for children) for a 100x longer
//! run stays within a few MiB of the short one. Without files a run keeps only its measures;
//! with files its time series streams to disk as it goes and its figures keep a bounded
//! envelope; a study keeps no samples either. (With a log kept per run, the long `run` below
//! would hold 2 x 200 000 rows of 29 values, about 90 MiB.)
//!
//! One test in this file: the children's peak is shared by every child of the test process.

use std::path::Path;
use std::process::Command;

/// The peak resident set [KiB] over every child waited for so far.
fn children_peak_kib() -> i64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &raw mut usage) };
    assert_eq!(rc, 0, "getrusage");
    usage.ru_maxrss
}

fn fuzzytrack(dir: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .current_dir(dir)
        .env_remove("FUZZYTRACK_MAX_MEMORY")
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The lines of the file at `path`, counted in a small buffer (a child started while this
/// process held the whole file would count it in its own peak).
fn lines(path: &Path) -> usize {
    use std::io::Read;
    let mut file = std::fs::File::open(path).unwrap();
    let mut buffer = vec![0u8; 1 << 16];
    let mut count = 0;
    loop {
        let n = file.read(&mut buffer).unwrap();
        if n == 0 {
            return count;
        }
        count += buffer[..n].iter().filter(|&&b| b == b'\n').count();
    }
}

/// The paper's scenario (or its study) lasting `duration` seconds, written to `dir/file`.
fn with_duration(dir: &Path, file: &str, text: &str, duration: f64) -> String {
    let old = "duration = 10.0 ";
    assert!(text.contains(old));
    let text = text
        .replacen(old, &format!("duration = {duration:?} #"), 1)
        .replacen("trials = 2000", "trials = 2", 1);
    std::fs::write(dir.join(file), text).unwrap();
    file.to_owned()
}

#[test]
fn memory_does_not_grow_with_the_run_length() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let paper = fuzzytrack::scenario::PAPER;
    let study = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/robustness.toml"
    ))
    .unwrap();
    let short = with_duration(d, "short.toml", paper, 2.0);
    let long = with_duration(d, "long.toml", paper, 200.0);
    let short_study = with_duration(d, "short-study.toml", &study, 2.0);
    let long_study = with_duration(d, "long-study.toml", &study, 200.0);
    let run = |s: &str| {
        fuzzytrack(d, &["run", "--controller", "FLC", s, "--no-files"]);
    };
    let run_with_files = |s: &str, out: &str| {
        fuzzytrack(d, &["run", "--controller", "SMC", s, "--out", out]);
        lines(&d.join(out).join("timeseries-SMC.csv")) - 1
    };
    let sweep = |s: &str, out: &str| {
        fuzzytrack(
            d,
            &["sweep", s, "--out", out, "--jobs", "1", "--no-figures"],
        );
    };
    run(&short);
    sweep(&short_study, "short-study");
    assert_eq!(run_with_files(&short, "short-run"), 2000);
    let short_peak = children_peak_kib();
    run(&long);
    let after_run = children_peak_kib();
    // Every sample is in the file, and the figures are drawn.
    assert_eq!(run_with_files(&long, "long-run"), 200_000);
    assert!(d.join("long-run/figures/tracking-SMC.svg").is_file());
    let after_files = children_peak_kib();
    sweep(&long_study, "long-study");
    let after_sweep = children_peak_kib();
    let slack = 8 * 1024;
    assert!(
        after_run <= short_peak + slack,
        "run: {short_peak} KiB for 2 s, {after_run} KiB for 200 s"
    );
    assert!(
        after_files <= short_peak + slack,
        "run with files: {short_peak} KiB for 2 s, {after_files} KiB for 200 s"
    );
    assert!(
        after_sweep <= short_peak + slack,
        "sweep: {short_peak} KiB for 2 s, {after_sweep} KiB for 200 s"
    );
}
