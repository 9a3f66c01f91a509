//! Output-error identification on the paper's twin: the identified scenario reproduces a
//! held-out run, and parameters the logs cannot determine are reported by name (one that
//! never acts, a pair that only acts as a ratio, an offset hidden by a start taken from the
//! sensor), never returned as measurements.

mod identify_common;

use fuzzytrack::identify::scenario_out::{IdentifiedKey, write};
use fuzzytrack::identify::{FitSettings, InitialMode, ParamSpec, Twin, fit};
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::Channel;

fn specs(list: &[&str]) -> Vec<ParamSpec> {
    list.iter().map(|s| s.parse().unwrap()).collect()
}

/// The measurement noise of the paper's sensor chain: 0.3 mV rms and a 0.305 mV LSB at
/// 0.033 V/°, in radians.
fn sensor_noise() -> f64 {
    let lsb = 20.0 / 65536.0;
    let volts = (3.0e-4f64.powi(2) + lsb * lsb / 12.0).sqrt();
    (volts / 0.033).to_radians()
}

#[test]
fn the_identified_scenario_reproduces_a_held_out_run() {
    let fit_scenario = identify_common::exciting_paper(20.0, 1);
    let fit_log = identify_common::synthetic_log(&fit_scenario, "PD");
    let params = specs(&[
        "rig.all.drive.gain=2.2",
        "rig.all.motor.rotor_inertia=2.3e-7",
        "rig.all.friction.coulomb=0.08",
        "rig.joint[0].sensor.offset_volts=0.002",
        "rig.joint[1].sensor.offset_volts=-0.002",
    ]);
    let twin = Twin::new(&fit_scenario, None, &params, InitialMode::Scenario).unwrap();
    let f = fit(
        &twin,
        std::slice::from_ref(&fit_log),
        &FitSettings::default(),
    )
    .unwrap();
    assert!(f.converged, "{}", f.termination);
    // The fit's residuals are the sensor noise, from 100 times more at the start.
    let noise = sensor_noise();
    for (j, rms) in f.fit_rms[0].iter().enumerate() {
        assert!(
            (rms / noise - 1.0).abs() < 0.05,
            "joint {j}: {rms} vs {noise}"
        );
        assert!(f.start_rms[0][j] > 20.0 * noise, "joint {j}");
    }

    // Held out: the FLC on the same rig, another noise seed, another length.
    let held_scenario = identify_common::exciting_paper(15.0, 7);
    let held_log = identify_common::synthetic_log(&held_scenario, "FLC");
    let validation = twin
        .residuals(&f.estimate, std::slice::from_ref(&held_log))
        .unwrap();
    let rms = fuzzytrack::identify::output_error::rms_table(&validation, &[held_log]);
    for (j, r) in rms[0].iter().enumerate() {
        assert!(
            (r / noise - 1.0).abs() < 0.05,
            "validation joint {j}: {r} vs {noise}"
        );
    }

    // The identified scenario, as written, run closed loop with the held-out controller,
    // follows the true twin's held-out run.
    let keys: Vec<IdentifiedKey> = f
        .names
        .iter()
        .zip(&f.estimate)
        .zip(&f.uncertainty.std)
        .map(|((k, &v), &s)| IdentifiedKey {
            key: k.clone(),
            value: v,
            std: s,
        })
        .collect();
    let start =
        fuzzytrack::identify::Twin::new(&held_scenario, None, &params, InitialMode::Scenario)
            .unwrap();
    let assumed_text = write(
        &held_scenario,
        None,
        &start
            .params()
            .iter()
            .map(|p| IdentifiedKey {
                key: p.key.clone(),
                value: p.start,
                std: Some(1.0),
            })
            .collect::<Vec<_>>(),
        &[],
    )
    .unwrap();
    let identified_text = write(&held_scenario, None, &keys, &["identified".into()]).unwrap();
    assert!(
        identified_text.contains("[identified ±"),
        "{identified_text}"
    );
    let run = |text: &str| {
        let s = Scenario::from_toml(text, "held-out").unwrap();
        let mut sim = s.simulation();
        let mut c = s.controller("FLC").unwrap().build().unwrap();
        assert!(sim.run(&mut c).unwrap().is_completed());
        (0..2)
            .map(|j| sim.log().series(Channel::Q, j).to_vec())
            .collect::<Vec<_>>()
    };
    let truth = run(&held_scenario.source);
    let identified = run(&identified_text);
    let assumed = run(&assumed_text);
    let rms_diff = |a: &[Vec<f64>], j: usize| {
        let d: f64 = a[j]
            .iter()
            .zip(&truth[j])
            .map(|(x, y)| (x - y).powi(2))
            .sum();
        (d / truth[j].len() as f64).sqrt()
    };
    for j in 0..2 {
        let (ident, start) = (rms_diff(&identified, j), rms_diff(&assumed, j));
        assert!(ident < 0.01f64.to_radians(), "joint {j}: {ident} rad");
        assert!(
            ident < start / 10.0,
            "joint {j}: identified {ident}, start values {start}"
        );
    }
}

#[test]
fn a_parameter_that_never_acts_is_reported_and_gets_no_standard_error() {
    // Without backlash the gear's contact stiffness is never used.
    let s = identify_common::exciting_paper(6.0, 3);
    let log = identify_common::synthetic_log(&s, "PD");
    let twin = Twin::new(
        &s,
        None,
        &specs(&["rig.all.drive.gain=2.3", "rig.joint[0].gear.stiffness"]),
        InitialMode::Scenario,
    )
    .unwrap();
    let f = fit(&twin, &[log], &FitSettings::default()).unwrap();
    assert_eq!(f.uncertainty.std[1], None);
    assert!(f.uncertainty.std[0].is_some());
    assert_eq!(f.estimate[1], 500.0, "kept at its start value");
    let text: Vec<String> = f
        .uncertainty
        .unidentifiable
        .iter()
        .map(|u| u.describe())
        .collect();
    assert_eq!(
        text,
        vec!["rig.joint[0].gear.stiffness has no effect on the logged angles"]
    );
}

#[test]
fn resistance_and_torque_constant_act_only_as_their_ratio() {
    // The joint torque is (N K_t / R) (v - N K_e qd): K_t and R move together.
    let s = identify_common::exciting_paper(6.0, 4);
    let log = identify_common::synthetic_log(&s, "PD");
    let twin = Twin::new(
        &s,
        None,
        &specs(&[
            "rig.joint[0].motor.resistance=280",
            "rig.joint[0].motor.torque_constant",
        ]),
        InitialMode::Scenario,
    )
    .unwrap();
    let f = fit(&twin, &[log], &FitSettings::default()).unwrap();
    assert_eq!(f.uncertainty.std, vec![None, None]);
    let u = &f.uncertainty.unidentifiable;
    assert_eq!(u.len(), 1, "{u:?}");
    let names: Vec<&str> = u[0].params.iter().map(|p| p.1.as_str()).collect();
    assert!(names.contains(&"rig.joint[0].motor.resistance"));
    assert!(names.contains(&"rig.joint[0].motor.torque_constant"));
    // Along the trade-off ΔK_t / ΔR = K_t / R at the estimate.
    let ratio = f.estimate[1] / f.estimate[0];
    let c = u[0]
        .params
        .iter()
        .find(|p| p.1.ends_with("torque_constant"))
        .unwrap()
        .2;
    let c = if u[0].params[0].1.ends_with("resistance") {
        c
    } else {
        1.0 / c
    };
    assert!((c / ratio - 1.0).abs() < 1e-3, "{c} vs {ratio}");
    assert!(u[0].describe().contains("trade off"), "{}", u[0].describe());
}

#[test]
fn a_start_read_from_the_sensor_hides_its_offset() {
    // Starting from the first logged angle, a constant offset of joint 1 (whose dynamics do not
    // depend on its own angle) shifts the start and the readings alike.
    let s = identify_common::exciting_paper(6.0, 5);
    let log = identify_common::synthetic_log(&s, "PD");
    let twin = Twin::new(
        &s,
        None,
        &specs(&["rig.all.drive.gain=2.3", "rig.joint[0].sensor.offset_volts"]),
        InitialMode::Log,
    )
    .unwrap();
    let f = fit(&twin, &[log], &FitSettings::default()).unwrap();
    assert_eq!(f.uncertainty.std[1], None);
    assert!(
        f.uncertainty.unidentifiable[0]
            .describe()
            .starts_with("rig.joint[0].sensor.offset_volts"),
        "{:?}",
        f.uncertainty.unidentifiable
    );
}

#[test]
fn parameters_that_do_not_act_in_a_playback_are_refused_by_name() {
    let s = identify_common::exciting_paper(6.0, 5);
    for (key, msg) in [
        ("controller[0].kp", "only robot.*, rig.* and initial.*"),
        ("robot.mass", "is a list: name one element"),
        ("rig.all.friction.model", "not a number"),
        ("rig.all.nothing", "is not in the scenario"),
    ] {
        let e = Twin::new(&s, None, &specs(&[key]), InitialMode::Scenario).unwrap_err();
        let e = e.to_string();
        assert!(e.starts_with(&format!("--params {key}:")), "{e}");
        assert!(e.contains(msg), "{e}");
    }
}

#[test]
fn a_fit_stopped_by_a_rule_is_not_reported_as_converged() {
    // Coulomb friction may not exceed static friction (0.12 N m): started at the wall, with the
    // data asking for more Coulomb friction than that (the truth here is 0.119, just below it,
    // while the scenario's static friction is lowered to 0.115), the fit ends at the wall and
    // says so.
    let truth = identify_common::exciting_paper(6.0, 6);
    let text = truth
        .source
        .replace("coulomb = 0.10 ", "coulomb = 0.119")
        .replace("static = 0.12 ", "static = 0.121");
    let truth = Scenario::from_toml(&text, "truth").unwrap();
    let log = identify_common::synthetic_log(&truth, "PD");
    let believed = text
        .replace("coulomb = 0.119", "coulomb = 0.10 ")
        .replace("static = 0.121", "static = 0.115");
    let believed = Scenario::from_toml(&believed, "believed").unwrap();
    let twin = Twin::new(
        &believed,
        None,
        &specs(&["rig.all.friction.coulomb=0.1"]),
        InitialMode::Scenario,
    )
    .unwrap();
    let f = fit(&twin, &[log], &FitSettings::default()).unwrap();
    assert!(!f.converged);
    assert!(
        f.termination
            .starts_with("stopped against a limit: a small increase of rig.all.friction.coulomb"),
        "{}",
        f.termination
    );
    assert!(f.estimate[0] <= 0.115);
}
