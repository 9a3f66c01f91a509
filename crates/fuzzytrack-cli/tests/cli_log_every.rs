//! `--log-every K` thins the time series of `compare` and `run` to samples `0, K, 2K, ...`:
//! each kept line is the full time series' line of that sample, byte for byte, and there are
//! `ceil(samples / K)` of them. The measures are still those of every sample (`results.json`
//! is the full run's but for the `timeseries` entry that states K), and so are the figures,
//! also of runs that end early. A K that is not a whole number of at least 1, or K with
//! `--no-files`, is refused (exit code 2) with a message naming the flag.

use std::path::Path;
use std::process::{Command, Output};

fn fuzzytrack(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .current_dir(dir)
        .env_remove("FUZZYTRACK_MAX_DISK")
        .args(args)
        .output()
        .expect("the binary runs")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The paper's experiment for `duration` [s], runaways above `runaway_velocity` [rad/s].
fn paper(dir: &Path, file: &str, duration: f64, runaway_velocity: f64) {
    let text = fuzzytrack::scenario::PAPER
        .replacen("duration = 10.0 ", &format!("duration = {duration:?} #"), 1)
        .replacen(
            "runaway_velocity = 100.0",
            &format!("runaway_velocity = {runaway_velocity:?}"),
            1,
        );
    std::fs::write(dir.join(file), text).unwrap();
}

/// `results.json` as JSON, without its `timeseries` entry and each run's wall time.
fn results_without_thinning(path: &Path) -> (serde_json::Value, Option<serde_json::Value>) {
    let mut v: serde_json::Value = serde_json::from_str(&read(path)).unwrap();
    let thinning = v.as_object_mut().unwrap().remove("timeseries");
    (v, thinning)
}

/// Checks folder `thin` (written with `--log-every every`) against `full` (every sample):
/// time series, results and figures. Returns the number of controllers.
fn same_but_thinned(
    full: &Path,
    thin: &Path,
    every: usize,
    samples: usize,
    figures: bool,
) -> usize {
    let (want, none) = results_without_thinning(&full.join("results.json"));
    assert_eq!(none, None, "a full time series states no thinning");
    let (got, thinning) = results_without_thinning(&thin.join("results.json"));
    assert_eq!(got, want, "the measures are those of every sample");
    let thinning = thinning.expect("results.json states the thinning");
    assert_eq!(thinning["every"], every);
    let period = want["scenario"]["period_s"].as_f64().unwrap();
    assert_eq!(
        thinning["row_period_s"].as_f64(),
        Some(every as f64 * period)
    );
    let names: Vec<String> = want["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap().to_owned())
        .collect();
    for name in &names {
        let file = format!("timeseries-{name}.csv");
        let full_text = read(&full.join(&file));
        let thin_text = read(&thin.join(&file));
        let full_lines: Vec<&str> = full_text.lines().collect();
        let thin_lines: Vec<&str> = thin_text.lines().collect();
        assert_eq!(thin_lines[0], full_lines[0], "{name}: the header");
        let rows = &full_lines[1..];
        if samples > 0 {
            assert_eq!(rows.len(), samples, "{name}: the full time series");
        }
        let kept: Vec<&str> = rows.iter().step_by(every).copied().collect();
        assert_eq!(
            thin_lines.len() - 1,
            rows.len().div_ceil(every),
            "{name}: rows"
        );
        assert_eq!(&thin_lines[1..], &kept[..], "{name}: the kept rows");
        if figures {
            for figure in ["tracking", "command"] {
                let f = format!("figures/{figure}-{name}.svg");
                assert!(read(&thin.join(&f)) == read(&full.join(&f)), "{f}");
            }
        }
    }
    // The bars of several runs.
    if figures && names.len() > 1 {
        for f in ["figures/rms.svg", "figures/emax.svg"] {
            assert!(read(&thin.join(f)) == read(&full.join(f)), "{f}");
        }
    }
    names.len()
}

#[test]
fn compare_keeps_every_kth_row_of_the_full_time_series_and_every_measure_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 1.003 s: 1003 samples, not a multiple of 7 (the last kept sample is 1001).
    paper(d, "s.toml", 1.003, 100.0);
    let full = fuzzytrack(d, &["compare", "s.toml", "--out", "full"]);
    assert!(
        full.status.success(),
        "{}",
        String::from_utf8_lossy(&full.stderr)
    );
    let thin = fuzzytrack(
        d,
        &["compare", "s.toml", "--out", "thin", "--log-every", "7"],
    );
    assert!(
        thin.status.success(),
        "{}",
        String::from_utf8_lossy(&thin.stderr)
    );
    assert_eq!(thin.stdout, full.stdout, "the printed table");
    assert_eq!(
        same_but_thinned(&d.join("full"), &d.join("thin"), 7, 1003, true),
        4
    );
    // K = 1 is every sample: the same folder, results.json included.
    let one = fuzzytrack(
        d,
        &["compare", "s.toml", "--out", "one", "--log-every", "1"],
    );
    assert!(one.status.success());
    for f in [
        "results.json",
        "timeseries-FLC.csv",
        "figures/tracking-SMC.svg",
    ] {
        assert!(
            read(&d.join("one").join(f)) == read(&d.join("full").join(f)),
            "{f}"
        );
    }
    // K larger than the run: the first sample only.
    let big = fuzzytrack(
        d,
        &["compare", "s.toml", "--out", "big", "--log-every", "5000"],
    );
    assert!(big.status.success());
    same_but_thinned(&d.join("full"), &d.join("big"), 5000, 1003, true);
}

#[test]
fn runs_that_end_early_keep_their_figures_and_measures() {
    // The reference reaches 0.118 rad/s: every run is stopped as a runaway, at its own time,
    // so each run's figures are traced again after it (here by running it again).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    paper(d, "r.toml", 4.0, 0.05);
    let full = fuzzytrack(d, &["compare", "r.toml", "--out", "full"]);
    assert_eq!(full.status.code(), Some(1), "every run ends early");
    let thin = fuzzytrack(
        d,
        &["compare", "r.toml", "--out", "thin", "--log-every", "3"],
    );
    assert_eq!(thin.status.code(), Some(1));
    same_but_thinned(&d.join("full"), &d.join("thin"), 3, 0, true);
}

#[test]
fn run_thins_its_time_series_too() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    paper(d, "s.toml", 0.5, 100.0);
    let args = |out: &'static str| ["run", "-c", "FLC", "s.toml", "--out", out];
    assert!(fuzzytrack(d, &args("full")).status.success());
    let mut thin = args("thin").to_vec();
    thin.extend(["--log-every", "10"]);
    assert!(fuzzytrack(d, &thin).status.success());
    assert_eq!(
        same_but_thinned(&d.join("full"), &d.join("thin"), 10, 500, true),
        1
    );
}

#[test]
fn a_bad_k_is_refused_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (args, says) in [
        (vec!["compare", "--log-every", "0"], "0 keeps no sample"),
        (vec!["compare", "--log-every", "x"], "not a whole number"),
        (vec!["compare", "--log-every", "-2"], "not a whole number"),
        (vec!["compare", "--log-every", "2.5"], "not a whole number"),
        (
            vec!["run", "-c", "PD", "--log-every", "0"],
            "0 keeps no sample",
        ),
        (
            vec!["compare", "--no-files", "--log-every", "4"],
            "--no-files",
        ),
    ] {
        let o = fuzzytrack(d, &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("--log-every"), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert!(
        std::fs::read_dir(d).unwrap().next().is_none(),
        "nothing is written"
    );
}
