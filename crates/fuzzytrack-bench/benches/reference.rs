//! Each Rust target next to its hand-written C++ reference (`cpp/reference.cpp`, -O3), in one
//! run on the same machine:
//!
//! - `reference_textbook_flc_10s`: the textbook plant of `scenarios/textbook.toml` (the
//!   paper's arm in closed form, torque drives, exact sensors, FLC, one RK4 step per 1 ms
//!   period), 10 000 periods. The C++ loop keeps 9 values per period (t, q_ref, q, qd,
//!   command); `fuzzytrack_cpp_log` keeps the same 9 in a flat row buffer
//!   ([`textbook::CppLog`]), `fuzzytrack_full_log` the whole 29-value log of every run.
//! - `reference_flc_update`: one FLC update of two joints, against C++ with `std::tanh` and with
//!   a one-exponential tanh.
//! - `reference_pd_update`: one PD update of two joints.
//!
//! `tests/cpp_reference.rs` checks that both sides compute the same thing.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fuzzytrack::control::{ControlInput, Controller};
use fuzzytrack::scenario::{ControllerSpec, Scenario};
use fuzzytrack_bench::{cpp, textbook};

fn textbook_loop(c: &mut Criterion) {
    let scenario = textbook::scenario();
    let p = textbook::cpp_parameters(&scenario).unwrap();
    let mut group = c.benchmark_group("reference_textbook_flc_10s");
    group
        .sample_size(30)
        .throughput(Throughput::Elements(p.samples as u64));
    let mut log = vec![0.0; cpp::LOG_WIDTH * p.samples];
    group.bench_function("cpp", |b| {
        b.iter(|| black_box(cpp::textbook_flc(black_box(&p), Some(&mut log))))
    });
    // The controller as `compare`, `run` and `sweep` call it: through the scenario's enum, no
    // vtable.
    let mut sim = scenario.simulation();
    let mut flc = scenario.controller("FLC").unwrap().instantiate().unwrap();
    group.bench_function("fuzzytrack_cpp_log", |b| {
        let mut log = textbook::CppLog::with_capacity(p.samples);
        b.iter(|| black_box(sim.run_into(&mut flc, &mut log, None).unwrap()))
    });
    group.bench_function("fuzzytrack_full_log", |b| {
        b.iter(|| black_box(sim.run(&mut flc).unwrap()))
    });
    group.finish();
}

/// A fixed sampling instant of two joints, with the errors away from zero.
struct Sample {
    q_ref: [f64; 2],
    qd_ref: [f64; 2],
    qdd_ref: [f64; 2],
    q_meas: [f64; 2],
    qd_est: [f64; 2],
}

const SAMPLE: Sample = Sample {
    q_ref: [0.3, 0.31],
    qd_ref: [0.1, 0.11],
    qdd_ref: [0.01, 0.012],
    q_meas: [0.29, 0.315],
    qd_est: [0.12, 0.09],
};

fn input(s: &Sample) -> ControlInput<'_> {
    ControlInput {
        t: 1.0,
        dt: 1e-3,
        q_ref: black_box(&s.q_ref),
        qd_ref: black_box(&s.qd_ref),
        qdd_ref: black_box(&s.qdd_ref),
        q_meas: black_box(&s.q_meas),
        qd_est: black_box(&s.qd_est),
    }
}

fn flc_update(c: &mut Criterion) {
    let scenario = Scenario::paper();
    let named = scenario.controller("FLC").unwrap();
    let ControllerSpec::Flc(g) = &named.spec else {
        unreachable!("the paper's FLC")
    };
    let reference = cpp::Flc::new(&g.a_u, &g.a_ep, &g.a_ev);
    let mut group = c.benchmark_group("reference_flc_update");
    group.throughput(Throughput::Elements(2));
    let mut u = [0.0; 2];
    group.bench_function("cpp_std_tanh", |b| {
        b.iter(|| {
            reference.update_std_tanh(&input(&SAMPLE), &mut u);
            black_box(u)
        })
    });
    group.bench_function("cpp_one_exp_tanh", |b| {
        b.iter(|| {
            reference.update_one_exp(&input(&SAMPLE), &mut u);
            black_box(u)
        })
    });
    let mut flc = named.instantiate().unwrap();
    group.bench_function("fuzzytrack", |b| {
        b.iter(|| {
            flc.update(&input(&SAMPLE), &mut u);
            black_box(u)
        })
    });
    group.finish();
}

fn pd_update(c: &mut Criterion) {
    let scenario = Scenario::paper();
    let named = scenario.controller("PD").unwrap();
    let ControllerSpec::Pd(g) = &named.spec else {
        unreachable!("the paper's PD")
    };
    let reference = cpp::Pd::new(&g.kp, &g.kd);
    let mut group = c.benchmark_group("reference_pd_update");
    group.throughput(Throughput::Elements(2));
    let mut u = [0.0; 2];
    group.bench_function("cpp", |b| {
        b.iter(|| {
            reference.update(&input(&SAMPLE), &mut u);
            black_box(u)
        })
    });
    let mut pd = named.instantiate().unwrap();
    group.bench_function("fuzzytrack", |b| {
        b.iter(|| {
            pd.update(&input(&SAMPLE), &mut u);
            black_box(u)
        })
    });
    group.finish();
}

criterion_group!(benches, textbook_loop, flc_update, pd_update);
criterion_main!(benches);
