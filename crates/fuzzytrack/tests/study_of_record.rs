//! The robustness study of record, `docs/results/robustness/lhs/`, pinned to the code: every
//! kernel of the twin (the friction's `exp` and `tanh`, the arm's `sin_cos`, the RK4 stages,
//! the sensors, the controllers, the measures) and the study's path from a trial number to its
//! row of `results.csv`.
//!
//! - The committed `results.csv` (2 000 trials x 4 controllers, one row each) summarises to
//!   the committed `summary.json` and `summary.md`, byte for byte: the rows are the study's.
//! - A slice of its trials, run again now, gives the committed rows byte for byte (every
//!   number is written in its shortest round-trip form, so the text is the bits). A change of
//!   the last bit of any kernel moves some measure of some trial, and fails here.
//!
//! Regenerate the record (after a change that is meant to move results, with its reason) with
//! `fuzzytrack sweep scenarios/robustness.toml --out docs/results/robustness/lhs --force`.

use std::path::{Path, PathBuf};

use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::results::{self, Blocks};
use fuzzytrack::study::{Study, StudyOptions, summary};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn record() -> PathBuf {
    repo().join("docs/results/robustness/lhs")
}

/// The study as `fuzzytrack sweep scenarios/robustness.toml` sets it up (the file's own trial
/// count and seed), checked to be the one the record was made from.
fn study() -> Study {
    let path = repo().join("scenarios/robustness.toml");
    let scenario = Scenario::load(&path).expect("the built-in robustness scenario loads");
    let study = Study::new(&scenario, path.parent(), StudyOptions::default()).expect("a study");
    let manifest = std::fs::read_to_string(record().join(results::MANIFEST)).unwrap();
    assert!(
        manifest.contains(&format!("scenario_sha256 = \"{}\"", study.source_sha256)),
        "scenarios/robustness.toml is not the scenario of the record: regenerate the record"
    );
    assert_eq!(study.trials, 2000);
    study
}

fn committed_blocks(study: &Study) -> Blocks {
    let text = std::fs::read_to_string(record().join(results::RESULTS)).unwrap();
    let layout = study.layout();
    let rows = text
        .strip_prefix(layout.header().as_str())
        .expect("results.csv starts with the study's header");
    Blocks::parse(rows, &layout, true).expect("results.csv is complete")
}

#[test]
fn the_committed_rows_summarise_to_the_committed_summary() {
    let study = study();
    let blocks = committed_blocks(&study);
    assert_eq!(blocks.trials.len(), 2000);
    assert_eq!(blocks.trials.keys().copied().collect::<Vec<_>>(), {
        (0..2000).collect::<Vec<usize>>()
    });
    let s = summary::summarise(&study, &blocks);
    let json = serde_json::to_string_pretty(&s).unwrap() + "\n";
    let want_json = std::fs::read_to_string(record().join("summary.json")).unwrap();
    assert!(json == want_json, "summary.json differs");
    let want_md = std::fs::read_to_string(record().join("summary.md")).unwrap();
    assert_eq!(s.to_markdown(), want_md);
}

/// Trials run again: the first 16, and the first 8 after them in which some controller's run
/// ends early or fails the study's criterion (found in the record, so that the slice keeps
/// runs far from the nominal loop).
#[test]
fn a_slice_of_trials_run_again_gives_the_committed_rows() {
    let study = study();
    let blocks = committed_blocks(&study);
    // The columns `outcome, diverged_at_s, cause, failed` end just before the measures.
    let outcome_column = study.layout().metrics_start() - 4;
    let mut slice: Vec<usize> = (0..16).collect();
    slice.extend(
        blocks
            .trials
            .iter()
            .filter(|(_, rows)| {
                rows.lines().any(|r| {
                    let f: Vec<&str> = r.split(',').collect();
                    f[outcome_column] != "completed" || f[outcome_column + 3] == "1"
                })
            })
            .map(|(&k, _)| k)
            .filter(|k| *k >= 16)
            .take(8),
    );
    let mut differ = Vec::new();
    for &k in &slice {
        let result = study.run_trial(k).expect("the trial runs");
        let rows = results::rows(&study, &result);
        if rows != blocks.trials[&k] {
            differ.push(format!(
                "trial {k}:\n  now:       {}\n  committed: {}",
                rows.trim_end().replace('\n', "\n             "),
                blocks.trials[&k]
                    .trim_end()
                    .replace('\n', "\n             ")
            ));
        }
    }
    assert!(
        differ.is_empty(),
        "{} of {} trials differ from docs/results/robustness/lhs/results.csv:\n{}",
        differ.len(),
        slice.len(),
        differ.join("\n")
    );
}
