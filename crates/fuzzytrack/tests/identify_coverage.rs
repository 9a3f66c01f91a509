//! Coverage of the output-error standard errors: over many seeded synthetic experiments on
//! the paper's twin (PD tracking an exciting reference, ADC noise and quantisation as in the
//! scenario), five rig parameters are fitted from perturbed start values, and each estimate's
//! ±1 and ±1.96 standard-error intervals must hold the true value at their nominal rates,
//! 68.3 % and 95 %, within three standard deviations of the binomial count.

mod identify_common;

use fuzzytrack::identify::{FitSettings, InitialMode, ParamSpec, Twin, fit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SEEDS: usize = 40;

/// The five parameters and their true values in `scenarios/paper.toml`.
const TRUTH: [(&str, f64); 5] = [
    ("rig.all.drive.gain", 2.4),
    ("rig.all.motor.rotor_inertia", 2.0e-7),
    ("rig.all.friction.coulomb", 0.10),
    ("rig.joint[0].sensor.offset_volts", 4.5e-3),
    ("rig.joint[1].sensor.offset_volts", -4.5e-3),
];

/// Lowest and highest count of `n` Bernoulli(p) trials within three standard deviations.
fn binomial_band(n: usize, p: f64) -> (usize, usize) {
    let mean = n as f64 * p;
    let sd = (n as f64 * p * (1.0 - p)).sqrt();
    (
        (mean - 3.0 * sd).floor().max(0.0) as usize,
        (mean + 3.0 * sd).ceil().min(n as f64) as usize,
    )
}

#[test]
fn intervals_hold_the_truth_at_their_nominal_rates() {
    let mut inside_1 = [0usize; 5];
    let mut inside_2 = [0usize; 5];
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    for seed in 0..SEEDS {
        let scenario = identify_common::exciting_paper(8.0, 100 + seed as u64);
        let log = identify_common::synthetic_log(&scenario, "PD");
        // Start 3 % off (offsets: up to 0.5 mV off). From 10 % off an 8 s open-loop playback
        // can lead the fit into the wall of the rule coulomb <= static, which it reports as
        // such (see identify_output_error.rs); that is not what this test is about.
        let specs: Vec<ParamSpec> = TRUTH
            .iter()
            .map(|&(key, v)| {
                let start = if key.contains("offset") {
                    v + rng.random_range(-5e-4..5e-4)
                } else {
                    v * (1.0 + rng.random_range(-0.03..0.03))
                };
                ParamSpec {
                    key: key.into(),
                    start: Some(start),
                }
            })
            .collect();
        let twin = Twin::new(&scenario, None, &specs, InitialMode::Scenario).unwrap();
        let f = fit(&twin, std::slice::from_ref(&log), &FitSettings::default()).unwrap();
        assert!(f.converged, "seed {seed}: {}", f.termination);
        assert!(f.uncertainty.unidentifiable.is_empty(), "seed {seed}");
        for (k, &(key, truth)) in TRUTH.iter().enumerate() {
            let std = f.uncertainty.std[k].unwrap();
            let z = (f.estimate[k] - truth).abs() / std;
            assert!(
                z < 6.0,
                "seed {seed}, {key}: {} ± {std} vs {truth} ({}, start {:?}, estimate {:?}, rms {:?})",
                f.estimate[k],
                f.termination,
                f.start,
                f.estimate,
                f.fit_rms
            );
            inside_1[k] += usize::from(z <= 1.0);
            inside_2[k] += usize::from(z <= 1.96);
        }
    }
    let band_1 = binomial_band(SEEDS, 0.6827);
    let band_2 = binomial_band(SEEDS, 0.95);
    for (k, &(key, _)) in TRUTH.iter().enumerate() {
        assert!(
            (band_1.0..=band_1.1).contains(&inside_1[k]),
            "{key}: {} of {SEEDS} within 1 std, expected {band_1:?}",
            inside_1[k]
        );
        assert!(
            (band_2.0..=band_2.1).contains(&inside_2[k]),
            "{key}: {} of {SEEDS} within 1.96 std, expected {band_2:?}",
            inside_2[k]
        );
    }
}
