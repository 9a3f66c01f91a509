//! Identification from logs: the joint-torque regressor at one state (paper arm, PUMA 560,
//! Panda), and on a 60 s log of the paper's twin (60 000 samples at 1 ms, the excitation of
//! `fuzzytrack excite paper --periods 6`): one open-loop playback of the twin, the whole
//! output-error fit of five rig parameters (the target: under 10 s on the 2-core
//! machine), and the inertial linear least squares.
//!
//! `cargo bench -p fuzzytrack-bench --bench identify -- --warm-up-time 1 --measurement-time 5`
//!
//! The fit runs the playbacks of each Jacobian in parallel (rayon), so on a shared machine its
//! wall time depends on the load; the README gives its CPU time beside it.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fuzzytrack::identify::{
    FitSettings, InertialSettings, InitialMode, ParamSpec, RunLog, Twin, fit, fit_inertial,
};
use fuzzytrack::model::InertialRegressor;
use fuzzytrack::model::builtin;
use fuzzytrack::model::chain::nalgebra::DMatrix;
use fuzzytrack::scenario::{PAPER, Scenario};

/// The excitation `fuzzytrack excite paper --periods 6` designs (docs/identification.md).
const FOURIER: &str = include_str!("../../fuzzytrack/tests/data/paper-fourier-excitation.toml");

/// The paper's scenario on the 60 s excitation.
fn excited_paper() -> Scenario {
    let text = PAPER.replace(
        "duration = 10.0             # [s] [paper] 0 -> 45 deg in 10 s",
        "duration = 60.0",
    );
    let start = text
        .find("[trajectory.all]")
        .expect("paper.toml has [trajectory.all]");
    let end = text.find("[metrics]").expect("paper.toml has [metrics]");
    let text = format!("{}{FOURIER}{}", &text[..start], &text[end..]);
    Scenario::from_toml(&text, "excited-paper").expect("the excited paper scenario loads")
}

/// The PD's 60 s log of the twin.
fn log(s: &Scenario) -> RunLog {
    let mut sim = s.simulation();
    let mut c = s
        .controller("PD")
        .expect("paper has PD")
        .build()
        .expect("PD builds");
    let outcome = sim.run(&mut c).expect("the run starts");
    assert!(outcome.is_completed(), "{outcome}");
    RunLog::from_sim(sim.log(), "excited-paper-PD")
}

fn state(n: usize, k: f64) -> Vec<f64> {
    (0..n).map(|i| k * ((i as f64 + 1.0) * 0.7).sin()).collect()
}

fn regressor(c: &mut Criterion) {
    let mut group = c.benchmark_group("regressor");
    for name in ["paper-2link", "puma560", "panda"] {
        let chain = builtin::load(name).expect("built-in robots load");
        let n = chain.dof();
        let mut data = chain.make_data();
        let (q, qd, qdd) = (state(n, 1.0), state(n, 0.5), state(n, 2.0));
        let mut y = DMatrix::zeros(n, chain.inertial_param_count());
        group.bench_function(name, |b| {
            b.iter(|| {
                chain.regressor(
                    &mut data,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    &mut y,
                );
                black_box(&y);
            });
        });
    }
    group.finish();
}

fn identify(c: &mut Criterion) {
    let s = excited_paper();
    let log = log(&s);
    let logs = std::slice::from_ref(&log);
    let specs: Vec<ParamSpec> = [
        "rig.all.drive.gain=2.3",
        "rig.all.motor.rotor_inertia=2.1e-7",
        "rig.all.friction.coulomb=0.095",
        "rig.joint[0].sensor.offset_volts=0.004",
        "rig.joint[1].sensor.offset_volts=-0.004",
    ]
    .iter()
    .map(|k| k.parse().expect("the keys parse"))
    .collect();
    let twin = Twin::new(&s, None, &specs, InitialMode::Scenario).expect("the twin builds");
    let start = twin.start();
    let mut group = c.benchmark_group("identify_60s_log");
    group.sample_size(10);
    group.bench_function("one playback of the twin", |b| {
        b.iter(|| black_box(twin.simulate(black_box(&start), &log).expect("it runs")));
    });
    group.bench_function("inertial least squares", |b| {
        b.iter(|| {
            black_box(fit_inertial(&s, logs, &InertialSettings::default()).expect("it fits"))
        });
    });
    group.bench_function("output error, 5 rig parameters", |b| {
        b.iter(|| black_box(fit(&twin, logs, &FitSettings::default()).expect("it fits")));
    });
    group.finish();
}

criterion_group!(benches, regressor, identify);
criterion_main!(benches);
