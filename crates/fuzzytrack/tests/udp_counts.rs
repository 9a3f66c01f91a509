//! A plant that sends its sensors' raw counts (`docs/protocol.md`, kind 1) instead of angles:
//! the controller converts them with the scenario's sensor model and estimates the velocity
//! itself. In lockstep the log equals `run`'s to the bit (the paper's potentiometers read by
//! a 16-bit ADC; an encoder with a filtered velocity and an exact one), with and without a
//! key; states of another kind are dropped and counted; a controller that cannot convert
//! counts refuses the plant with an error naming the key; on a plant's own clock, the
//! velocity after a state the controller did not answer is taken over the real spacing.

mod udp_common;

use std::time::Duration;

use fuzzytrack::hardware::udp::UdpConfig;
use fuzzytrack::hardware::udp::protocol::Kind;
use fuzzytrack::hardware::udp::server::ServeConfig;
use fuzzytrack::rig::{PositionSensor, VelocityEstimator};
use fuzzytrack::sim::{Channel, StartError};
use udp_common::{
    Act, Dir, Proxy, client_config, control, key, paper, reference, same_log, serve, serve_config,
};

fn counter(rig: &fuzzytrack::hardware::udp::UdpRig, name: &str) -> u64 {
    use fuzzytrack::hardware::Hardware as _;
    rig.counters()
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
}

fn counts_plant(s: &fuzzytrack::scenario::Scenario, lockstep: bool) -> ServeConfig {
    ServeConfig {
        counts: true,
        ..serve_config(s, lockstep, None)
    }
}

#[test]
fn lockstep_with_raw_adc_counts_reproduces_the_run_bit_for_bit() {
    let s = paper(2.0);
    let (expected_outcome, expected) = reference(&s, "FLC");
    for k in [None, Some(key("a shared key of the counts test"))] {
        let cfg = ServeConfig {
            key: k.clone(),
            ..counts_plant(&s, true)
        };
        let (addr, plant) = serve(&s, cfg);
        let (outcome, log, rig) = control(&s, "FLC", client_config(&s, addr, k));
        assert_eq!(rig.kind(), Some(Kind::Counts), "the plant sent counts");
        assert_eq!(outcome.unwrap(), expected_outcome);
        same_log(&log, &expected);
        assert_eq!(counter(&rig, "dropped_kind"), 0);
        let served = plant.join().unwrap();
        served.result.unwrap();
        assert_eq!(served.sessions[0].periods, s.sim.samples() as u64);
        assert_eq!(served.sessions[0].fault, 0);
    }
}

#[test]
fn lockstep_with_encoder_counts_and_other_velocity_estimators_reproduces_the_run() {
    // Joint 1: an encoder of 2^14 counts per revolution, its velocity low-passed at 40 Hz;
    // joint 2: the paper's potentiometer, with the true velocity (the twin sends it).
    let mut s = paper(1.5);
    s.rig.joints[0].sensor = PositionSensor::Encoder {
        counts_per_rev: 16384.0,
    };
    s.rig.joints[0].velocity = VelocityEstimator::Filtered { cutoff_hz: 40.0 };
    s.rig.joints[1].velocity = VelocityEstimator::Exact;
    let (expected_outcome, expected) = reference(&s, "PD");
    let (addr, plant) = serve(&s, counts_plant(&s, true));
    let (outcome, log, rig) = control(&s, "PD", client_config(&s, addr, None));
    assert_eq!(rig.kind(), Some(Kind::Counts));
    assert_eq!(outcome.unwrap(), expected_outcome);
    same_log(&log, &expected);
    plant.join().unwrap().result.unwrap();
}

#[test]
fn states_of_another_kind_are_dropped_and_counted() {
    // Mid-session, one state's kind byte becomes 0 (angles; its position field then reads as
    // a meaningless float) and another's 9 (unknown). Both are dropped and counted; the
    // lockstep controller resends and the run is still `run`'s.
    let s = paper(1.0);
    let (expected_outcome, expected) = reference(&s, "FLC");
    let (addr, plant) = serve(&s, counts_plant(&s, true));
    let proxy = Proxy::start(addr, Duration::from_secs(60), |dir, i, p| {
        if dir == Dir::ToController && (i == 300 || i == 600) {
            let mut other = p.to_vec();
            other[7] = if i == 300 { 0 } else { 9 };
            Act::Replace(other)
        } else {
            Act::Pass
        }
    });
    let (outcome, log, rig) = control(&s, "FLC", client_config(&s, proxy.addr, None));
    drop(proxy);
    assert_eq!(outcome.unwrap(), expected_outcome);
    same_log(&log, &expected);
    assert_eq!(counter(&rig, "dropped_kind"), 2);
    assert_eq!(counter(&rig, "dropped_header"), 0);
    plant.join().unwrap().result.unwrap();
}

fn start_error(config: UdpConfig, s: &fuzzytrack::scenario::Scenario) -> String {
    let (outcome, log, rig) = control(s, "FLC", config);
    assert_eq!(log.len(), 0, "nothing ran");
    assert!(counter(&rig, "dropped_kind") > 0, "the states were counted");
    match outcome {
        Err(StartError::Hardware(e)) => e.to_string(),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_controller_that_cannot_convert_counts_refuses_the_plant_clearly() {
    let s = paper(1.0);
    // No sensor model at all.
    let (addr, plant) = serve(&s, counts_plant(&s, true));
    let config = UdpConfig {
        sensors: None,
        ..client_config(&s, addr, None)
    };
    let e = start_error(config, &s);
    assert!(
        e.contains("raw counts") && e.contains("no sensor model"),
        "{e}"
    );
    drop(plant);
    // The idealised scenario: exact sensors, nothing to convert counts with.
    let (addr, plant) = serve(&s, counts_plant(&s, true));
    let ideal = s.idealised();
    let config = UdpConfig {
        sensors: Some(ideal.rig.joints.clone()),
        ..client_config(&s, addr, None)
    };
    let e = start_error(config, &s);
    assert!(e.contains("rig.joint[0].sensor"), "{e}");
    drop(plant);
}

#[test]
fn on_the_plants_clock_the_velocity_spans_the_states_not_answered() {
    // Every 4th state is lost on its way to the controller, so the next sample is two periods
    // after the last one converted: the backward difference divides by 2 T there, not T.
    let mut s = paper(0.4);
    s.sim.period = 0.004;
    let (addr, plant) = serve(&s, counts_plant(&s, false));
    let proxy = Proxy::start(addr, Duration::from_secs(60), |dir, i, _| {
        if dir == Dir::ToController && i % 4 == 3 {
            Act::Drop
        } else {
            Act::Pass
        }
    });
    let (outcome, log, rig) = control(&s, "FLC", client_config(&s, proxy.addr, None));
    drop(proxy);
    assert_eq!(rig.kind(), Some(Kind::Counts));
    assert!(outcome.is_ok(), "{outcome:?}");
    let (t, q, qd) = (
        log.time(),
        log.series(Channel::QMeas, 0),
        log.series(Channel::QdEst, 0),
    );
    let mut gaps = 0;
    for k in 1..log.len() {
        let dt = t[k] - t[k - 1];
        let steps = (dt / s.sim.period).round();
        gaps += usize::from(steps > 1.0);
        let want = (q[k] - q[k - 1]) / (steps * s.sim.period);
        assert!(
            (qd[k] - want).abs() <= 1e-9 * want.abs().max(1.0),
            "row {k}: {} vs {want} over {steps} periods",
            qd[k]
        );
    }
    assert!(gaps >= 10, "{gaps} gaps in {} rows", log.len());
    let _ = plant.join();
}
