//! The significant digits of a scenario's measures (`study::digits`): the rounding rule by
//! hand, the perturbations each rig gets, and spreads that behave as their physics says.

use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::digits::{MAX_DIGITS, digits, measures, perturbations, spreads};

#[test]
fn numbers_are_cut_at_the_leading_digit_of_their_spread() {
    // 0.0922 moving by 1.0e-3: the spread's leading digit is 1e-3, so 0.092 (two digits).
    assert_eq!(digits(0.0922, 1.1e-2), 2);
    // 18.9 moving by 1.2: 19.
    assert_eq!(digits(18.9, 1.2 / 18.9), 2);
    // 0.09135 moving by 3e-6: 0.091350 (five digits, the most claimed).
    assert_eq!(digits(9.135e-2, 3.3e-5), 5);
    // 80.45 moving by 1.2: 80.
    assert_eq!(digits(80.45, 1.2 / 80.45), 2);
    // A spread as large as the value leaves one digit; a larger one still one.
    assert_eq!(digits(3.0, 1.0), 1);
    assert_eq!(digits(3.0, 50.0), 1);
    assert_eq!(digits(3.0, f64::INFINITY), 1);
    // Nothing moves, or nothing to round.
    assert_eq!(digits(3.0, 0.0), MAX_DIGITS);
    assert_eq!(digits(3.0, 1e-12), MAX_DIGITS);
    assert_eq!(digits(0.0, 0.5), MAX_DIGITS);
    assert_eq!(digits(f64::NAN, 0.5), MAX_DIGITS);
    // Negative values round like positive ones.
    assert_eq!(digits(-0.0922, 1.1e-2), 2);
}

#[test]
fn each_rig_gets_the_perturbations_it_has_constants_for() {
    let twin: Vec<String> = perturbations(&Scenario::paper())
        .into_iter()
        .map(|(what, _)| what)
        .collect();
    assert_eq!(twin.len(), 11, "{twin:?}");
    for part in [
        "resistance",
        "motor constants",
        "viscous",
        "Coulomb",
        "ADC offset",
        "initial angle",
        "noise seed 2",
        "noise seed 6",
    ] {
        assert!(
            twin.iter().any(|w| w.contains(part)),
            "{part} missing from {twin:?}"
        );
    }
    // The idealised rig has no friction, no ADC and no noise.
    let ideal: Vec<String> = perturbations(&Scenario::paper().idealised())
        .into_iter()
        .map(|(what, _)| what)
        .collect();
    assert_eq!(ideal.len(), 3, "{ideal:?}");
    // Each perturbation changes what it says, by one part in a million.
    let base = Scenario::paper();
    for (what, s) in perturbations(&base) {
        let same = s.rig == base.rig && s.initial == base.initial && s.sim == base.sim;
        assert!(!same, "{what} changes nothing");
        if what.starts_with("motor resistance") {
            let (a, b) = (resistance(&base), resistance(&s));
            assert!(((b / a) - 1.0 - 1e-6).abs() < 1e-12, "{what}");
        }
    }
}

fn resistance(s: &Scenario) -> f64 {
    match &s.rig.joints[0].actuator {
        fuzzytrack::rig::ActuatorParams::DcMotor { motor, .. } => motor.resistance,
        _ => panic!("a DC motor"),
    }
}

#[test]
fn smooth_laws_move_by_the_nudge_and_relays_by_far_more() {
    // On the idealised rig the PD's error scales with the motor constants: a 1e-6 nudge moves
    // it by about 1e-6 relative. On the twin the CTC, a relay on an ADC-quantised angle, moves
    // by orders of magnitude more than the PD.
    let ideal = Scenario::paper().idealised();
    let spread = spreads(&ideal, &measures(&ideal));
    let pd = &spread[0];
    for j in pd {
        assert!(
            j.error.rms > 1e-7 && j.error.rms < 1e-5,
            "PD on the ideal rig: {:e}",
            j.error.rms
        );
    }
    let twin = Scenario::paper();
    let spread = spreads(&twin, &measures(&twin));
    let (pd, ctc) = (&spread[0][0], &spread[2][0]);
    assert!(
        ctc.error.rms > 30.0 * pd.error.rms,
        "CTC {:e} vs PD {:e}",
        ctc.error.rms,
        pd.error.rms
    );
    // The PD never settles: no spread for its settling time.
    assert_eq!(pd.error.settling_time, None);
    assert!(ctc.error.settling_time.is_some());
}
