//! The simulation log: the channel names (the README's time-series column stems, in its
//! order), its length and emptiness, and the controller's internal signals, each series the
//! one the controller wrote for that signal and joint; and when a run ended.

use fuzzytrack::control::{ControlInput, Controller};
use fuzzytrack::model::Planar2;
use fuzzytrack::rig::RigParams;
use fuzzytrack::sim::{
    Channel, DivergenceCause, InitialState, Outcome, SimConfig, Simulation, StopReason,
};
use fuzzytrack::trajectory::{JointTrajectory, Trajectory};

/// Commands nothing; reports two internal signals per joint: `count`, the number of updates
/// so far, and `tag`, `10 + joint`.
struct Tagged(f64);

impl Controller for Tagged {
    fn name(&self) -> &str {
        "tagged"
    }
    fn dof(&self) -> usize {
        2
    }
    fn reset(&mut self) {
        self.0 = 0.0;
    }
    fn update(&mut self, _: &ControlInput<'_>, command: &mut [f64]) {
        command.fill(0.0);
        self.0 += 1.0;
    }
    fn internal_names(&self) -> &'static [&'static str] {
        &["count", "tag"]
    }
    fn internals(&self, out: &mut [f64]) {
        for i in 0..2 {
            out[i] = self.0;
            out[2 + i] = 10.0 + i as f64;
        }
    }
}

#[test]
fn channel_names_are_the_readmes_column_stems() {
    let names: Vec<&str> = Channel::ALL.iter().map(|c| c.name()).collect();
    assert_eq!(
        names,
        [
            "q_ref", "qd_ref", "qdd_ref", "q", "qd", "q_meas", "qd_est", "e", "ed", "command",
            "dac", "drive", "current"
        ]
    );
}

#[test]
fn the_log_holds_every_sample_and_each_internal_signal_per_joint() {
    let config = SimConfig {
        duration: 0.02,
        ..SimConfig::paper()
    };
    let samples = (config.duration / config.period).round() as usize;
    let mut s = Simulation::new(
        Planar2::paper(),
        RigParams::paper().idealised(),
        Trajectory::new(vec![JointTrajectory::Constant(0.0); 2]).unwrap(),
        InitialState {
            q: vec![0.0, 0.0],
            qd: vec![0.0, 0.0],
        },
        config,
    )
    .unwrap();
    assert!(s.log().is_empty());
    assert_eq!(s.log().len(), 0);
    s.run(&mut Tagged(0.0)).unwrap();
    let log = s.log();
    assert!(!log.is_empty());
    assert_eq!(log.len(), samples);
    assert_eq!(log.internal_names(), ["count", "tag"]);
    for j in 0..2 {
        let count: Vec<f64> = (1..=samples).map(|k| k as f64).collect();
        assert_eq!(log.internal(0, j), count.as_slice(), "count, joint {j}");
        assert!(
            log.internal(1, j).iter().all(|&v| v == 10.0 + j as f64),
            "tag, joint {j}"
        );
        assert_eq!(log.internal_by_name("tag", j), Some(log.internal(1, j)));
    }
    assert_eq!(log.internal_by_name("nothing", 0), None);
}

#[test]
fn an_outcome_says_when_the_run_ended_early() {
    assert_eq!(Outcome::Completed.time(), None);
    let diverged = Outcome::Diverged {
        time: 1.25,
        joint: 1,
        cause: DivergenceCause::SingularMassMatrix,
    };
    assert_eq!(diverged.time(), Some(1.25));
    let stopped = Outcome::Stopped {
        time: 0.5,
        reason: StopReason::Cancelled,
    };
    assert_eq!(stopped.time(), Some(0.5));
    // The joint concerned: that of a divergence, none for a completed or stopped run.
    assert_eq!(diverged.joint(), Some(1));
    assert_eq!(Outcome::Completed.joint(), None);
    assert_eq!(stopped.joint(), None);
}

/// A run is limited to 1e8 samples: exactly 1e8 is allowed, one more is refused (checked
/// before anything is allocated).
#[test]
fn a_run_of_1e8_samples_is_the_longest_allowed() {
    let at = |duration: f64| SimConfig {
        duration,
        period: 1e-3,
        ..SimConfig::paper()
    };
    assert_eq!(at(1e5).samples(), 100_000_000);
    assert!(at(1e5).validate().is_ok());
    assert_eq!(at(1e5 + 1e-3).samples(), 100_000_001);
    let e = at(1e5 + 1e-3).validate().unwrap_err();
    assert_eq!(e.key, "duration");
}
