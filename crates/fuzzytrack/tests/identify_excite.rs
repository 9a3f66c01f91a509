//! Exciting trajectories: the optimised Fourier series keeps the paper rig's limits when the
//! written scenario is run closed loop (angles, speeds, commands checked on the simulated
//! run, not on the optimizer's own numbers), starts at rest, and conditions the
//! identification regressor better than a hand-made two-sinusoid excitation.

use fuzzytrack::identify::inertial::LOW_SPEED;
use fuzzytrack::identify::{ExciteSettings, IdentificationRegressor, excitation_scenario, excite};
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::Channel;
use nalgebra::DMatrix;

fn settings() -> ExciteSettings {
    ExciteSettings {
        harmonics: 4,
        budget: 2000,
        ..ExciteSettings::default()
    }
}

/// Condition number of the base regressor of `scenario` stacked over `samples` instants of
/// its reference on `[0, span]`, a joint's row left out while it moves slower than the
/// inertial least squares uses.
fn condition(scenario: &Scenario, span: f64, samples: usize) -> f64 {
    let reg = IdentificationRegressor::new(scenario);
    let n = scenario.rig.dof();
    let mut ws = reg.workspace();
    let mut stack = DMatrix::zeros(n * samples, reg.len());
    let mut rows = DMatrix::zeros(n, reg.len());
    let mut tau = vec![0.0; n];
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..samples {
        let t = span * k as f64 / samples as f64;
        scenario
            .trajectory
            .sample_into(t, &mut q, &mut qd, &mut qdd);
        reg.rows(&mut ws, &q, &qd, &qdd, &mut rows, &mut tau);
        for (i, (v, j)) in qd.iter().zip(&scenario.rig.joints).enumerate() {
            if v.abs() < LOW_SPEED * j.friction.zero_velocity {
                rows.row_mut(i).fill(0.0);
            }
        }
        stack.view_mut((k * n, 0), (n, reg.len())).copy_from(&rows);
    }
    let sv = stack.svd(false, false).singular_values;
    sv.max() / sv.min()
}

#[test]
fn the_written_excitation_runs_within_the_rigs_limits() {
    let paper = Scenario::builtin("paper").unwrap();
    let ex = excite(&paper, &settings()).unwrap();
    assert_eq!(ex.reach.violation, 0.0, "{:?}", ex.reach);
    let text = excitation_scenario(&paper, None, &ex, 2).unwrap();
    let s = Scenario::from_toml(&text, "excite").unwrap();
    assert!((s.sim.duration - 20.0).abs() < 1e-12);
    // Starts at rest where the reference starts.
    let (mut q, mut qd, mut qdd) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    s.trajectory.sample_into(0.0, &mut q, &mut qd, &mut qdd);
    for i in 0..2 {
        assert!((q[i] - s.initial.q[i]).abs() < 1e-9);
        assert_eq!(s.initial.qd[i], 0.0);
        assert!(qd[i].abs() < 1e-9 && qdd[i].abs() < 1e-7, "{qd:?} {qdd:?}");
    }
    // The written series is the optimised one: the same condition number.
    let c = condition(&s, 10.0, 250);
    assert!(
        (c / ex.reach.condition - 1.0).abs() < 1e-6,
        "{c} vs {:?}",
        ex.reach
    );

    // Closed loop on the twin with the PD: the arm follows within the limits, the commands
    // stay inside the DAC's ±10 V without saturating.
    let mut sim = s.simulation();
    let mut pd = s.controller("PD").unwrap().build().unwrap();
    assert!(sim.run(&mut pd).unwrap().is_completed());
    let log = sim.log();
    let half = 90f64.to_radians();
    for i in 0..2 {
        let q0 = paper.initial.q[i];
        let q = log.series(Channel::Q, i);
        let qd = log.series(Channel::Qd, i);
        let u = log.series(Channel::Command, i);
        let e = log.series(Channel::E, i);
        assert!(q.iter().all(|x| (x - q0).abs() <= half + 0.02), "joint {i}");
        let v_max = ex.limits.velocity_max[i];
        assert!(qd.iter().all(|v| v.abs() <= 1.05 * v_max), "joint {i}");
        let u_max = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(u_max < 10.0, "joint {i}: {u_max} V");
        // It moves.
        let (lo, hi) = q
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        // (The paper's motor turns at most 15 deg/s: at 0.1 Hz that allows about ±24 deg,
        // and the command limit less.)
        assert!(hi - lo > 0.1, "joint {i}: {lo}..{hi}");
        let e_max = e.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        // The paper's PD follows it (its gains leave errors of a few degrees on this slow rig).
        assert!(e_max < 8f64.to_radians(), "joint {i}: {e_max} rad");
    }
}

#[test]
fn the_optimised_series_conditions_the_regressor_better_than_two_sinusoids() {
    // Two sinusoids within the same speed limit (12 deg at 0.13 Hz and 7 deg at 0.21 Hz: 9.8
    // and 9.2 deg/s against 15 deg/s).
    let paper = Scenario::builtin("paper").unwrap();
    let ex = excite(&paper, &settings()).unwrap();
    let text = paper.source.clone();
    let start = text.find("[trajectory.all]").unwrap();
    let end = text.find("[initial]").unwrap();
    let traj = "[[trajectory.joint]]\nkind = \"sinusoid\"\noffset_deg = 10.0\n\
                amplitude_deg = 12.0\nfrequency_hz = 0.13\n\n[[trajectory.joint]]\n\
                kind = \"sinusoid\"\noffset_deg = -10.0\namplitude_deg = 7.0\n\
                frequency_hz = 0.21\nphase_deg = 40.0\n\n";
    let sines = Scenario::from_toml(
        &format!("{}{traj}{}", &text[..start], &text[end..]),
        "sines",
    )
    .unwrap();
    let c_sines = condition(&sines, 10.0, 250);
    assert!(
        ex.reach.condition < c_sines / 2.0,
        "optimised {} vs sinusoids {c_sines}",
        ex.reach.condition
    );
    // More evaluations do not make it worse (the swarm keeps its best).
    let longer = excite(
        &paper,
        &ExciteSettings {
            budget: 4000,
            ..settings()
        },
    )
    .unwrap();
    assert!(longer.reach.condition <= ex.reach.condition * (1.0 + 1e-12));
}

#[test]
fn impossible_limits_are_refused_by_name() {
    let paper = Scenario::builtin("paper").unwrap();
    for (s, key) in [
        (
            ExciteSettings {
                position_min: Some(vec![0.5, 0.0]),
                position_max: Some(vec![0.2, 1.0]),
                ..settings()
            },
            "--position-min-deg",
        ),
        (
            ExciteSettings {
                velocity_max: Some(vec![1.0]),
                ..settings()
            },
            "--velocity-max-deg-s",
        ),
        (
            ExciteSettings {
                harmonics: 1,
                ..settings()
            },
            "--harmonics",
        ),
    ] {
        let e = excite(&paper, &s).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("--params {key}")) || e.contains(key),
            "{e}"
        );
    }
}
