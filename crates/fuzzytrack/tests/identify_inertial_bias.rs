//! The inertial least squares on the slow, friction-dominated paper rig is unbiased: over
//! seeded synthetic logs of a "lab rig" (the paper's twin with another rotor inertia, Coulomb
//! and static friction, sensor noise and ADC quantisation as in the scenario), fitted from
//! the assumed values, the armatures and friction land on the lab rig's values within their
//! standard errors, on average and seed by seed. The excitation is the one `fuzzytrack excite`
//! designs for the rig (within its speed and command limits).
//!
//! The expected values come from the lab rig's scenario text, worked out by hand: the reflected
//! rotor inertia `N² J_m = 1200² · 2.6e-7 = 0.3744 kg m²`, joint 1's inertia about its axis
//! `I_1 + m_1 c_1² + l_1² m_2 = 0.00093 + 0.471 · 0.154² + 0.154² · 0.096 = 0.0143767 kg m²`
//! (Table 2), Coulomb 0.13 N m and static 0.16 N m.
//!
//! Two causes of the bias this guards against, each of which fails it: the full least squares
//! moving the combinations the data do not determine (the viscous friction and link 2's
//! parameters) by what the noise puts into them, and every correlated parameter with them
//! (Coulomb friction of joint 1 at 0.205 N m); and the noise the derivative filter leaves on
//! the acceleration diluting the armatures (1 to 1.5 % low without the parallel filter).

mod identify_common;

use fuzzytrack::identify::{InertialSettings, fit_inertial};

const SEEDS: u64 = 6;

/// The lab rig: the paper's twin with other values at three assumed keys.
fn lab(text: &str) -> String {
    let swap = [
        (
            "rotor_inertia = 2.0e-7      # [kg m^2] [assumed]",
            "rotor_inertia = 2.6e-7      #",
        ),
        ("coulomb = 0.10              # [N m]", "coulomb = 0.13 #"),
        ("static = 0.12               # [N m]", "static = 0.16 #"),
    ];
    let mut t = text.to_owned();
    for (from, to) in swap {
        assert!(t.contains(from), "{from}");
        t = t.replace(from, to);
    }
    t
}

/// The expected value of each checked base parameter, by name.
fn expected(name: &str) -> Option<f64> {
    let armature = 1200.0f64.powi(2) * 2.6e-7;
    match name {
        "link1.izz + 0.023716 link2.m + rig.joint[0].armature" => {
            Some(0.00093 + 0.471 * 0.154f64.powi(2) + 0.154f64.powi(2) * 0.096 + armature)
        }
        "rig.joint[1].armature" => Some(armature),
        "rig.joint[0].friction.coulomb" | "rig.joint[1].friction.coulomb" => Some(0.13),
        "rig.joint[0].friction.static" | "rig.joint[1].friction.static" => Some(0.16),
        _ => None,
    }
}

#[test]
fn armatures_and_friction_land_on_the_lab_rig_within_their_standard_errors() {
    // Per parameter: the z-scores and the relative errors of the seeds.
    let mut z: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for seed in 1..=SEEDS {
        let assumed = identify_common::fourier_paper_from(fuzzytrack::scenario::PAPER, seed);
        let lab_rig = identify_common::fourier_paper_from(&lab(fuzzytrack::scenario::PAPER), seed);
        let log = identify_common::synthetic_log(&lab_rig, "PD");
        let f = fit_inertial(
            &assumed,
            std::slice::from_ref(&log),
            &InertialSettings::default(),
        )
        .unwrap();
        for (k, name) in f.names.iter().enumerate() {
            let Some(truth) = expected(name) else {
                continue;
            };
            let std =
                f.uncertainty.std[k].unwrap_or_else(|| panic!("seed {seed}: {name} has no std"));
            let zk = (f.estimate[k] - truth) / std;
            assert!(
                zk.abs() < 4.0,
                "seed {seed}, {name}: {} ± {std} vs {truth}",
                f.estimate[k]
            );
            let rel = (f.estimate[k] - truth) / truth;
            match z.iter_mut().find(|(n, _, _)| n == name) {
                Some((_, v, r)) => {
                    v.push(zk);
                    r.push(rel);
                }
                None => z.push((name.clone(), vec![zk], vec![rel])),
            }
        }
    }
    assert_eq!(z.len(), 6, "{z:?}");
    for (name, v, r) in &z {
        // With honest standard errors the mean of SEEDS z-scores has standard deviation
        // 1 / sqrt(SEEDS) = 0.41.
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        assert!(mean.abs() < 1.5, "{name}: mean z {mean:.2} over {v:?}");
        // And small in itself: the noise left on the acceleration without the parallel
        // filter takes 1 to 1.5 % off the armatures.
        let mean_rel = r.iter().sum::<f64>() / r.len() as f64;
        assert!(
            mean_rel.abs() < 4e-3,
            "{name}: mean relative error {mean_rel:.2e} over {r:?}"
        );
    }
}
