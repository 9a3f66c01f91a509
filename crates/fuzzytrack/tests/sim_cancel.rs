//! `Simulation::run_until`: a cancellation flag read every `CANCEL_POLL_PERIODS` periods. Left
//! unset it changes nothing, to the bit; set, the run ends as `Outcome::Stopped` at the first
//! poll after it, with the log of every period before.

use std::sync::atomic::{AtomicBool, Ordering};

use fuzzytrack::control::{ControlInput, Controller};
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{CANCEL_POLL_PERIODS, Channel, Log, Outcome, StopReason};

/// The first `rows` rows of `a` and `b` are equal to the bit, every channel and internal.
fn assert_same_rows(a: &Log, b: &Log, rows: usize, what: &str) {
    assert!(
        a.len() >= rows && b.len() >= rows,
        "{what}: {} / {} rows",
        a.len(),
        b.len()
    );
    let bits = |x: &[f64]| x[..rows].iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a.time()), bits(b.time()), "{what}: time");
    for ch in Channel::ALL {
        for j in 0..a.dof() {
            assert_eq!(
                bits(a.series(ch, j)),
                bits(b.series(ch, j)),
                "{what}: {} of joint {}",
                ch.name(),
                j + 1
            );
        }
    }
    assert_eq!(a.internal_names(), b.internal_names(), "{what}");
    for k in 0..a.internal_names().len() {
        for j in 0..a.dof() {
            assert_eq!(
                bits(a.internal(k, j)),
                bits(b.internal(k, j)),
                "{what}: internal {k}"
            );
        }
    }
}

#[test]
fn an_unset_flag_changes_nothing() {
    let s = Scenario::paper();
    let never = AtomicBool::new(false);
    for mut c in s.build_controllers() {
        let mut plain = s.simulation();
        let expected = plain.run(c.as_mut()).unwrap();
        let mut watched = s.simulation();
        let outcome = watched.run_until(c.as_mut(), &never).unwrap();
        assert_eq!(outcome, expected, "{}", c.name());
        assert_eq!(watched.log().len(), plain.log().len(), "{}", c.name());
        assert_same_rows(plain.log(), watched.log(), plain.log().len(), c.name());
        assert_eq!(watched.state(), plain.state(), "{}: final state", c.name());
    }
}

#[test]
fn a_set_flag_stops_the_run_at_the_first_poll_with_the_log_so_far() {
    let s = Scenario::paper();
    let period = s.sim.period;
    let polls = CANCEL_POLL_PERIODS as usize;
    assert!(
        s.sim.samples() > polls,
        "the run must be longer than one poll"
    );
    let cancelled = AtomicBool::new(true);
    let mut c = s.controller("FLC").unwrap().build().unwrap();
    let mut full = s.simulation();
    full.run(c.as_mut()).unwrap();
    let mut sim = s.simulation();
    let outcome = sim.run_until(c.as_mut(), &cancelled).unwrap();
    let Outcome::Stopped { time, reason } = outcome else {
        panic!("expected a stop, got {outcome}");
    };
    assert_eq!(reason, StopReason::Cancelled);
    assert!(
        (time - polls as f64 * period).abs() < 1e-12,
        "stopped at {time}"
    );
    assert_eq!(sim.log().len(), polls);
    assert_same_rows(full.log(), sim.log(), polls, "FLC");
    assert_eq!(outcome.status(), "stopped");
    assert_eq!(
        outcome.to_string(),
        format!("stopped at t = {time:.4} s: cancelled")
    );
}

/// A controller that sets the flag at the period of time `at` [s], as a watcher thread would.
struct CancelAt<'a> {
    inner: Box<dyn Controller>,
    cancel: &'a AtomicBool,
    at: f64,
}

impl Controller for CancelAt<'_> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]) {
        if input.t >= self.at {
            self.cancel.store(true, Ordering::Relaxed);
        }
        self.inner.update(input, command);
    }
}

#[test]
fn a_flag_set_during_the_run_stops_it_at_the_next_poll() {
    let s = Scenario::paper();
    let period = s.sim.period;
    let cancel = AtomicBool::new(false);
    // Set during period 5000; the next poll is after period 5 * 1024 = 5120.
    let mut c = CancelAt {
        inner: s.controller("PD").unwrap().build().unwrap(),
        cancel: &cancel,
        at: 4999.5 * period,
    };
    let mut sim = s.simulation();
    let outcome = sim.run_until(&mut c, &cancel).unwrap();
    let stop = 5 * CANCEL_POLL_PERIODS as usize;
    assert_eq!(
        outcome,
        Outcome::Stopped {
            time: stop as f64 * period,
            reason: StopReason::Cancelled
        }
    );
    assert_eq!(sim.log().len(), stop);
}

/// The robustness study with `trials` trials of `duration` [s].
fn study(trials: usize, duration: f64) -> fuzzytrack::study::Study {
    let text = include_str!("../../../scenarios/robustness.toml")
        .replace(
            "duration = 10.0             # [s] [paper] 0 -> 45 deg in 10 s",
            &format!("duration = {duration:?}"),
        )
        .replace("window_start = 2.0", "window_start = 0.5")
        .replace("trials = 2000", &format!("trials = {trials}"));
    let s = Scenario::from_toml(&text, "test").unwrap();
    fuzzytrack::study::Study::new(&s, None, fuzzytrack::study::StudyOptions::default()).unwrap()
}

#[test]
fn a_trial_is_the_same_unless_cancelled_and_abandoned_when_cancelled() {
    use fuzzytrack::study::results::rows;
    let st = study(2, 2.0);
    for k in 0..st.trials {
        let plain = st.run_trial(k).unwrap();
        let watched = st
            .run_trial_until(k, &AtomicBool::new(false))
            .unwrap()
            .unwrap();
        assert_eq!(rows(&st, &watched), rows(&st, &plain), "trial {k}");
        assert!(
            st.run_trial_until(k, &AtomicBool::new(true))
                .unwrap()
                .is_none()
        );
    }
}

#[test]
fn a_cancelled_study_stops_handing_over_trials() {
    use fuzzytrack::study::run;
    let count = |st: &fuzzytrack::study::Study, cancel: &AtomicBool, after: usize| {
        let trials: Vec<usize> = (0..st.trials).collect();
        let mut seen = 0;
        run::execute_until(st, &trials, 1, cancel, |_| {
            seen += 1;
            if seen == after {
                cancel.store(true, Ordering::Relaxed);
            }
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
        seen
    };
    let short = study(4, 2.0);
    assert_eq!(count(&short, &AtomicBool::new(false), 0), 4, "uncancelled");
    assert_eq!(
        count(&short, &AtomicBool::new(true), 0),
        0,
        "cancelled before"
    );
    // Cancelled by the sink after the first trial: the trials in flight stop within 1024 of
    // their 20000 periods, far sooner than the rest of the study could run. (The runner takes
    // trials four at a time, in lockstep: the first four are handed over together, the next
    // four are in flight when the flag is set, the last four never start.)
    let long = study(12, 20.0);
    let seen = count(&long, &AtomicBool::new(false), 1);
    assert!(seen < long.trials, "{seen} trials handed over");
}
