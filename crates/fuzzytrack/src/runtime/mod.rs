//! The real-time runtime: the same [`ControlLoop`] as in simulation, run against the wall
//! clock and real hardware (`fuzzytrack control`).
//!
//! ```text
//! set-up      mlockall, SCHED_FIFO, CPU affinity          (setup; enforce / warn / ignore)
//! each cycle  sleep to the absolute deadline start + k T   (clock; clock_nanosleep ABSTIME)
//!             -- or wait for the plant's sample when the plant owns the clock (UDP)
//!             read -> supervise -> controller -> write -> row into the ring
//!             lateness, compute time, round trip into preallocated histograms   (stats)
//!             an overrun skips ahead to the next deadline still to come; the periods
//!             jumped over are counted and the twin integrates them under the held command
//! drain       another thread moves rows from the lock-free ring into the Log    (ring)
//! stop        a signal sets a flag; the next cycle sends the safe command and ends the run
//! ```
//!
//! Nothing in a cycle allocates, locks or blocks on anything but the hardware itself (see
//! `tests/runtime_allocation.rs`).

pub mod clock;
pub mod ring;
pub mod setup;
pub mod stats;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

pub use clock::{Pacer, now_ns, sleep_until_ns};
pub use ring::{RingDrain, RingSink, ring};
pub use setup::{RtConfig, RtItem, RtPolicy, RtReport};
pub use stats::{Histogram, TimingStats};

use crate::control::Controller;
use crate::hardware::Hardware;
use crate::sim::{ControlLoop, Log, LogSink, Outcome, ReadPhase, StartError, StopReason};

/// Runs `control` against `hardware` in real time until the run ends or `stop` holds a signal
/// number (then the safe command is sent and the outcome is [`Outcome::Stopped`]). Records the
/// timing in `stats`. The calling thread is the control thread: apply [`setup::apply`] to it
/// first.
///
/// # Errors
/// A [`StartError`] when the run cannot start (nothing ran).
pub fn run<C, H, S>(
    control: &mut ControlLoop,
    controller: &mut C,
    hardware: &mut H,
    sink: &mut S,
    stats: &mut TimingStats,
    stop: &AtomicI32,
) -> Result<Outcome, StartError>
where
    C: Controller + ?Sized,
    H: Hardware + ?Sized,
    S: LogSink + ?Sized,
{
    control.start(controller, hardware, sink)?;
    Ok(cycles(control, controller, hardware, sink, stats, stop))
}

/// The cycles of a started run (see [`run`]). Does not allocate.
pub fn cycles<C, H, S>(
    control: &mut ControlLoop,
    controller: &mut C,
    hardware: &mut H,
    sink: &mut S,
    stats: &mut TimingStats,
    stop: &AtomicI32,
) -> Outcome
where
    C: Controller + ?Sized,
    H: Hardware + ?Sized,
    S: LogSink + ?Sized,
{
    let period = stats.period_ns;
    let plant_paced = hardware.paces();
    let mut pacer = Pacer::new(now_ns() + period, period);
    let mut last_arrival: Option<i64> = None;
    loop {
        let signal = stop.load(Ordering::Relaxed);
        if signal != 0 {
            let outcome = Outcome::Stopped {
                time: control.next_time(),
                reason: StopReason::Signal { signal },
            };
            return control.stop(hardware, sink, outcome);
        }
        let woke = if plant_paced {
            None
        } else {
            stats.lateness.record(pacer.wait());
            Some(now_ns())
        };
        match control.read(hardware, sink) {
            ReadPhase::Ended(outcome) => return outcome,
            ReadPhase::Stale => {
                if !plant_paced {
                    pacer.advance(now_ns());
                }
                continue;
            }
            ReadPhase::Fresh => {}
        }
        let arrived = now_ns();
        if plant_paced {
            if let Some(last) = last_arrival {
                stats.arrival_jitter.record((arrived - last - period).abs());
            }
            last_arrival = Some(arrived);
        }
        let ended = control.update(controller, hardware, sink);
        let done = now_ns();
        stats.compute.record(done - woke.unwrap_or(arrived));
        if let Some(rt) = hardware.round_trip_ns() {
            stats.round_trip.record(rt);
        }
        let cycle = stats.cycles;
        stats.cycles += 1;
        if let Some(outcome) = ended {
            return outcome;
        }
        if !plant_paced {
            // Periods past the end of the run are not missed: the run is over.
            let left = (control.samples() as u64).saturating_sub(control.next_k());
            let missed = pacer.advance(done).min(left);
            if missed > 0 {
                stats.overrun(cycle, missed);
                if let Err(e) = hardware.skip(missed) {
                    return control.fail(hardware, sink, e);
                }
            }
        }
    }
}

/// Drains `drain` into `log` on a thread of its own every `interval`, until `done` is set and
/// the ring is empty; returns the log.
#[must_use]
pub fn spawn_drain(
    mut drain: RingDrain,
    mut log: Log,
    done: Arc<AtomicBool>,
    interval: std::time::Duration,
) -> std::thread::JoinHandle<(Log, RingDrain)> {
    std::thread::Builder::new()
        .name("fuzzytrack-log".into())
        .spawn(move || {
            // The run opens the sink before its first row: the names come first.
            let names = loop {
                if let Some(names) = drain.internal_names() {
                    break names;
                }
                if done.load(Ordering::Acquire) {
                    break &[][..];
                }
                std::thread::sleep(interval);
            };
            log.begin(log.dof(), names);
            loop {
                let finished = done.load(Ordering::Acquire);
                drain.drain_into(&mut log);
                if finished {
                    drain.drain_into(&mut log);
                    return (log, drain);
                }
                std::thread::sleep(interval);
            }
        })
        .expect("a thread for the log")
}
