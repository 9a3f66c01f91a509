//! One period of the control loop as `fuzzytrack control` runs it, without the plant: read a
//! sample, the safety supervisor's every check (the limits of
//! `scenarios/paper-pcidas6014.toml`), the reference, the FLC, the command limits, write, and
//! the period's row into the lock-free log ring. The hardware hands over a sample from memory
//! and takes the command; the ring is drained outside the timed periods.

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use fuzzytrack::hardware::{Applied, Hardware, HardwareError, Reading, Report, Sample};
use fuzzytrack::runtime;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{ControlLoop, Log};

/// An arm that follows slowly whatever it is told, in memory.
struct Memory {
    k: u64,
}

impl Hardware for Memory {
    fn name(&self) -> &str {
        "memory"
    }
    fn dof(&self) -> usize {
        2
    }
    fn activate(&mut self) -> Result<(), HardwareError> {
        self.k = 0;
        Ok(())
    }
    fn read(&mut self, s: &mut Sample) -> Result<Reading, HardwareError> {
        let q = 1e-7 * self.k as f64;
        s.k = self.k;
        for j in 0..2 {
            s.q_meas[j] = q;
            s.qd_est[j] = 1e-4;
            s.q[j] = q;
            s.qd[j] = 1e-4;
        }
        Ok(Reading::Fresh)
    }
    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        applied.dac.copy_from_slice(command);
        self.k += 1;
        Ok(Report::Now)
    }
    fn deactivate(&mut self, _safe: &[f64]) {}
}

fn cycle(c: &mut Criterion) {
    let text = include_str!("../../../scenarios/paper-pcidas6014.toml");
    let s = Scenario::from_toml(text, "paper-pcidas6014.toml").unwrap();
    let mut safety = s.safety.clone();
    assert!(safety.is_active());
    // Every check runs; the arm in memory does not follow the reference, so the tracking
    // limit is set where it never trips.
    safety.tracking_error_max = Some(vec![1e9; 2]);
    let named = s.controller("FLC").unwrap();
    let mut group = c.benchmark_group("control_cycle");
    group.bench_function("FLC, supervisor, ring", |b| {
        b.iter_custom(|iters| {
            let n = usize::try_from(iters).unwrap();
            let mut control =
                ControlLoop::new(2, s.trajectory.clone(), s.sim.period, n + 1, safety.clone())
                    .unwrap();
            let mut controller = named.build().unwrap();
            let mut hw = Memory { k: 0 };
            let (mut sink, mut drain) = runtime::ring(2, 4, 1024);
            let mut log = Log::with_capacity(2, 2048);
            control
                .start(controller.as_mut(), &mut hw, &mut sink)
                .unwrap();
            let names = drain.internal_names().unwrap_or(&[]);
            log.reset(names);
            let mut spent = Duration::ZERO;
            let mut done = 0;
            while done < n {
                let batch = (n - done).min(512);
                let t = Instant::now();
                for _ in 0..batch {
                    assert!(
                        control
                            .step(controller.as_mut(), &mut hw, &mut sink)
                            .is_none()
                    );
                }
                spent += t.elapsed();
                done += batch;
                if log.len() + 512 > log.capacity() {
                    log.reset(names);
                }
                drain.drain_into(&mut log);
            }
            assert_eq!(sink.dropped(), 0);
            spent
        });
    });
    group.finish();
}

criterion_group!(benches, cycle);
criterion_main!(benches);
