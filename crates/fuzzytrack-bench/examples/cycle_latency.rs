//! The distribution of one control period's compute time, cycle by cycle: what criterion's
//! `control_cycle` bench (a mean over batches) does not show. The period is the one
//! `fuzzytrack control` runs, without I/O: read a sample from memory, every check of the safety
//! supervisor (the limits of `scenarios/paper-pcidas6014.toml`, untouched), the reference, the
//! FLC, the command limits, the write, and the period's row into the lock-free log ring.
//!
//! The samples are those of a twin run of the same scenario with the same FLC, recorded once
//! before timing, so that the supervisor sees the arm's real positions, velocities and
//! tracking errors (and never trips) and the FLC computes the commands it computed against the
//! twin. The recorded run is replayed, restarted at its end, until enough periods are timed.
//!
//! Each period is timed with `Instant` (the monotonic clock); the median cost of an empty pair
//! of clock reads is measured first and subtracted. The ring is drained into a log between
//! timed periods (a real-time runner drains it on another thread). A counting allocator checks
//! that the measured phase allocates nothing, and a last, untimed run checks that the replay
//! computes the twin run's commands to the bit.
//!
//! `taskset -c 1 target/release/examples/cycle_latency [CYCLES] [WARMUP]`
//! (defaults 1 000 000 and 100 000).

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use fuzzytrack::hardware::{Applied, Hardware, HardwareError, Reading, Report, Sample};
use fuzzytrack::runtime;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, Log, Outcome};

/// The system allocator, counting allocations.
struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Values per recorded period: q_meas, qd_est, q, qd, dac, drive, current, each per joint.
const FIELDS: usize = 7;

/// A recorded twin run, handed back period by period.
struct Replay {
    dof: usize,
    /// Period `k`'s values at `k * FIELDS * dof`, field by field.
    rows: Vec<f64>,
    samples: u64,
    k: u64,
}

impl Replay {
    fn record(log: &Log) -> Self {
        let dof = log.dof();
        let samples = log.len();
        let fields = [
            Channel::QMeas,
            Channel::QdEst,
            Channel::Q,
            Channel::Qd,
            Channel::Dac,
            Channel::Drive,
            Channel::Current,
        ];
        let mut rows = Vec::with_capacity(samples * FIELDS * dof);
        for k in 0..samples {
            for channel in fields {
                for j in 0..dof {
                    rows.push(log.series(channel, j)[k]);
                }
            }
        }
        Self {
            dof,
            rows,
            samples: samples as u64,
            k: 0,
        }
    }

    fn row(&self, k: u64, field: usize) -> &[f64] {
        let n = self.dof;
        let at = (usize::try_from(k).expect("fits") * FIELDS + field) * n;
        &self.rows[at..at + n]
    }
}

impl Hardware for Replay {
    fn name(&self) -> &str {
        "replay"
    }
    fn dof(&self) -> usize {
        self.dof
    }
    fn activate(&mut self) -> Result<(), HardwareError> {
        self.k = 0;
        Ok(())
    }
    fn read(&mut self, s: &mut Sample) -> Result<Reading, HardwareError> {
        let k = self.k.min(self.samples - 1);
        s.k = self.k;
        s.q_meas.copy_from_slice(self.row(k, 0));
        s.qd_est.copy_from_slice(self.row(k, 1));
        s.q.copy_from_slice(self.row(k, 2));
        s.qd.copy_from_slice(self.row(k, 3));
        if k == 0 {
            s.applied.clear();
        } else {
            s.applied.dac.copy_from_slice(self.row(k - 1, 4));
            s.applied.drive.copy_from_slice(self.row(k - 1, 5));
            s.applied.current.copy_from_slice(self.row(k - 1, 6));
        }
        Ok(Reading::Fresh)
    }
    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        let k = self.k.min(self.samples - 1);
        applied.dac.copy_from_slice(self.row(k, 4));
        applied.drive.copy_from_slice(self.row(k, 5));
        applied.current.copy_from_slice(self.row(k, 6));
        black_box(command);
        self.k += 1;
        Ok(Report::Now)
    }
    fn deactivate(&mut self, _safe: &[f64]) {}
}

/// The `p`-quantile of sorted `v` (nearest rank).
fn quantile(v: &[u64], p: f64) -> u64 {
    let rank = (p * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cycles: usize = args
        .get(1)
        .map_or(1_000_000, |s| s.parse().expect("CYCLES"));
    let warmup: usize = args.get(2).map_or(100_000, |s| s.parse().expect("WARMUP"));
    assert!(cycles > 0, "CYCLES must be positive");

    let text = include_str!("../../../scenarios/paper-pcidas6014.toml");
    let s = Scenario::from_toml(text, "paper-pcidas6014.toml").expect("the rig's scenario");
    assert!(s.safety.is_active());
    let named = s.controller("FLC").expect("the scenario's FLC");

    // The samples: one twin run of the scenario with the FLC, under the same supervisor.
    let mut sim = s.simulation();
    let mut flc = named.build().expect("FLC");
    let outcome = sim.run(flc.as_mut()).expect("twin run");
    assert_eq!(outcome, Outcome::Completed, "the twin run must complete");
    let mut hw = Replay::record(sim.log());
    let twin_commands: Vec<Vec<f64>> = (0..2)
        .map(|j| sim.log().series(Channel::Command, j).to_vec())
        .collect();
    drop(sim);

    // The loop as the bench builds it, with the scenario's own limits.
    let mut control = s.control_loop();
    let mut controller = named.build().expect("FLC");
    let (mut sink, mut drain) = runtime::ring(2, 4, 1024);
    let mut log = Log::with_capacity(2, 2048);
    let mut spent = vec![0_u64; cycles];
    let mut overhead = vec![0_u64; cycles.min(1_000_000)];

    // Timer overhead: empty pairs of clock reads.
    for o in &mut overhead {
        let t = Instant::now();
        *o = t.elapsed().as_nanos() as u64;
    }
    overhead.sort_unstable();
    let timer = quantile(&overhead, 0.5);

    let mut runs = 0_u64;
    let mut run_cycles = |n: usize, out: Option<&mut [u64]>| {
        let mut out = out;
        let mut running = false;
        let mut since_drain = 0;
        for i in 0..n {
            if !running {
                control
                    .start(controller.as_mut(), &mut hw, &mut sink)
                    .expect("start");
                log.reset(drain.internal_names().unwrap_or(&[]));
                running = true;
            }
            let t = Instant::now();
            let ended = control.step(controller.as_mut(), &mut hw, &mut sink);
            let dt = t.elapsed().as_nanos() as u64;
            if let Some(o) = out.as_deref_mut() {
                o[i] = dt;
            }
            if let Some(outcome) = ended {
                assert_eq!(
                    outcome,
                    Outcome::Completed,
                    "the replayed run must complete"
                );
                running = false;
                runs += 1;
            }
            since_drain += 1;
            if since_drain == 512 || !running {
                if log.len() + 512 > log.capacity() {
                    log.reset(drain.internal_names().unwrap_or(&[]));
                }
                drain.drain_into(&mut log);
                since_drain = 0;
            }
        }
    };
    run_cycles(warmup, None);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    run_cycles(cycles, Some(&mut spent));
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(sink.dropped(), 0, "the ring dropped rows");

    // The replay is the twin run: one more run, untimed and logged whole, computes the
    // twin's commands to the bit.
    let mut whole = Log::with_capacity(2, control.samples());
    control
        .start(controller.as_mut(), &mut hw, &mut sink)
        .expect("start");
    whole.reset(drain.internal_names().unwrap_or(&[]));
    let mut k = 0;
    while control
        .step(controller.as_mut(), &mut hw, &mut sink)
        .is_none()
    {
        k += 1;
        if k % 512 == 0 {
            drain.drain_into(&mut whole);
        }
    }
    drain.drain_into(&mut whole);
    for (j, twin) in twin_commands.iter().enumerate() {
        assert_eq!(
            whole.series(Channel::Command, j),
            twin.as_slice(),
            "the replay's commands differ from the twin run's (joint {j})"
        );
    }

    spent.sort_unstable();
    let net = |p: f64| quantile(&spent, p).saturating_sub(timer);
    println!(
        "one control period (FLC, supervisor, ring log), {cycles} periods after {warmup} of \
         warm-up, {runs} completed runs of {} periods; clock-pair overhead subtracted",
        control.samples()
    );
    println!(
        "net [ns]: min {} / median {} / p99 {} / p99.9 {} / max {}",
        net(0.0),
        net(0.5),
        net(0.99),
        net(0.999),
        net(1.0)
    );
    println!(
        "raw [ns]: min {} / median {} / p99 {} / p99.9 {} / max {}",
        quantile(&spent, 0.0),
        quantile(&spent, 0.5),
        quantile(&spent, 0.99),
        quantile(&spent, 0.999),
        quantile(&spent, 1.0)
    );
    println!(
        "clock pair [ns] ({} pairs): min {} / median {timer} / p99 {}",
        overhead.len(),
        quantile(&overhead, 0.0),
        quantile(&overhead, 0.99)
    );
    println!(
        "commands the supervisor limited in the last run: {}",
        control.supervisor().clamped()
    );
    println!("allocations while timing: {allocations}");
    assert_eq!(allocations, 0, "the timed loop allocated");
}
