//! The control loop against hardware other than the plain twin: a plant that reports what it
//! applied a period late gives the same log to the bit; read and write errors end the run as
//! a fault at the right time, keep the log and leave the hardware at the safe command; stale
//! periods run no controller and write nothing.

mod hardware_common;

use fuzzytrack::hardware::Fault;
use fuzzytrack::hardware::Twin;
use fuzzytrack::model::Robot;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, Log, Outcome};
use hardware_common::{Faulty, Late, Misbehaviour, parts};

fn same_log(a: &Log, b: &Log) {
    assert_eq!(a.len(), b.len());
    assert_eq!(a.time(), b.time());
    for ch in Channel::ALL {
        for i in 0..a.dof() {
            let (x, y) = (a.series(ch, i), b.series(ch, i));
            assert!(
                x.iter().zip(y).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{} of joint {i} differs",
                ch.name()
            );
        }
    }
    for k in 0..a.internal_names().len() {
        for i in 0..a.dof() {
            assert_eq!(a.internal(k, i), b.internal(k, i));
        }
    }
}

#[test]
fn a_plant_that_reports_late_gives_the_same_log_bit_for_bit() {
    for s in [Scenario::paper(), Scenario::paper().idealised()] {
        for c in &s.controllers {
            let mut sim = s.simulation();
            let mut reference = c.build().unwrap();
            let expected = sim.run(reference.as_mut()).unwrap();

            let (twin, mut control, mut log) = parts(&s);
            let mut late = Late::new(twin);
            let mut controller = c.build().unwrap();
            let outcome = control
                .run(controller.as_mut(), &mut late, &mut log)
                .unwrap();
            assert_eq!(outcome, expected, "{}", c.name);
            same_log(&log, sim.log());
        }
    }
}

#[test]
fn a_late_plant_that_diverges_keeps_its_last_row_complete() {
    // The paper's CTC on an unlimited torque plant runs away (see sim_divergence.rs): the
    // last row is completed from last_applied.
    let mut s = Scenario::paper();
    s.rig = fuzzytrack::rig::RigParams::textbook(2);
    let c = s.controller("CTC").unwrap();
    let mut sim = s.simulation();
    let expected = sim.run(c.build().unwrap().as_mut()).unwrap();
    assert!(matches!(expected, Outcome::Diverged { .. }));
    let (twin, mut control, mut log) = parts(&s);
    let mut late = Late::new(twin);
    let outcome = control
        .run(c.build().unwrap().as_mut(), &mut late, &mut log)
        .unwrap();
    assert_eq!(outcome, expected);
    same_log(&log, sim.log());
    let last = log.len() - 1;
    assert!(log.series(Channel::Dac, 0)[last].is_finite());
}

fn faulty_run(what: Misbehaviour, from: u64) -> (Outcome, Log, Faulty<Twin<Robot>>) {
    hardware_common::faulty_run(&Scenario::paper(), "FLC", what, from)
}

#[test]
fn a_read_error_is_a_fault_at_that_period_with_the_log_so_far() {
    let fault = Fault::LinkLost { periods: 7 };
    let (outcome, log, hw) = faulty_run(Misbehaviour::ReadFails(fault.into()), 1234);
    assert_eq!(
        outcome,
        Outcome::Fault {
            time: 1234.0 * 1e-3,
            fault
        }
    );
    assert_eq!(log.len(), 1234, "every period before the fault is logged");
    assert_eq!(hw.writes, 1234);
    assert_eq!(hw.deactivated_with.as_deref(), Some(&[0.0, 0.0][..]));
    assert!(outcome.to_string().contains("link lost"), "{outcome}");
}

#[test]
fn a_write_error_is_a_fault_and_its_row_is_kept() {
    let fault = Fault::Io {
        kind: std::io::ErrorKind::BrokenPipe,
    };
    let (outcome, log, hw) = faulty_run(Misbehaviour::WriteFails(fault.into()), 500);
    assert_eq!(
        outcome,
        Outcome::Fault {
            time: 500.0 * 1e-3,
            fault
        }
    );
    // The row of the failed period records what the controller sent.
    assert_eq!(log.len(), 501);
    assert!(log.series(Channel::Command, 0)[500] != 0.0);
    assert_eq!(hw.deactivated_with.as_deref(), Some(&[0.0, 0.0][..]));
}

#[test]
fn stale_periods_write_nothing_and_without_a_watchdog_the_run_goes_on_to_its_end() {
    // Silent from period 9990 of 10 000: ten stale reads, no row and no write for them, and
    // the run ends when its length has passed (the missed periods are the runtime's to
    // count; a watchdog in [safety] would trip, see safety_trips.rs).
    let (outcome, log, hw) = faulty_run(Misbehaviour::Silent, 9990);
    assert_eq!(outcome, Outcome::Completed);
    assert_eq!(hw.writes, 9990);
    assert_eq!(hw.reads, 10_000);
    assert_eq!(log.len(), 9990);
}

#[test]
fn a_hardware_with_a_different_joint_count_is_refused_before_anything_runs() {
    let s = Scenario::paper();
    let (_, mut control, mut log) = parts(&s);
    let puma = Scenario::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/puma560.toml"
    )))
    .unwrap();
    let (twin6, _, _) = parts(&puma);
    let mut hw = Faulty::new(twin6, 0, Misbehaviour::Silent);
    let mut c = s.controller("PD").unwrap().build().unwrap();
    let e = control.run(c.as_mut(), &mut hw, &mut log).unwrap_err();
    assert!(e.to_string().contains("6 joints"), "{e}");
    assert_eq!(hw.reads, 0);
}
