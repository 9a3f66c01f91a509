//! One evaluation of a tune: a candidate's gains set by key path on the paper's scenario
//! (twin), the scenario validated and built, one 10 s closed-loop run and its measures; and
//! the scenario-building part alone, to show what the tune adds to a plain run.
//!
//! The README's figures for whole tunes are timed CLI runs: `time fuzzytrack tune paper
//! --controller FLC --budget 500 ...` and `... --all --robust robustness --trials 16 ...`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fuzzytrack::scenario::Scenario;
use fuzzytrack::tune::setup::{self, TuneOptions};
use fuzzytrack::tune::{Problem, Statistic};

fn problem(name: &str) -> Problem {
    let options = TuneOptions {
        controllers: vec![name.into()],
        objective: None,
        constraints: Some(vec!["max(tv) <= 200".into()]),
        bounds: Vec::new(),
        statistic: Statistic::Mean,
        ideal: false,
        span_decades: None,
    };
    setup::problems(&Scenario::paper(), None, &options, None)
        .unwrap()
        .remove(0)
}

fn evaluation(c: &mut Criterion) {
    let mut group = c.benchmark_group("tune_evaluation");
    group.sample_size(20);
    for name in ["PD", "FLC", "CTC", "SMC"] {
        let p = problem(name);
        let start: Vec<f64> = p.params.iter().map(|q| q.start).collect();
        group.bench_function(format!("{name} twin 10 s"), |b| {
            b.iter(|| black_box(p.combine(&[p.run_case(black_box(&start), 0)])));
        });
    }
    let p = problem("FLC");
    let start: Vec<f64> = p.params.iter().map(|q| q.start).collect();
    group.bench_function("candidate scenario (set gains, validate, build)", |b| {
        b.iter(|| black_box(p.scenario(black_box(&start), 0).unwrap()));
    });
    group.finish();
}

criterion_group!(benches, evaluation);
criterion_main!(benches);
