//! The study's four-trial lockstep (`Study::run_group`, the twins' periods integrated in AVX2
//! lanes) gives every trial the results it has when it runs alone (`Study::run_trial`), to
//! the bit: for every controller, in full and partial groups, for trials that end early, and
//! through the parallel runner for any thread count.

use std::path::Path;

use fuzzytrack::hardware::twin_lanes::TwinLanes;
use fuzzytrack::numeric::lanes::has_avx2;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::Outcome;
use fuzzytrack::study::{Study, StudyOptions, TrialResult, results, run};

/// `scenarios/robustness.toml` with its runs shortened to 3 s and `edit` applied to its text.
fn study(edit: impl Fn(String) -> String) -> Study {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/robustness.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replacen(
        "duration = 10.0             # [s] [paper]",
        "duration = 3.0 #",
        1,
    );
    assert!(text.contains("duration = 3.0 #"));
    let scenario = Scenario::from_toml_in(&edit(text), "robustness", path.parent()).unwrap();
    Study::new(&scenario, path.parent(), StudyOptions::default()).unwrap()
}

/// A trial's rows (every measure in its shortest round-trip text, so equal text is equal bits)
/// and outcomes.
fn text(study: &Study, r: &TrialResult) -> (String, Vec<Outcome>) {
    let outcomes = r.runs.iter().map(|run| run.outcome).collect();
    (results::rows(study, r), outcomes)
}

fn assert_groups_match_alone(study: &Study, groups: &[&[usize]]) -> Vec<Outcome> {
    let mut outcomes = Vec::new();
    for group in groups {
        let together = study.run_group(group, None).unwrap().unwrap();
        assert_eq!(together.len(), group.len());
        for (&k, r) in group.iter().zip(&together) {
            assert_eq!(r.draws.trial, k);
            let alone = study.run_trial(k).unwrap();
            assert_eq!(
                text(study, r),
                text(study, &alone),
                "trial {k} in group {group:?}"
            );
            outcomes.extend(r.runs.iter().map(|run| run.outcome));
        }
    }
    outcomes
}

#[test]
fn the_robustness_trials_in_lanes_are_the_trials_alone() {
    let study = study(|t| t);
    // The group's twins do share lanes on this machine (when it has AVX2).
    let sims: Vec<_> = (0..4)
        .map(|k| study.trial_scenario(k).unwrap().1.simulation())
        .collect();
    let twins: Vec<_> = sims.iter().map(|s| s.twin()).collect();
    assert_eq!(TwinLanes::new(&twins).vectorised(), has_avx2());
    // Full groups, partial groups (3, 2, 1 trials) and trials out of order.
    let outcomes = assert_groups_match_alone(
        &study,
        &[
            &[0, 1, 2, 3],
            &[4, 5, 6, 7],
            &[8, 9, 10],
            &[13, 11],
            &[12],
            &[1999, 20, 1000, 7],
        ],
    );
    assert_eq!(outcomes.len(), 18 * 4);
}

#[test]
fn trials_that_end_early_leave_their_group_and_the_others_go_on() {
    // A runaway limit of 0.25 rad (14 deg): trials drawn to start beyond it end in their first
    // period, others when their transient overshoots it, the rest complete.
    let study = study(|t| t.replacen("runaway_position = 10.0", "runaway_position = 0.25", 1));
    let outcomes = assert_groups_match_alone(
        &study,
        &[&[0, 1, 2, 3], &[4, 5, 6, 7], &[8, 9, 10, 11], &[12, 13, 14]],
    );
    let ended = outcomes.iter().filter(|o| !o.is_completed()).count();
    assert!(
        ended > 4 && ended < outcomes.len() - 4,
        "{ended} of {} runs ended early",
        outcomes.len()
    );
    let times: Vec<f64> = outcomes.iter().filter_map(Outcome::time).collect();
    assert!(
        times.iter().any(|&t| t < 0.01) && times.iter().any(|&t| t > 0.1),
        "early ends at {times:?}"
    );
}

#[test]
fn the_parallel_runner_gives_the_trials_alone_for_any_thread_count() {
    let study = study(|t| t);
    // Nine trials: two groups of four and one of one, per thread count.
    let trials: Vec<usize> = (0..9).collect();
    let alone: Vec<_> = trials
        .iter()
        .map(|&k| text(&study, &study.run_trial(k).unwrap()))
        .collect();
    for threads in [1, 2] {
        let mut got = Vec::new();
        run::execute(&study, &trials, threads, |r| {
            got.push((r.draws.trial, text(&study, &r)));
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
        got.sort_by_key(|g| g.0);
        let got: Vec<_> = got.into_iter().map(|g| g.1).collect();
        assert!(got == alone, "{threads} threads");
    }
}
