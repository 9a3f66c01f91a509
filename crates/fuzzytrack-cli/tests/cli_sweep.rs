//! `fuzzytrack sweep`, `merge` and `run --trial` end to end on real files: the same results
//! for any thread count; a study killed mid-run (a real SIGKILL of the child) and resumed, or
//! resumed from a torn journal, ends byte-identical to an uninterrupted one; shards merged
//! equal the single run; mismatched, incomplete and duplicated shards are refused with a
//! message; a resume of a changed study is refused; a trial replays exactly; a distribution
//! that can draw invalid values is refused up front, naming the parameter.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, run, run_hint, stderr};

/// The built-in robustness study, shortened to `duration` s runs measured from a fifth of
/// that, with `trials` trials.
fn short_scenario(dir: &Path, name: &str, duration: f64, trials: usize) -> PathBuf {
    common::short_study(dir, name, duration, Some(trials))
}

/// Every file of a folder, by relative path.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn assert_same_folder(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    assert_eq!(
        fa.keys().collect::<Vec<_>>(),
        fb.keys().collect::<Vec<_>>(),
        "{} and {} hold different files",
        a.display(),
        b.display()
    );
    for (k, v) in &fa {
        assert!(
            v == &fb[k],
            "{k} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

fn sweep(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 1.0, 10);
    let one = dir.path().join("one");
    let two = dir.path().join("two");
    let o = sweep(&s, &one, &["--jobs", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = sweep(&s, &two, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_folder(&one, &two);
    let f = files(&one);
    for name in [
        "manifest.toml",
        "scenario.toml",
        "results.csv",
        "summary.md",
        "summary.json",
    ] {
        assert!(f.contains_key(name), "{name} missing");
    }
    assert!(
        !f.contains_key("journal.csv"),
        "the journal is removed when complete"
    );
    assert!(
        f.contains_key("figures/box-rms.svg")
            && f.contains_key("figures/sensitivity-payload_kg.svg")
    );
    // One row per trial and controller, in trial order.
    let csv = String::from_utf8(f["results.csv"].clone()).unwrap();
    let trials: Vec<usize> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(trials.len(), 10 * 4);
    assert!(trials.windows(2).all(|w| w[0] <= w[1]));
    // The summary parses and counts every run.
    let json: serde_json::Value = serde_json::from_slice(&f["summary.json"]).unwrap();
    assert_eq!(json["controllers"].as_array().unwrap().len(), 4);
    assert_eq!(json["controllers"][0]["runs"], 10);
    assert_eq!(json["frozen_models"][0], "CTC");
}

#[test]
fn a_killed_study_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.3, 600);
    let full = dir.path().join("full");
    let o = sweep(&s, &full, &["--jobs", "2", "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));

    // Start the same study, kill it (SIGKILL) once some trials are in the journal.
    let killed = dir.path().join("killed");
    let mut child = bin()
        .args([
            "sweep",
            s.to_str().unwrap(),
            "--out",
            killed.to_str().unwrap(),
        ])
        .args(["--jobs", "2", "--no-figures"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let journal = killed.join("journal.csv");
    let start = Instant::now();
    loop {
        let lines = std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count());
        if lines > 1 + 4 * 5 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the journal never filled"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the study ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !killed.join("results.csv").exists(),
        "killed before the end"
    );
    let partial = std::fs::read_to_string(&journal).unwrap().lines().count() - 1;
    assert!(partial < 600 * 4, "killed mid-run ({partial} rows)");

    // Resuming with another thread count finishes it, byte for byte as the uninterrupted run.
    let o = sweep(&s, &killed, &["--resume", "--jobs", "1", "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("resuming"), "{}", stderr(&o));
    assert_same_folder(&full, &killed);
}

#[test]
fn a_torn_journal_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.5, 9);
    let full = dir.path().join("full");
    let o = sweep(&s, &full, &["--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));

    // A folder as a kill would leave it: the journal holds trials 0-3 in completion order,
    // then half of trial 5's rows and a torn line.
    let torn = dir.path().join("torn");
    std::fs::create_dir(&torn).unwrap();
    for f in ["manifest.toml", "scenario.toml"] {
        std::fs::copy(full.join(f), torn.join(f)).unwrap();
    }
    let csv = std::fs::read_to_string(full.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let rows: Vec<&str> = lines.collect();
    let block = |t: usize| rows[4 * t..4 * t + 4].join("\n") + "\n";
    let mut journal = format!("{header}\n{}{}{}{}", block(2), block(0), block(3), block(1));
    journal += &(rows[20..22].join("\n") + "\n");
    journal += &rows[22][..rows[22].len() / 2];
    std::fs::write(torn.join("journal.csv"), journal).unwrap();

    let o = sweep(&s, &torn, &["--resume", "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("4 trials already done, 3 torn rows dropped"),
        "{}",
        stderr(&o)
    );
    assert_same_folder(&full, &torn);
}

#[test]
fn shards_merge_into_the_single_run_and_bad_merges_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = short_scenario(d, "s.toml", 0.5, 10);
    let single = d.join("single");
    let o = sweep(&s, &single, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let shard = |k: usize| d.join(format!("shard{k}"));
    for k in 1..=3 {
        let o = sweep(
            &s,
            &shard(k),
            &["--shard", &format!("{k}/3"), "--jobs", "1"],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            !shard(k).join("summary.md").exists(),
            "a shard has no summary of its own"
        );
        if k < 3 {
            assert!(
                stderr(&o).contains("not complete beside it yet"),
                "{}",
                stderr(&o)
            );
        } else {
            // The last shard names the merge of all three; run as printed, it gives the
            // single run's folder.
            let o = run_hint(&stderr(&o), "combine them with ", d, &[]);
            assert!(o.status.success(), "{}", stderr(&o));
            assert_same_folder(&single, &d.join("robustness-study"));
        }
    }
    // Shard 1 of 3 holds trials 0, 3, 6, 9.
    let csv = std::fs::read_to_string(shard(1).join("results.csv")).unwrap();
    let trials: Vec<&str> = csv
        .lines()
        .skip(1)
        .step_by(4)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(trials, ["0", "3", "6", "9"]);

    let merged = d.join("merged");
    let mut args: Vec<String> = vec!["merge".into()];
    args.extend((1..=3).rev().map(|k| shard(k).display().to_string()));
    args.extend(["--out".into(), merged.display().to_string()]);
    let o = bin().args(&args).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_folder(&single, &merged);

    let merge = |dirs: &[PathBuf]| {
        let mut a: Vec<String> = vec!["merge".into()];
        a.extend(dirs.iter().map(|p| p.display().to_string()));
        a.extend([
            "--out".into(),
            d.join("m2").display().to_string(),
            "--force".into(),
        ]);
        bin().args(&a).output().unwrap()
    };
    // A missing shard.
    let o = merge(&[shard(1), shard(3)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("3 of 10 trials are missing (1, 4, 7)")
            && stderr(&o).contains("shard 2/3"),
        "{}",
        stderr(&o)
    );
    // The same shard twice.
    let o = merge(&[shard(1), shard(2), shard(2), shard(3)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("trial 1 appears in both"),
        "{}",
        stderr(&o)
    );
    // A shard of another study (other seed).
    let other = d.join("other2");
    let o = sweep(&s, &other, &["--shard", "2/3", "--seed", "99"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = merge(&[shard(1), other.clone(), shard(3)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("does not belong to the same study")
            && stderr(&o).contains("seed: 99 here"),
        "{}",
        stderr(&o)
    );
    // A shard still running (journal, no results).
    std::fs::rename(shard(2).join("results.csv"), shard(2).join("journal.csv")).unwrap();
    // Named relative to the folder merge runs in, as a user types them.
    let o = bin()
        .args([
            "merge", "shard1", "shard2", "shard3", "--out", "m2", "--force",
        ])
        .current_dir(d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("shard 2/3 is incomplete (3 of 3 trials in its journal)"),
        "{err}"
    );
    // The command it prints completes that shard, run as printed in that folder; the merge
    // then equals the single run.
    let o = run_hint(&err, "finish it with ", d, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(shard(2).join("results.csv").exists());
    let o = merge(&[shard(1), shard(2), shard(3)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_folder(&single, &d.join("m2"));
}

#[test]
fn a_changed_study_is_not_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.3, 3);
    let out = dir.path().join("st");
    let o = sweep(&s, &out, &["--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Without --resume or --force an existing folder is refused.
    let o = sweep(&s, &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    // Another seed.
    let o = sweep(&s, &out, &["--resume", "--seed", "5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot resume")
            && stderr(&o).contains("seed: 20261213 here, 5 expected"),
        "{}",
        stderr(&o)
    );
    // An edited scenario.
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("high = 0.3", "high = 0.25");
    std::fs::write(&s, text).unwrap();
    let o = sweep(&s, &out, &["--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("scenario (SHA-256 of its text)"),
        "{}",
        stderr(&o)
    );
    // --force starts again.
    let o = sweep(&s, &out, &["--force", "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The rows of trial `k` in a study's `results.csv`, as text.
fn trial_rows(csv: &str, k: usize) -> String {
    csv.lines()
        .skip(1)
        .filter(|l| l.split(',').next() == Some(&k.to_string()))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The body of a replay's `trial.csv` (its header is the study's).
fn replay_rows(dir: &Path, study: &Path) -> String {
    let replay = std::fs::read_to_string(dir.join("trial.csv")).unwrap();
    let csv = std::fs::read_to_string(study.join("results.csv")).unwrap();
    let (header, body) = replay.split_once('\n').unwrap();
    assert_eq!(header, csv.lines().next().unwrap(), "the study's columns");
    body.to_owned()
}

#[test]
fn a_trial_replays_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.5, 6);
    let out = dir.path().join("st");
    let o = sweep(&s, &out, &["--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .filter(|r: &Vec<&str>| r[0] == "4")
        .collect();
    assert_eq!(rows.len(), 4);

    let replay = dir.path().join("replay");
    let o = run(&[
        "run",
        "--trial",
        "4",
        "--study",
        out.to_str().unwrap(),
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("trial 4 of robustness") && stderr(&o).contains("payload_kg = "),
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("the replay matches trial 4's rows"),
        "{}",
        stderr(&o)
    );
    // The trial's rows, as the study writes them: the study's own, byte for byte.
    assert_eq!(replay_rows(&replay, &out), trial_rows(&csv, 4));
    // The replay's results.csv (controller, joint, outcome, rms_rad, max_abs_rad, iae, ise,
    // itae, settling, measured rms, measured max, ...) holds the same numbers, as text.
    let replayed = std::fs::read_to_string(replay.join("results.csv")).unwrap();
    let replayed: Vec<Vec<&str>> = replayed
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(replayed.len(), 4 * 2);
    for r in &replayed {
        let row = rows.iter().find(|row| row[1] == r[0]).unwrap();
        let j = r[1];
        for (i, name) in [
            "rms_rad",
            "max_abs_rad",
            "iae_rad_s",
            "ise_rad2_s",
            "itae_rad_s2",
        ]
        .iter()
        .enumerate()
        {
            assert_eq!(
                r[3 + i],
                row[col(&format!("{name}_{j}"))],
                "{} joint {j} {name}",
                r[0]
            );
        }
    }
    // The trial's own scenario is written, and `compare` on it gives the same numbers.
    let again = dir.path().join("again");
    let o = run(&[
        "compare",
        replay.join("scenario.toml").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--no-figures",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(again.join("results.csv")).unwrap(),
        std::fs::read_to_string(replay.join("results.csv")).unwrap()
    );
    // One controller, and a trial beyond the study.
    let o = run(&[
        "run",
        "--trial",
        "4",
        "-c",
        "flc",
        "--study",
        out.to_str().unwrap(),
        "--no-files",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "run",
        "--trial",
        "6",
        "--study",
        out.to_str().unwrap(),
        "--no-files",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("trial 6 does not exist: the study has trials 0 to 5"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_trial_is_replayed_from_the_study_that_was_run_or_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = short_scenario(d, "s.toml", 0.3, 6);
    // Swept with 5 trials and another seed than the scenario's: a Latin hypercube's trial 2
    // depends on both.
    let out = d.join("st");
    let o = sweep(&s, &out, &["--no-figures", "--trials", "5", "--seed", "7"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let replay = d.join("replay");
    let o = run(&[
        "run",
        "--trial",
        "2",
        "--study",
        out.to_str().unwrap(),
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(replay_rows(&replay, &out), trial_rows(&csv, 2));
    // Without the study folder the trial count is ambiguous: refused, never another trial.
    let o = run(&["run", "--trial", "2", s.to_str().unwrap(), "--no-files"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("add --study DIR"), "{}", stderr(&o));
    // The same settings given by hand replay it too.
    let by_hand = d.join("by-hand");
    let o = run(&[
        "run",
        "--trial",
        "2",
        s.to_str().unwrap(),
        "--trials",
        "5",
        "--seed",
        "7",
        "--out",
        by_hand.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(replay_rows(&by_hand, &out), trial_rows(&csv, 2));
    // The scenario's own seed and count draw another trial 2: the check above can fail.
    let other = d.join("other");
    let o = run(&[
        "run",
        "--trial",
        "2",
        s.to_str().unwrap(),
        "--trials",
        "6",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(replay_rows(&other, &out), trial_rows(&csv, 2));
    // --study fixes trials and seed: giving them as well is refused.
    let o = run(&[
        "run",
        "--trial",
        "2",
        "--study",
        out.to_str().unwrap(),
        "--seed",
        "7",
        "--no-files",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A folder that is no study.
    let o = run(&["run", "--trial", "2", "--study", d.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a study folder"), "{}", stderr(&o));
    // A study in the default folder swept with another seed: --trials alone would draw
    // another trial than its trial 2; refused with the command that replays it, which works
    // as printed.
    let o = bin()
        .args(["sweep", "s.toml", "--seed", "7", "--no-figures"])
        .current_dir(d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bin()
        .args([
            "run",
            "--trial",
            "2",
            "s.toml",
            "--trials",
            "6",
            "--no-files",
        ])
        .current_dir(d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("swept with seed 7 and 6 trials"), "{err}");
    let o = run_hint(&err, "replay the study's: ", d, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the replay matches trial 2's rows"),
        "{}",
        stderr(&o)
    );
    // The scenario edited since the sweep: refused with the command that replays the study's
    // own copy, and that command works as printed.
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("high = 0.3", "high = 0.25");
    std::fs::write(&s, text).unwrap();
    let o = run(&[
        "run",
        "--trial",
        "2",
        s.to_str().unwrap(),
        "--study",
        out.to_str().unwrap(),
        "--no-files",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("is not the scenario of the study"), "{err}");
    // (Run in another folder: the replay above wrote the default output folder here.)
    let elsewhere = d.join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    let o = run_hint(&err, "replay with the study's own copy: ", &elsewhere, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the replay matches trial 2's rows"),
        "{}",
        stderr(&o)
    );
    // Without SCENARIO the study's copy is used even though the file has changed.
    let again = d.join("again");
    let o = run(&[
        "run",
        "--trial",
        "2",
        "--study",
        out.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(replay_rows(&again, &out), trial_rows(&csv, 2));
}

#[test]
fn distributions_that_can_draw_invalid_values_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.3, 4);
    let text = std::fs::read_to_string(&s).unwrap();
    let bad = text.clone()
        + "\n[[study.param]]\nkey = \"robot.mass[1]\"\ndist = \"normal\"\nmean = 0.096\nsd = 0.05\n";
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, bad).unwrap();
    let o = sweep(&p, &dir.path().join("x"), &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("study.param[10] (robot.mass[1]): normal(mean 0.096, sd 0.05) can draw")
            && e.contains("robot.mass[1]")
            && e.contains("low/high truncate"),
        "{e}"
    );
    assert!(
        !dir.path().join("x").exists(),
        "nothing written for a refused study"
    );
    // Truncated at a positive mass, it runs.
    let good = text
        + "\n[[study.param]]\nkey = \"robot.mass[1]\"\ndist = \"normal\"\nmean = 0.096\nsd = 0.05\nlow = 0.01\n";
    std::fs::write(&p, good).unwrap();
    let o = sweep(&p, &dir.path().join("y"), &["--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A key that leads nowhere names the parameter.
    let typo = std::fs::read_to_string(&s)
        .unwrap()
        .replace("rig.all.gear.backlash_deg", "rig.all.gears.backlash_deg");
    std::fs::write(&p, typo).unwrap();
    let o = sweep(&p, &dir.path().join("z"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("study.param[6].key = \"rig.all.gears.backlash_deg\""),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_trial_whose_draws_combine_into_an_invalid_scenario_is_named() {
    // Each range is valid with the other parameter nominal (Coulomb 0.10 N m, static 0.12),
    // but a Coulomb friction above the static one is not: the trial is refused before any
    // run, with its number, its draws and the rule.
    let dir = tempfile::tempdir().unwrap();
    let s = short_scenario(dir.path(), "s.toml", 0.3, 40);
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("sampling = \"lhs\"", "sampling = \"random\"")
        + "\n[[study.param]]\nkey = \"rig.joint[0].friction.coulomb\"\nname = \"coulomb\"\ndist = \"uniform\"\nlow = 0.02\nhigh = 0.12\n\
           \n[[study.param]]\nkey = \"rig.joint[0].friction.static\"\nname = \"static\"\ndist = \"uniform\"\nlow = 0.1\nhigh = 0.3\n";
    // The study's own friction factor would scale these; drop it for this test.
    let text = text.replacen(
        "apply = \"scale\"\ndist = \"uniform\"\nlow = 0.5\nhigh = 2.0\n",
        "apply = \"scale\"\ndist = \"uniform\"\nlow = 1.0\nhigh = 1.0000001\n",
        1,
    );
    std::fs::write(&s, text).unwrap();
    let out = dir.path().join("x");
    let o = sweep(&s, &out, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("is invalid") && e.contains("coulomb = ") && e.contains("static = "),
        "{e}"
    );
    assert!(
        e.contains("rig.joint[0].friction.static") && e.contains("at least the Coulomb friction"),
        "{e}"
    );
    assert!(!out.exists(), "nothing written for a refused study");
}
