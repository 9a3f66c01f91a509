//! The residual-against-noise check of the output-error fit: the paper's sensor floor worked
//! out by hand, no warning when the fitted model has the structure of the rig that made the
//! log, and a warning naming each joint with its numbers when the rig has a dead zone in its
//! drive that the fitted model lacks.

mod identify_common;

use fuzzytrack::identify::floor::{RESIDUAL_FACTOR, noise_floor, residual_warnings};
use fuzzytrack::identify::{FitSettings, InitialMode, ParamSpec, Twin, fit};
use fuzzytrack::scenario::Scenario;

fn specs(list: &[&str]) -> Vec<ParamSpec> {
    list.iter().map(|s| s.parse().unwrap()).collect()
}

#[test]
fn the_paper_sensor_floor_is_its_noise_and_its_step() {
    // 0.3 mV of noise and a 16-bit step on ±10 V (20 V / 65536), at 0.033 V/deg.
    let s = Scenario::paper();
    let f = noise_floor(&s.rig.joints[0]).unwrap();
    let noise = 3.0e-4 / 0.033;
    let step = 20.0 / 65536.0 / 12f64.sqrt() / 0.033;
    assert!((f.noise.to_degrees() - noise).abs() < 1e-12 * noise);
    assert!((f.quantisation.to_degrees() - step).abs() < 1e-12 * step);
    assert!(
        (f.rms.to_degrees() - 0.009475).abs() < 1e-6,
        "{}",
        f.rms.to_degrees()
    );
    // The idealised rig has an exact sensor: no floor to compare with.
    assert!(noise_floor(&s.idealised().rig.joints[0]).is_none());
}

fn fitted_rms(rig_text: &str) -> (Scenario, Vec<f64>) {
    let model = identify_common::exciting_paper(8.0, 4);
    let rig = identify_common::exciting_paper_from(rig_text, 8.0, 4);
    let log = identify_common::synthetic_log(&rig, "PD");
    let twin = Twin::new(
        &model,
        None,
        &specs(&["rig.all.drive.gain=2.3", "rig.all.friction.coulomb=0.09"]),
        InitialMode::Scenario,
    )
    .unwrap();
    let f = fit(&twin, &[log], &FitSettings::default()).unwrap();
    (model, f.fit_rms[0].clone())
}

#[test]
fn a_model_with_the_rigs_structure_gets_no_warning() {
    let (model, rms) = fitted_rms(fuzzytrack::scenario::PAPER);
    let w = residual_warnings(&model.rig.joints, "log.csv", "fit", &rms);
    assert!(
        w.is_empty(),
        "{:?}",
        w.iter().map(|w| w.describe()).collect::<Vec<_>>()
    );
    for (i, r) in rms.iter().enumerate() {
        let floor = noise_floor(&model.rig.joints[i]).unwrap().rms;
        assert!(*r < 1.1 * floor, "joint {}: {r} against {floor}", i + 1);
    }
}

#[test]
fn a_dead_zone_the_model_lacks_is_named_with_its_numbers() {
    // The rig's drive passes nothing below 1.5 V of command; the fitted model has no dead zone.
    let text = fuzzytrack::scenario::PAPER.replace(
        "dead_zone_volts = 0.0       # [V] [assumed]",
        "dead_zone_volts = 1.5       # [V]",
    );
    assert_ne!(text, fuzzytrack::scenario::PAPER);
    let (model, rms) = fitted_rms(&text);
    let w = residual_warnings(&model.rig.joints, "log.csv", "fit", &rms);
    let joints: Vec<usize> = w.iter().map(|w| w.joint).collect();
    assert_eq!(joints, vec![0, 1], "{rms:?}");
    for w in &w {
        assert!(w.ratio() > RESIDUAL_FACTOR);
        let text = w.describe();
        assert!(
            text.starts_with(&format!(
                "joint {} of fit log log.csv: residual RMS ",
                w.joint + 1
            )),
            "{text}"
        );
        assert!(text.contains("times the 0.00947 deg"), "{text}");
    }
}
