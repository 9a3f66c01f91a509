//! The control loop allocates nothing after set-up: a counting global allocator watches a full
//! run of every controller of the paper's experiment (after a first run that sizes the log for
//! the controllers' internal signals), with and without the safety supervisor.

use fuzzytrack::scenario::Scenario;

mod alloc_common;
use alloc_common::allocations;

/// Runs every controller of `scenario` twice on `sim` and checks the second runs allocate
/// nothing; `trips` says whether they are expected to end early.
fn second_runs_allocate_nothing(
    scenario: &Scenario,
    mut sim: fuzzytrack::sim::Simulation<fuzzytrack::model::Robot>,
    trips: bool,
) {
    let mut controllers = scenario.build_controllers();
    for c in &mut controllers {
        sim.run(c.as_mut()).unwrap();
    }
    for c in &mut controllers {
        let before = allocations();
        let outcome = sim.run(c.as_mut()).unwrap();
        let after = allocations();
        assert_eq!(after - before, 0, "{} ({outcome}) allocated", c.name());
        assert_eq!(!outcome.is_completed(), trips, "{}: {outcome}", c.name());
    }
}

#[test]
fn runs_allocate_nothing() {
    for scenario in [Scenario::paper(), Scenario::paper().idealised()] {
        second_runs_allocate_nothing(&scenario, scenario.simulation(), false);
    }
}

#[test]
fn supervised_runs_allocate_nothing_even_when_they_trip() {
    use fuzzytrack::safety::{SafeCommand, SafetyConfig};
    let d = f64::to_radians;
    let safety = SafetyConfig {
        safe_command: SafeCommand::Hold,
        position_min: Some(vec![d(-150.0); 2]),
        position_max: Some(vec![d(150.0); 2]),
        velocity_max: Some(vec![d(1e4); 2]),
        // Trips every controller during its transient (both joints start 10 degrees off).
        tracking_error_max: Some(vec![d(10.1); 2]),
        command_max: Some(vec![8.0; 2]),
        command_slew_max: Some(vec![1e4; 2]),
        sensor_min: Some(vec![d(-150.0); 2]),
        sensor_max: Some(vec![d(150.0); 2]),
        sensor_jump_max: Some(vec![d(5.0); 2]),
        stuck_periods: Some(1000),
        stuck_command: Some(vec![9.0; 2]),
        watchdog_periods: Some(3),
        ..SafetyConfig::default()
    };
    let clamping = SafetyConfig {
        tracking_error_max: None,
        ..safety.clone()
    };
    let scenario = Scenario::paper();
    for (safety, trips) in [(clamping, false), (safety, true)] {
        let sim = scenario.simulation().with_safety(safety).unwrap();
        second_runs_allocate_nothing(&scenario, sim, trips);
    }
}

#[test]
fn cancellable_runs_allocate_nothing_whether_cancelled_or_not() {
    use std::sync::atomic::AtomicBool;
    let scenario = Scenario::paper();
    let mut sim = scenario.simulation();
    let mut controllers = scenario.build_controllers();
    for c in &mut controllers {
        sim.run(c.as_mut()).unwrap();
    }
    for cancelled in [false, true] {
        let flag = AtomicBool::new(cancelled);
        for c in &mut controllers {
            let before = allocations();
            let outcome = sim.run_until(c.as_mut(), &flag).unwrap();
            let after = allocations();
            assert_eq!(after - before, 0, "{} ({outcome}) allocated", c.name());
            assert_eq!(
                outcome.is_completed(),
                !cancelled,
                "{}: {outcome}",
                c.name()
            );
        }
    }
}
