//! The linear least squares of the base inertial parameters on synthetic logs: exact on the
//! idealised rig (no noise, no friction), within its standard errors on the paper's twin
//! (ADC noise, Stribeck friction) from the logged current, except viscous friction, and the
//! arm's own link-2 parameters, hidden behind rotors 200 times heavier, reported as not
//! determined.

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
    let mut determined = 0;
    for k in 0..f.names.len() {
        let Some(std) = f.uncertainty.std[k] else {
            continue;
        };
        determined += 1;
        let z = (f.estimate[k] - f.nominal[k]).abs() / std;
        if f.names[k].ends_with("coulomb") || f.names[k].ends_with("static") {
            // The standard errors count the noise only; what the filtering leaves of the
            // Stribeck curve's steepness biases these by a few per cent.
            let rel = (f.estimate[k] - f.nominal[k]).abs() / f.nominal[k];
            assert!(
                rel < 0.06,
                "{}: {} vs {}",
                f.names[k],
                f.estimate[k],
                f.nominal[k]
            );
        } else if f.names[k].ends_with("viscous") {
            // 0.02 N m s/rad moves 5 mN m at full speed, under the 11 mN m of residual: what the
            // filtered data carry of it is biased beyond its standard error (errors in the
            // differentiated velocity), and only its size is checked.
            assert!(
                (f.estimate[k] - f.nominal[k]).abs() < 0.025,
                "{}",
                f.names[k]
            );
        } else {
            assert!(
                z < 3.5,
                "{}: {} ± {std} vs {}",
                f.names[k],
                f.estimate[k],
                f.nominal[k]
            );
        }
    }
    // Joint 1's inertia, joint 2's rotor, and the friction of both joints.
    assert!(determined >= 7, "{determined}");
    let hidden: Vec<String> = f
        .uncertainty
        .unidentifiable
        .iter()
        .map(|u| u.describe())
        .collect();
    assert!(
        hidden
            .iter()
            .any(|h| h.contains("link2.izz") && h.contains("link2.mx")),
        "{hidden:?}"
    );
}
