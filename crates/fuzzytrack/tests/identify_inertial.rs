//! The linear least squares of the base inertial parameters on synthetic logs: exact on the
//! idealised rig (no noise, no friction), within its standard errors on the paper's twin
//! (ADC noise, Stribeck friction) from the logged current. The lab rig over many seeds is in
//! `identify_inertial_bias.rs`.

mod identify_common;

use fuzzytrack::identify::{InertialSettings, TorqueSource, fit_inertial};

#[test]
fn the_idealised_rig_gives_the_base_parameters_exactly() {
    let s = identify_common::exciting_paper(30.0, 3).idealised();
    let mut log = identify_common::synthetic_log(&s, "PD");
    for current in [true, false] {
        if !current {
            log.current = None;
        }
        let f = fit_inertial(&s, std::slice::from_ref(&log), &InertialSettings::default()).unwrap();
        assert_eq!(
            f.torque_source[0],
            if current {
                TorqueSource::Current
            } else {
                TorqueSource::MotorModel
            }
        );
        // izz1 + l1² m2 + N² J_m, mx2, izz2, N² J_m of joint 2 (the friction terms are zero).
        assert_eq!(
            f.names[0],
            "link1.izz + 0.023716 link2.m + rig.joint[0].armature"
        );
        for k in 0..4 {
            let rel = (f.estimate[k] - f.nominal[k]).abs() / f.nominal[k];
            assert!(
                rel < 2e-3,
                "{}: {} vs {}",
                f.names[k],
                f.estimate[k],
                f.nominal[k]
            );
        }
    }
}

#[test]
fn the_paper_twin_is_identified_within_its_standard_errors() {
    let s = identify_common::exciting_paper(30.0, 3);
    let log = identify_common::synthetic_log(&s, "PD");
    let f = fit_inertial(&s, std::slice::from_ref(&log), &InertialSettings::default()).unwrap();
    // Every base parameter, the link-2 ones behind rotors 200 times heavier and the viscous
    // friction (5 mN m at full speed) included, is determined by 30 s of the two sinusoids
    // and lands within its standard errors of the scenario's value.
    assert!(
        f.uncertainty.unidentifiable.is_empty(),
        "{:?}",
        f.uncertainty.unidentifiable
    );
    for k in 0..f.names.len() {
        let std = f.uncertainty.std[k].unwrap();
        let z = (f.estimate[k] - f.nominal[k]).abs() / std;
        assert!(
            z < 3.5,
            "{}: {} ± {std} vs {}",
            f.names[k],
            f.estimate[k],
            f.nominal[k]
        );
    }
}
