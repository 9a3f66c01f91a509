//! Warnings before running (`scenario::warnings`, and the time-series estimates):
//! printed on stderr by `scenario check`, `compare`, `run`, `run --trial`, `sweep` (once, not
//! per trial) and `tune`, never on stdout, whose `--json` stays pure JSON; nothing printed for
//! a scenario that asks nothing its set-up cannot do. Which set-ups trigger which warning is
//! tested in the library (`tests/scenario_warnings.rs`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"));
    c.env("NO_COLOR", "1")
        .env_remove("SLURM_CPUS_PER_TASK")
        .env_remove("FUZZYTRACK_MAX_MEMORY")
        .env_remove("FUZZYTRACK_MAX_DISK");
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The measure window runs to 0.8 s, past the end of a 0.5 s run.
const PAST_THE_END: &str = "metrics.window_end = 0.8: beyond the end of the run";

/// `base` (a shipped scenario's text) shortened to 0.5 s, measured from 0.1 s, with
/// `window_end` when `past_the_end`.
fn short(dir: &Path, base: &str, file: &str, past_the_end: bool) -> PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios")
            .join(base),
    )
    .unwrap()
    .replacen("duration = 10.0 ", "duration = 0.5 #", 1)
    .replacen("trials = 2000", "trials = 3", 1)
    .replacen(
        "window_start = 2.0",
        if past_the_end {
            "window_start = 0.1\nwindow_end = 0.8"
        } else {
            "window_start = 0.1"
        },
        1,
    );
    assert!(text.contains("duration = 0.5"));
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p
}

/// Asserts that stderr warns exactly `times` times of the window and stdout is JSON.
fn check(o: &Output, what: &str, times: usize, json: bool) {
    let err = stderr(o);
    assert!(o.status.success(), "{what}: {err}");
    assert_eq!(err.matches(PAST_THE_END).count(), times, "{what}: {err}");
    assert_eq!(err.matches("warning:").count(), times, "{what}: {err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains("warning"), "{what}: {out}");
    if json {
        serde_json::from_str::<serde_json::Value>(&out)
            .unwrap_or_else(|e| panic!("{what}: stdout is not JSON ({e}): {out}"));
    }
}

#[test]
fn every_command_warns_on_stderr_before_running_and_only_then() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for past in [true, false] {
        let times = usize::from(past);
        let s = short(d, "paper.toml", "s.toml", past);
        let s = s.to_str().unwrap();
        let study = short(d, "robustness.toml", "study.toml", past);
        let study = study.to_str().unwrap();
        let o = run(&["scenario", "check", s]);
        check(&o, "scenario check", times, false);
        if past {
            // With its line in the file.
            assert!(stderr(&o).contains("(line "), "{}", stderr(&o));
        }
        let o = run(&["compare", s, "--json", "--no-files"]);
        check(&o, "compare", times, true);
        let o = run(&["run", "-c", "FLC", s, "--json", "--no-files"]);
        check(&o, "run", times, true);
        let o = run(&[
            "run",
            "--trial",
            "1",
            study,
            "--trials",
            "3",
            "--json",
            "--no-files",
        ]);
        check(&o, "run --trial", times, true);
        let out = d.join(format!("sweep-{past}"));
        let o = run(&[
            "sweep",
            study,
            "--out",
            out.to_str().unwrap(),
            "--json",
            "--no-figures",
            "--jobs",
            "2",
        ]);
        check(&o, "sweep (3 trials)", times, true);
        let out = d.join(format!("tune-{past}"));
        let o = run(&[
            "tune",
            s,
            "-c",
            "PD",
            "--budget",
            "20",
            "--out",
            out.to_str().unwrap(),
            "--json",
            "--no-figures",
        ]);
        check(&o, "tune", times, true);
    }
}

#[test]
fn large_time_series_are_warned_of_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = short(d, "paper.toml", "s.toml", false);
    let s = s.to_str().unwrap();
    // What compare writes, as `scenario check` says.
    let o = run(&["scenario", "check", s]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let at = out.find("compare takes about ").expect("the estimate") + 20;
    let mib: f64 = match out[at..].split_whitespace().collect::<Vec<_>>()[..2] {
        [x, "MiB"] => x.parse().unwrap(),
        [x, "KiB"] => x.parse::<f64>().unwrap() / 1024.0,
        ref other => panic!("{other:?}"),
    };
    assert!(
        out.contains("of time series") && out.contains("memory does not depend"),
        "{out}"
    );
    let limited = |limit: f64, args: &[&str]| {
        bin()
            .env(
                "FUZZYTRACK_MAX_DISK",
                format!("{}K", (limit * 1024.0) as u64),
            )
            .args(args)
            .output()
            .unwrap()
    };
    // Over half the limit: a warning; under it: none; over it: compare would refuse. (With
    // files: a run without them writes nothing and needs no estimate.)
    let out_dir = d.join("o");
    let files = [
        "--out",
        out_dir.to_str().unwrap(),
        "--force",
        "--no-figures",
    ];
    let compare = [&["compare", s, "--json"][..], &files].concat();
    let o = limited(1.5 * mib, &compare);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: this will write about"),
        "{}",
        stderr(&o)
    );
    serde_json::from_slice::<serde_json::Value>(&o.stdout).expect("pure JSON");
    let o = limited(3.0 * mib, &compare);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let o = limited(1.5 * mib, &["scenario", "check", s]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("warning: this will write about"),
        "{}",
        stderr(&o)
    );
    let o = limited(0.5 * mib, &["scenario", "check", s]);
    assert!(o.status.success(), "the scenario is valid: {}", stderr(&o));
    assert!(
        stderr(&o).contains("`fuzzytrack compare` would refuse it")
            && stderr(&o).contains("one controller at a time"),
        "{}",
        stderr(&o)
    );
    // 22 MiB of time series per 10 s: 600 s write over a GiB.
    let long =
        std::fs::read_to_string(s)
            .unwrap()
            .replacen("duration = 0.5", "duration = 600.0", 1);
    std::fs::write(d.join("long.toml"), long).unwrap();
    let o = run(&["scenario", "check", d.join("long.toml").to_str().unwrap()]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("GiB of time series (timeseries-*.csv); --no-files writes none"),
        "{}",
        stderr(&o)
    );
}
