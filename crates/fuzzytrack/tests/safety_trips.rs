//! Each trip of the safety supervisor, checked against an independent scan of an unsupervised
//! run's log (the supervisor changes nothing until it trips, so it must trip at the first
//! sample the scan finds beyond the limit), or against a fault injected at a known period.
//! On a trip the run ends with the cause, time and joint; the log is kept up to and including
//! the tripping period, whose command is the safe one. Clamping the command is the same as a
//! controller that clamps its own output.

mod hardware_common;

use fuzzytrack::control::{ControlInput, Controller};
use fuzzytrack::hardware::Twin;
use fuzzytrack::model::Robot;
use fuzzytrack::safety::{CommandViolation, SafeCommand, SafetyConfig, TripCause};
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, Log, Outcome};
use hardware_common::{Faulty, Misbehaviour};

const T: f64 = 1e-3;

/// The paper's experiment with one controller, unsupervised and supervised by `safety`.
fn runs(controller: &str, safety: SafetyConfig) -> (Log, Outcome, Log) {
    let s = Scenario::paper();
    let c = s.controller(controller).unwrap();
    let mut free = s.simulation();
    assert!(
        free.run(c.build().unwrap().as_mut())
            .unwrap()
            .is_completed()
    );
    let mut supervised = s.simulation().with_safety(safety).unwrap();
    let outcome = supervised.run(c.build().unwrap().as_mut()).unwrap();
    (free.log().clone(), outcome, supervised.log().clone())
}

/// The first sample `k` at which `beyond(k, joint)` holds, over both joints.
fn first(log: &Log, beyond: impl Fn(usize, usize) -> bool) -> (usize, usize) {
    (0..log.len())
        .find_map(|k| (0..log.dof()).find(|&i| beyond(k, i)).map(|i| (k, i)))
        .expect("the unsupervised run goes beyond the limit")
}

/// The supervised log equals the unsupervised one before sample `k`, has `k + 1` rows, and
/// row `k` carries the safe command `safe`.
fn kept_until(free: &Log, supervised: &Log, k: usize, safe: &[f64]) {
    assert_eq!(supervised.len(), k + 1, "rows up to and including the trip");
    for ch in Channel::ALL {
        for i in 0..free.dof() {
            assert_eq!(
                &supervised.series(ch, i)[..k],
                &free.series(ch, i)[..k],
                "{} joint {i}",
                ch.name()
            );
        }
    }
    for (i, u) in safe.iter().enumerate() {
        assert_eq!(supervised.series(Channel::Command, i)[k], *u);
    }
}

fn tripped(outcome: Outcome) -> (f64, usize, TripCause) {
    match outcome {
        Outcome::Tripped { time, joint, cause } => (time, joint, cause),
        other => panic!("expected a trip, got {other}"),
    }
}

#[test]
fn position_limit_trips_at_the_first_measured_sample_beyond_it() {
    let max = 20f64.to_radians();
    let safety = SafetyConfig {
        position_max: Some(vec![max, max]),
        ..SafetyConfig::default()
    };
    let (free, outcome, log) = runs("FLC", safety);
    let (k, joint) = first(&free, |k, i| free.series(Channel::QMeas, i)[k] > max);
    let (time, j, cause) = tripped(outcome);
    assert_eq!((time, j), (free.time()[k], joint));
    let TripCause::PositionLimit { q, max: m, .. } = cause else {
        panic!("{cause}");
    };
    assert_eq!((q, m), (free.series(Channel::QMeas, joint)[k], max));
    kept_until(&free, &log, k, &[0.0, 0.0]);
    // The zero command reached the DAC.
    assert_eq!(log.series(Channel::Dac, joint)[k], 0.0);
}

#[test]
fn a_start_outside_the_limits_trips_at_once() {
    // Joint 2 starts at -10 degrees.
    let safety = SafetyConfig {
        position_min: Some(vec![-90f64.to_radians(), -5f64.to_radians()]),
        ..SafetyConfig::default()
    };
    let (free, outcome, log) = runs("PD", safety);
    let (time, joint, cause) = tripped(outcome);
    assert_eq!((time, joint), (0.0, 1));
    assert!(matches!(cause, TripCause::PositionLimit { .. }));
    kept_until(&free, &log, 0, &[0.0, 0.0]);
}

#[test]
fn velocity_limit_trips_at_the_first_estimate_beyond_it() {
    let limit = 30f64.to_radians();
    let safety = SafetyConfig {
        velocity_max: Some(vec![limit, limit]),
        ..SafetyConfig::default()
    };
    let (free, outcome, log) = runs("CTC", safety);
    let (k, joint) = first(&free, |k, i| {
        free.series(Channel::QdEst, i)[k].abs() > limit
    });
    let (time, j, cause) = tripped(outcome);
    assert_eq!((time, j), (free.time()[k], joint));
    assert!(matches!(cause, TripCause::VelocityLimit { .. }));
    kept_until(&free, &log, k, &[0.0, 0.0]);
}

#[test]
fn tracking_error_trips_at_the_first_sample_beyond_it() {
    // Both joints start 10 degrees off; the CTC's relay throws joint 2 further off in its
    // transient.
    let limit = 12f64.to_radians();
    let safety = SafetyConfig {
        tracking_error_max: Some(vec![20f64.to_radians(), limit]),
        ..SafetyConfig::default()
    };
    let (free, outcome, log) = runs("CTC", safety);
    let e =
        |k: usize, i: usize| free.series(Channel::QRef, i)[k] - free.series(Channel::QMeas, i)[k];
    let (k, joint) = first(&free, |k, i| e(k, i).abs() > [20f64.to_radians(), limit][i]);
    assert!(k > 0, "not at the start: the initial error is 10 degrees");
    let (time, j, cause) = tripped(outcome);
    assert_eq!((time, j), (free.time()[k], joint));
    assert_eq!(
        cause,
        TripCause::TrackingError {
            e: e(k, joint),
            limit
        }
    );
    kept_until(&free, &log, k, &[0.0, 0.0]);
}

#[test]
fn command_limit_trips_when_asked_to() {
    let limit = 4.0;
    let safety = SafetyConfig {
        command_max: Some(vec![limit, limit]),
        command_violation: CommandViolation::Trip,
        ..SafetyConfig::default()
    };
    let (free, outcome, log) = runs("FLC", safety);
    let (k, joint) = first(&free, |k, i| {
        free.series(Channel::Command, i)[k].abs() > limit
    });
    let (time, j, cause) = tripped(outcome);
    assert_eq!((time, j), (free.time()[k], joint));
    assert_eq!(
        cause,
        TripCause::CommandLimit {
            u: free.series(Channel::Command, joint)[k],
            limit
        }
    );
    kept_until(&free, &log, k, &[0.0, 0.0]);
}

#[test]
fn command_slew_trips_at_the_first_step_faster_than_allowed() {
    // The drive starts at 0 V: the first command is a step from 0.
    let limit = 500.0;
    let safety = SafetyConfig {
        command_slew_max: Some(vec![limit, limit]),
        command_violation: CommandViolation::Trip,
        ..SafetyConfig::default()
    };
    let (free, outcome, log) = runs("SMC", safety);
    let u = |k: usize, i: usize| free.series(Channel::Command, i)[k];
    let (k, joint) = first(&free, |k, i| {
        let previous = if k == 0 { 0.0 } else { u(k - 1, i) };
        ((u(k, i) - previous) / T).abs() > limit
    });
    let (time, j, cause) = tripped(outcome);
    assert_eq!((time, j), (free.time()[k], joint));
    assert!(matches!(cause, TripCause::CommandSlew { .. }));
    kept_until(&free, &log, k, &[0.0, 0.0]);
}

/// A controller whose output is limited by hand: in slew first, then in magnitude.
struct Limited<C> {
    inner: C,
    max: f64,
    slew: f64,
    last: Vec<f64>,
}

impl<C: Controller> Controller for Limited<C> {
    fn name(&self) -> &str {
        "limited"
    }
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.last.fill(0.0);
    }
    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]) {
        self.inner.update(input, command);
        for (u, last) in command.iter_mut().zip(&mut self.last) {
            let step = self.slew * input.dt;
            *u = u
                .clamp(*last - step, *last + step)
                .clamp(-self.max, self.max);
            *last = *u;
        }
    }
    fn internal_names(&self) -> &'static [&'static str] {
        self.inner.internal_names()
    }
    fn internals(&self, out: &mut [f64]) {
        self.inner.internals(out);
    }
}

#[test]
fn clamping_is_a_controller_that_limits_its_own_output() {
    let s = Scenario::paper();
    let (max, slew) = (3.0, 2000.0);
    for name in ["PD", "FLC", "SMC"] {
        let c = s.controller(name).unwrap();
        let mut by_hand = s.simulation();
        let mut limited = Limited {
            inner: c.build().unwrap(),
            max,
            slew,
            last: vec![0.0; 2],
        };
        let expected = by_hand.run(&mut limited).unwrap();
        let safety = SafetyConfig {
            command_max: Some(vec![max, max]),
            command_slew_max: Some(vec![slew, slew]),
            ..SafetyConfig::default()
        };
        let mut supervised = s.simulation().with_safety(safety).unwrap();
        let outcome = supervised.run(c.build().unwrap().as_mut()).unwrap();
        assert_eq!(outcome, expected, "{name}");
        assert!(outcome.is_completed());
        for ch in Channel::ALL {
            for i in 0..2 {
                assert_eq!(
                    supervised.log().series(ch, i),
                    by_hand.log().series(ch, i),
                    "{name} {}",
                    ch.name()
                );
            }
        }
        assert!(
            supervised.control_loop().supervisor().clamped() > 0,
            "{name} needed clamping"
        );
        let peak = supervised
            .log()
            .series(Channel::Command, 0)
            .iter()
            .fold(0f64, |m, u| m.max(u.abs()));
        assert!(peak <= max);
    }
}

/// The paper's FLC under `safety` on a twin that misbehaves from period `from` on.
fn faulty(
    safety: SafetyConfig,
    what: Misbehaviour,
    from: u64,
) -> (Outcome, Log, Faulty<Twin<Robot>>) {
    let mut s = Scenario::paper();
    s.safety = safety;
    hardware_common::faulty_run(&s, "FLC", what, from)
}

#[test]
fn a_reading_outside_the_sensor_range_trips_on_the_sample_it_appears() {
    // The potentiometer's 300 degrees span +-150 degrees; a wire off reads past it.
    let range = 150f64.to_radians();
    let safety = SafetyConfig {
        sensor_min: Some(vec![-range; 2]),
        sensor_max: Some(vec![range; 2]),
        ..SafetyConfig::default()
    };
    let (outcome, log, hw) = faulty(
        safety,
        Misbehaviour::Reads {
            joint: 1,
            value: 3.0,
        },
        4000,
    );
    let (time, joint, cause) = tripped(outcome);
    assert_eq!((time, joint), (4.0, 1));
    assert_eq!(
        cause,
        TripCause::SensorRange {
            q: 3.0,
            min: -range,
            max: range
        }
    );
    assert_eq!(log.len(), 4001);
    assert_eq!(hw.deactivated_with.as_deref(), Some(&[0.0, 0.0][..]));
}

#[test]
fn an_impossible_jump_trips_on_the_sample_it_appears() {
    let limit = 5f64.to_radians();
    let safety = SafetyConfig {
        sensor_jump_max: Some(vec![limit; 2]),
        ..SafetyConfig::default()
    };
    let by = 10f64.to_radians();
    let (outcome, log, _) = faulty(safety, Misbehaviour::Offset { joint: 0, by }, 3000);
    let (time, joint, cause) = tripped(outcome);
    assert_eq!((time, joint), (3.0, 0));
    let TripCause::SensorJump { jump, .. } = cause else {
        panic!("{cause}");
    };
    // The jump is the offset plus one period of motion.
    assert!((jump - by).abs() < 1e-3, "{jump}");
    assert_eq!(log.len(), 3001);
}

#[test]
fn a_stuck_sensor_trips_after_its_count_of_driven_samples() {
    let (periods, u_min) = (50, 0.5);
    let safety = SafetyConfig {
        stuck_periods: Some(periods),
        stuck_command: Some(vec![u_min; 2]),
        ..SafetyConfig::default()
    };
    let (outcome, log, _) = faulty(safety, Misbehaviour::Stuck { joint: 0 }, 2000);
    // Frozen from sample 2000: samples 2001.. equal their predecessor; the 50th such is 2050.
    let (time, joint, cause) = tripped(outcome);
    assert_eq!(joint, 0);
    assert_eq!(cause, TripCause::SensorStuck { periods });
    assert!((time - 2.050).abs() < 1e-12, "{time}");
    // The condition held: the motor was driven over the stuck samples.
    let u = log.series(Channel::Command, 0);
    assert!(u[2000..2050].iter().all(|u| u.abs() >= u_min));
}

#[test]
fn a_reading_that_only_rests_while_the_motor_is_idle_is_not_stuck() {
    // The same frozen reading with a command threshold the FLC never reaches: no trip.
    let safety = SafetyConfig {
        stuck_periods: Some(50),
        stuck_command: Some(vec![1e3; 2]),
        ..SafetyConfig::default()
    };
    let (outcome, _, _) = faulty(safety, Misbehaviour::Stuck { joint: 0 }, 2000);
    assert!(outcome.is_completed(), "{outcome}");
}

#[test]
fn the_watchdog_trips_after_its_count_of_stale_periods() {
    let safety = SafetyConfig {
        watchdog_periods: Some(5),
        ..SafetyConfig::default()
    };
    let (outcome, log, hw) = faulty(safety, Misbehaviour::Silent, 100);
    // Stale periods 100..=104 are tolerated; the sixth, period 105, trips.
    assert_eq!(
        outcome,
        Outcome::Tripped {
            time: 0.105,
            joint: 0,
            cause: TripCause::Watchdog { periods: 6 }
        }
    );
    assert_eq!(log.len(), 100);
    assert_eq!(hw.writes, 100);
    assert_eq!(hw.deactivated_with.as_deref(), Some(&[0.0, 0.0][..]));
}

#[test]
fn hold_sends_the_last_command_again() {
    let max = 20f64.to_radians();
    let safety = SafetyConfig {
        safe_command: SafeCommand::Hold,
        position_max: Some(vec![max, max]),
        ..SafetyConfig::default()
    };
    let (free, outcome, log) = runs("FLC", safety.clone());
    let (k, _) = first(&free, |k, i| free.series(Channel::QMeas, i)[k] > max);
    assert!(matches!(outcome, Outcome::Tripped { .. }));
    let held = [
        free.series(Channel::Command, 0)[k - 1],
        free.series(Channel::Command, 1)[k - 1],
    ];
    kept_until(&free, &log, k, &held);
    // And the hardware is left at it.
    let (_, _, hw) = faulty(safety, Misbehaviour::Stuck { joint: 0 }, u64::MAX);
    assert_eq!(hw.deactivated_with.as_deref(), Some(&held[..]));
}
