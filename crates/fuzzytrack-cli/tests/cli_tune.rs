//! `fuzzytrack tune` end to end on real files: a tune killed mid-search (a real SIGKILL of the
//! child) and resumed with another thread count ends with the same evaluations, byte for
//! byte, as an uninterrupted one; the budget is counted exactly; the tuned scenario runs and
//! reproduces the tuned objective; robust tunes and the hold-out study run; bad input exits 2
//! naming the key or option.

use std::path::Path;
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, run, run_hint, short_study as short_scenario, stderr};

fn tune(s: &Path, out: &Path, extra: &[&str]) -> Output {
    bin()
        .args(["tune", s.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap()
}

fn rows(p: &Path) -> usize {
    std::fs::read_to_string(p).map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn a_killed_tune_resumes_to_the_same_evaluations() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 1.0, Some(8));
    let args = [
        "--controller",
        "FLC",
        "--budget",
        "400",
        "--holdout",
        "0",
        "--no-figures",
    ];
    let full = dir.path().join("full");
    let o = tune(&s, &full, &[&args[..], &["--jobs", "2"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let evaluations = full.join("evaluations-FLC.csv");
    assert_eq!(rows(&evaluations), 400, "the budget is exact");

    let killed = dir.path().join("killed");
    let mut child = bin()
        .args([
            "tune",
            s.to_str().unwrap(),
            "--out",
            killed.to_str().unwrap(),
        ])
        .args(args)
        .args(["--jobs", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let journal = killed.join("journal-FLC.csv");
    let start = Instant::now();
    while rows(&journal) < 50 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the journal never filled"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the tune ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !killed.join("evaluations-FLC.csv").exists(),
        "killed mid-search"
    );
    let partial = rows(&journal);
    assert!(partial < 400, "killed mid-search ({partial} rows)");

    let o = tune(
        &s,
        &killed,
        &[&args[..], &["--jobs", "1", "--resume"]].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("already in the folder"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read(&evaluations).unwrap(),
        std::fs::read(killed.join("evaluations-FLC.csv")).unwrap(),
        "resumed with another thread count, byte for byte the uninterrupted search"
    );
    assert_eq!(
        std::fs::read(full.join("tuned.toml")).unwrap(),
        std::fs::read(killed.join("tuned.toml")).unwrap()
    );

    // A resume with another objective is refused, naming what changed.
    let o = tune(
        &s,
        &killed,
        &[&args[..], &["--resume", "--objective", "sum(e_max)"]].concat(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("objective"), "{}", stderr(&o));
}

#[test]
fn the_tuned_scenario_runs_and_reproduces_the_objective() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 1.0, Some(8));
    let out = dir.path().join("t");
    let o = tune(
        &s,
        &out,
        &["--all", "--budget", "40", "--holdout", "0", "--jobs", "2"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("tune.json")).unwrap()).unwrap();
    for c in summary["controllers"].as_array().unwrap() {
        assert_eq!(
            c["evaluations"], 40,
            "every controller gets the same budget"
        );
        assert_eq!(c["runs"], 40);
    }
    for f in [
        "tuned.toml",
        "tune.md",
        "figures/convergence.svg",
        "figures/convergence-SMC.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The tuned scenario keeps the file's comments and runs; its measures are those the
    // tune reported.
    let tuned = std::fs::read_to_string(out.join("tuned.toml")).unwrap();
    assert!(tuned.contains("# [V/rad]"), "comments kept");
    assert!(tuned.contains("gains tuned by `fuzzytrack tune`"));
    let o = run(&[
        "compare",
        out.join("tuned.toml").to_str().unwrap(),
        "--json",
        "--no-files",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let results: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for (i, c) in summary["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let r = &results["controllers"][i];
        assert_eq!(r["name"], c["name"]);
        let rms: f64 = r["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["error"]["rms_rad"].as_f64().unwrap())
            .sum();
        let objective = c["tuned"]["objective"].as_f64().unwrap();
        assert!(
            (rms - objective).abs() <= 1e-12 * objective.max(1e-300),
            "{}: compare says {rms}, the tune {objective}",
            c["name"]
        );
    }
}

#[test]
fn a_robust_tune_validates_on_fresh_trials() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.5, Some(8));
    let out = dir.path().join("r");
    let o = tune(
        &s,
        &out,
        &[
            "--controller",
            "PD",
            "--budget",
            "20",
            "--robust",
            s.to_str().unwrap(),
            "--trials",
            "3",
            "--statistic",
            "cvar:0.5",
            "--constraint",
            "max(tv) <= 1e6",
            "--holdout",
            "6",
            "--no-figures",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("tune.json")).unwrap()).unwrap();
    assert_eq!(
        summary["controllers"][0]["runs"], 60,
        "20 evaluations of 3 trials"
    );
    let holdout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("holdout/summary.json")).unwrap())
            .unwrap();
    assert_eq!(holdout["trials"], 6);
    assert_eq!(holdout["seed"], "20261214", "the study's seed + 1");
    let names: Vec<&str> = holdout["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    // Only the tuned controller and its given gains: the others were not tuned, and under
    // their plain names they would pass for tuned. The report says which were left out.
    assert_eq!(names, ["PD", "PD-given"]);
    let md = std::fs::read_to_string(out.join("tune.md")).unwrap();
    assert!(md.contains("| PD | PD-given |"), "{md}");
    assert!(
        md.contains("Not tuned, so not in the hold-out: FLC, CTC, SMC."),
        "{md}"
    );
}

#[test]
fn an_impossible_constraint_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.5, Some(8));
    let out = dir.path().join("c");
    let o = tune(
        &s,
        &out,
        &[
            "--controller",
            "PD",
            "--budget",
            "20",
            "--constraint",
            "max(u_peak) <= 1e-6",
            "--holdout",
            "0",
            "--no-figures",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no feasible gains found for PD"),
        "{}",
        stderr(&o)
    );
    let md = std::fs::read_to_string(out.join("tune.md")).unwrap();
    assert!(md.contains("no feasible gains found"), "{md}");
}

#[test]
fn bad_input_exits_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.5, Some(8));
    let no_trials = short_scenario(dir.path(), "n.toml", 0.5, None);
    let out = dir.path().join("x");
    let o = out.to_str().unwrap();
    let sp = s.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["--controller", "PD", "--bounds", "PD.kp=5:1"],
            "--bounds PD.kp=5:1",
        ),
        (
            vec!["--controller", "PD", "--bounds", "PD.kq=1:5"],
            "not a tunable gain",
        ),
        (
            vec!["--controller", "PD", "--bounds", "XYZ.kp=1:5"],
            "no controller named",
        ),
        (
            vec!["--controller", "PD", "--objective", "sum(rmss)"],
            "--objective",
        ),
        (
            vec!["--controller", "PD", "--constraint", "max(tvv) <= 3"],
            "--constraint",
        ),
        (
            vec!["--controller", "PD", "--constraint", "max(tv) < 3"],
            "--constraint",
        ),
        (vec!["--controller", "NOPE"], "--controller"),
        (
            vec!["--controller", "PD", "--statistic", "median"],
            "--statistic",
        ),
        (
            vec![
                "--controller",
                "PD",
                "--robust",
                no_trials.to_str().unwrap(),
            ],
            "study.trials",
        ),
        (
            vec!["--controller", "PD", "--robust", "paper"],
            "no [study]",
        ),
        (vec!["--controller", "PD", "--budget", "5"], "--budget"),
        (vec!["--controller", "PD", "--polish", "1"], "--polish 1"),
        (vec!["--controller", "PD", "--polish=-0.1"], "--polish -0.1"),
        (vec!["--controller", "PD", "--span", "0"], "--span"),
        (vec!["--controller", "PD", "--span", "inf"], "--span"),
    ] {
        let mut a = vec!["tune", sp, "--out", o, "--holdout", "0"];
        if !args.contains(&"--budget") {
            a.extend(["--budget", "20"]);
        }
        a.extend(args.iter().copied());
        let r = run(&a);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(expect), "{args:?}: {}", stderr(&r));
        assert!(!out.exists(), "{args:?}: nothing written for bad input");
    }
}

#[test]
fn the_printed_compare_hints_run_the_tuned_scenario_as_tuned() {
    // Tuned on the idealised rig into a relative folder whose name needs quoting: the hint on
    // stderr, run as printed from the same folder, and the one in the tuned file, run as
    // printed from the file's folder, must compare the tuned file (not the default scenario)
    // on the idealised rig (not the twin), so that its PD reproduces the tuned objective.
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.5, Some(8));
    let o = bin()
        .current_dir(dir.path())
        .args(["tune", s.to_str().unwrap(), "--out", "my tune", "--ideal"])
        .args(["--controller", "PD", "--budget", "20", "--holdout", "0"])
        .arg("--no-figures")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let folder = dir.path().join("my tune");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("tune.json")).unwrap()).unwrap();
    let objective = summary["controllers"][0]["tuned"]["objective"]
        .as_f64()
        .unwrap();
    let tuned = std::fs::read_to_string(folder.join("tuned.toml")).unwrap();
    for (message, after, cwd) in [
        (stderr(&o), "run the tuned gains with ", dir.path()),
        (tuned, "run it from its folder with ", folder.as_path()),
    ] {
        let c = run_hint(&message, after, cwd, &[]);
        assert!(c.status.success(), "{}", stderr(&c));
        let written: Vec<_> = std::fs::read_dir(cwd.join("results"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        assert_eq!(written.len(), 1, "{written:?}");
        let results: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(written[0].join("results.json")).unwrap(),
        )
        .unwrap();
        let pd = &results["controllers"][0];
        assert_eq!(pd["name"], "PD");
        let rms: f64 = pd["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["error"]["rms_rad"].as_f64().unwrap())
            .sum();
        assert!(
            (rms - objective).abs() <= 1e-12 * objective,
            "{after}: the hint's compare gives {rms}, the tune {objective}"
        );
    }
}

#[test]
fn side_by_side_simplexes_give_the_same_tune_for_any_thread_count() {
    // Three simplexes in the polish: their points are evaluated in batches (one batch
    // number for up to three rows), and the tune is the same, byte for byte, with one
    // thread as with two.
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 1.0, Some(8));
    let args = [
        "--controller",
        "PD",
        "--budget",
        "80",
        "--simplexes",
        "3",
        "--holdout",
        "0",
        "--no-figures",
    ];
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    for (out, jobs) in [(&one, "1"), (&two, "2")] {
        let o = tune(&s, out, &[&args[..], &["--jobs", jobs]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let csv = std::fs::read_to_string(one.join("evaluations-PD.csv")).unwrap();
    assert_eq!(
        csv,
        std::fs::read_to_string(two.join("evaluations-PD.csv")).unwrap()
    );
    for f in ["tuned.toml", "tune.md"] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(two.join(f)).unwrap(),
            "{f}"
        );
    }
    let mut per_batch = std::collections::BTreeMap::<String, usize>::new();
    for line in csv.lines().skip(1 + 32) {
        *per_batch
            .entry(line.split(',').nth(1).unwrap().to_owned())
            .or_default() += 1;
    }
    assert!(
        per_batch.values().filter(|&&n| n == 3).count() > per_batch.len() / 2,
        "most polish batches hold one point of each simplex: {per_batch:?}"
    );
}
