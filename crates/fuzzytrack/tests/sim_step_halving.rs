//! The default integration step (RK4, four steps per 1 ms period) is fine enough: halving it
//! changes the error measures of the paper's experiment (RMS and maximum error of the true and
//! of the measured angle, every joint, every controller) by less than 1e-8 rad on the full
//! twin, for each of the noise seeds 1 to 12.
//!
//! One exception, explained and demonstrated below: with the paper's gains the computed-torque
//! controller is a sampled high-gain relay (`K_p = 8e6`), and on the idealised rig (exact
//! sensors, no quantisation) its closed loop is chaotic. Its measures then move by a few 1e-6
//! rad (about 1 % of its maximum error) for *any* change of the trajectory, however small,
//! including a change of the step; no step size makes them converge. On the full twin the
//! ADC's quantisation flattens that sensitivity. And one step per period is not enough for
//! that relay: it moves the CTC's measures by 1e-4 rad, while the other three converge.

use fuzzytrack::metrics;
use fuzzytrack::scenario::Scenario;

/// `[rms, max_abs, measured rms, measured max_abs]` per joint, per controller.
fn measures(s: &Scenario) -> Vec<(String, Vec<[f64; 4]>)> {
    let mut sim = s.simulation();
    s.controllers
        .iter()
        .map(|c| {
            let mut ctl = c.build().unwrap();
            assert!(sim.run(ctl.as_mut()).unwrap().is_completed());
            let m = metrics::from_log(sim.log(), s.sim.period, &s.command_limits(), &s.metrics);
            (
                c.name.clone(),
                m.iter()
                    .map(|j| {
                        [
                            j.error.rms,
                            j.error.max_abs,
                            j.measured_error.rms,
                            j.measured_error.max_abs,
                        ]
                    })
                    .collect(),
            )
        })
        .collect()
}

/// Largest change of any measure of each controller between `a` and `b`.
fn changes(a: &Scenario, b: &Scenario) -> Vec<(String, f64)> {
    measures(a)
        .into_iter()
        .zip(measures(b))
        .map(|((name, x), (_, y))| {
            let d = x
                .iter()
                .zip(&y)
                .flat_map(|(p, q)| p.iter().zip(q).map(|(u, v)| (u - v).abs()))
                .fold(0.0, f64::max);
            (name, d)
        })
        .collect()
}

fn halved(s: &Scenario) -> Scenario {
    let mut fine = s.clone();
    fine.sim.substeps *= 2;
    fine
}

#[test]
fn the_default_step_is_a_quarter_millisecond() {
    let s = Scenario::paper();
    assert_eq!(s.sim.substeps, 4);
    assert!((s.sim.period / s.sim.substeps as f64 - 2.5e-4).abs() < 1e-15);
}

#[test]
fn halving_the_step_changes_the_twin_measures_by_less_than_1e_8_rad_for_seeds_1_to_12() {
    for seed in 1..=12 {
        let mut s = Scenario::paper();
        s.sim.seed = seed;
        for (name, d) in changes(&s, &halved(&s)) {
            assert!(
                d < 1e-8,
                "seed {seed}, {name}: a measure changes by {d:e} rad"
            );
        }
    }
}

#[test]
fn halving_the_step_changes_the_ideal_measures_by_less_than_1e_9_rad_except_chaotic_ctc() {
    let s = Scenario::paper().idealised();
    for (name, d) in changes(&s, &halved(&s)) {
        let bound = if name == "CTC" { 1e-5 } else { 1e-9 };
        assert!(d < bound, "{name}: a measure changes by {d:e} rad");
    }
}

/// One RK4 step per period is too coarse for the relay-like CTC on the twin (its chattering
/// crosses the steep friction curve at zero speed, and a small integration error flips an
/// ADC count), but not for the three other laws.
#[test]
fn one_step_per_period_is_too_coarse_for_the_ctc_only() {
    let mut one = Scenario::paper();
    one.sim.substeps = 1;
    for (name, d) in changes(&one, &halved(&one)) {
        if name == "CTC" {
            assert!(d > 1e-5, "CTC: only {d:e} rad");
        } else {
            assert!(d < 1e-7, "{name}: a measure changes by {d:e} rad");
        }
    }
}

/// The CTC's sensitivity on the ideal rig belongs to its closed loop, not to the integrator: a
/// 1e-12 rad change of the initial angle moves its measures by orders of magnitude more, while
/// the PD's hardly move.
#[test]
fn ideal_ctc_is_chaotic_and_pd_is_not() {
    let s = Scenario::paper().idealised();
    let mut nudged = s.clone();
    nudged.initial.q[0] += 1e-12;
    let d: std::collections::HashMap<String, f64> = changes(&s, &nudged).into_iter().collect();
    assert!(d["PD"] < 1e-10, "PD moves by {:e}", d["PD"]);
    assert!(d["CTC"] > 1e-8, "CTC moves by {:e}", d["CTC"]);
}
