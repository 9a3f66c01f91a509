//! The C++ references of the benchmarks compute what the Rust code computes: the same textbook
//! run (final state and every logged sample) and the same controller updates. Run with
//! `cargo test -p fuzzytrack-bench` (the bench crate is not part of the plain `cargo test`).
//!
//! The two sides share no code, only the scenario's numbers: the C++ loop has its own closed
//! form of the arm, reference, FLC and RK4. They cannot agree to the bit (`std::tanh` against
//! the one-exponential tanh of `fuzzytrack::numeric`, a different order of operations in the
//! reference polynomial), so the run is compared to 1e-12 (they agree to about 1e-14 on this
//! machine); a change of the drive gain by one part in a million moves the C++ run's final
//! state by 1e-9 and its log by 4e-5 (checked below).

use fuzzytrack::control::{ControlInput, Controller, Flc, FlcGains, Pd, PdGains};
use fuzzytrack::sim::Channel;
use fuzzytrack_bench::{cpp, textbook};

const RUN_TOLERANCE: f64 = 1e-12;

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn textbook_run_matches_the_cpp_loop() {
    let scenario = textbook::scenario();
    let p = textbook::cpp_parameters(&scenario).unwrap();
    assert_eq!(p.samples, 10_000);
    let mut log = vec![0.0; cpp::LOG_WIDTH * p.samples];
    let x_cpp = cpp::textbook_flc(&p, Some(&mut log));

    let mut sim = scenario.simulation();
    let mut flc = scenario.controller("FLC").unwrap().build().unwrap();
    assert!(sim.run(flc.as_mut()).unwrap().is_completed());
    let x_rust = &sim.state()[..4];
    // The run goes somewhere: from (10°, -10°) at rest to near the reference's 45°.
    assert!(x_rust[0] > 0.7 && x_rust[1] > 0.7, "final state {x_rust:?}");
    let d = max_difference(&x_cpp, x_rust);
    assert!(
        d < RUN_TOLERANCE,
        "final states differ by {d:e}: C++ {x_cpp:?}, Rust {x_rust:?}"
    );

    let rust = sim.log();
    assert_eq!(rust.len(), p.samples);
    let column = |k: usize| -> Vec<f64> { log.chunks(cpp::LOG_WIDTH).map(|r| r[k]).collect() };
    assert_eq!(column(0), rust.time(), "sample times");
    for (i, (q_ref, q, qd, u)) in [(1, 3, 5, 7), (2, 4, 6, 8)].into_iter().enumerate() {
        for (k, channel) in [
            (q_ref, Channel::QRef),
            (q, Channel::Q),
            (qd, Channel::Qd),
            (u, Channel::Command),
        ] {
            let d = max_difference(&column(k), rust.series(channel, i));
            assert!(
                d < RUN_TOLERANCE,
                "{channel:?} of joint {i} differs by {d:e}"
            );
        }
    }
}

#[test]
fn the_cpp_loops_log_in_rust_keeps_the_full_logs_values() {
    // `CppLog` (the benchmark's `fuzzytrack_cpp_log`) keeps the C++ loop's 9 values per
    // sample, which are the full log's to the bit: a sink that reads less does not change the
    // run.
    let scenario = textbook::scenario();
    let p = textbook::cpp_parameters(&scenario).unwrap();
    let mut sim = scenario.simulation();
    let mut flc = scenario.controller("FLC").unwrap().instantiate().unwrap();
    let mut small = textbook::CppLog::with_capacity(p.samples);
    let outcome = sim.run_into(&mut flc, &mut small, None).unwrap();
    assert_eq!(sim.run(&mut flc).unwrap(), outcome);
    let log = sim.log();
    assert_eq!(small.rows().len(), cpp::LOG_WIDTH * log.len());
    let column = |k: usize| -> Vec<u64> {
        small
            .rows()
            .chunks(cpp::LOG_WIDTH)
            .map(|r| r[k].to_bits())
            .collect()
    };
    let bits = |s: &[f64]| -> Vec<u64> { s.iter().map(|v| v.to_bits()).collect() };
    assert_eq!(column(0), bits(log.time()));
    for (k, channel) in [Channel::QRef, Channel::Q, Channel::Qd, Channel::Command]
        .into_iter()
        .enumerate()
    {
        for i in 0..2 {
            assert_eq!(
                column(1 + 2 * k + i),
                bits(log.series(channel, i)),
                "{channel:?} of joint {i}"
            );
        }
    }
}

#[test]
fn the_run_tolerance_catches_a_one_ppm_change() {
    let p = textbook::cpp_parameters(&textbook::scenario()).unwrap();
    let mut changed = p;
    changed.drive_gain *= 1.0 + 1e-6;
    let d = max_difference(
        &cpp::textbook_flc(&p, None),
        &cpp::textbook_flc(&changed, None),
    );
    assert!(
        d > 100.0 * RUN_TOLERANCE,
        "a 1 ppm gain change moves the run by {d:e} only"
    );
}

#[test]
fn a_scenario_the_cpp_loop_does_not_implement_is_refused() {
    let mut s = textbook::scenario();
    s.sim.substeps = 4;
    assert!(textbook::cpp_parameters(&s).is_err());
    assert!(textbook::cpp_parameters(&fuzzytrack::scenario::Scenario::paper()).is_err());
}

/// Inputs over the FLC's whole range: saturated, linear and zero errors of both signs.
fn inputs() -> Vec<[f64; 8]> {
    let values = [-3.0, -0.4, -0.05, -1e-4, 0.0, 2e-5, 0.03, 0.5, 7.0];
    let mut out = Vec::new();
    for &a in &values {
        for &b in &values {
            // q_ref, qd_ref, q_meas, qd_est for two joints.
            out.push([
                0.2,
                0.1 * a,
                0.2 - a,
                0.1 * a - 30.0 * b,
                -0.1,
                b,
                -0.1 + b,
                -a,
            ]);
        }
    }
    out
}

fn control_input(v: &[f64; 8]) -> ControlInput<'_> {
    ControlInput {
        t: 0.0,
        dt: 1e-3,
        q_ref: &v[0..2],
        qd_ref: &v[2..4],
        qdd_ref: &v[0..2],
        q_meas: &v[4..6],
        qd_est: &v[6..8],
    }
}

#[test]
fn flc_updates_agree() {
    let g = FlcGains::paper();
    let reference = cpp::Flc::new(&g.a_u, &g.a_ep, &g.a_ev);
    let mut flc = Flc::new(g.clone()).unwrap();
    let (mut u_std, mut u_exp, mut u) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for v in inputs() {
        let input = control_input(&v);
        reference.update_std_tanh(&input, &mut u_std);
        reference.update_one_exp(&input, &mut u_exp);
        flc.update(&input, &mut u);
        for i in 0..2 {
            // Two tanh of absolute error below 4e-16 each (`fuzzytrack::numeric::tanh`; the
            // C library's are more accurate), scaled by a_u = 5.
            let bound = 2.0 * 4e-16 * g.a_u[i] + f64::EPSILON * u[i].abs();
            assert!(
                (u[i] - u_std[i]).abs() <= bound,
                "{v:?}: {} vs {}",
                u[i],
                u_std[i]
            );
            assert!(
                (u[i] - u_exp[i]).abs() <= bound,
                "{v:?}: {} vs {}",
                u[i],
                u_exp[i]
            );
        }
    }
}

#[test]
fn pd_updates_agree_to_the_bit() {
    let g = PdGains::paper();
    let reference = cpp::Pd::new(&g.kp, &g.kd);
    let mut pd = Pd::new(g).unwrap();
    let (mut u_cpp, mut u) = ([0.0; 2], [0.0; 2]);
    for v in inputs() {
        let input = control_input(&v);
        reference.update(&input, &mut u_cpp);
        pd.update(&input, &mut u);
        assert_eq!(u, u_cpp, "{v:?}");
    }
}
