//! The real-time cycle allocates nothing: a counting allocator (per thread) watches every
//! cycle of a wall-clock-paced run of each controller of the paper's experiment, the log
//! going through the lock-free ring, with the safety supervisor on.

use std::cell::Cell;
use std::sync::atomic::AtomicI32;

use fuzzytrack::hardware::Twin;
use fuzzytrack::runtime::{self, TimingStats};
use fuzzytrack::safety::SafetyConfig;
use fuzzytrack::scenario::Scenario;

mod alloc_common;
use alloc_common::allocations;

#[test]
fn real_time_cycles_allocate_nothing() {
    let mut s = Scenario::paper();
    s.sim.duration = 0.05;
    let d = f64::to_radians;
    s.safety = SafetyConfig {
        position_max: Some(vec![d(150.0); 2]),
        command_max: Some(vec![8.0; 2]),
        command_slew_max: Some(vec![1e4; 2]),
        sensor_jump_max: Some(vec![d(5.0); 2]),
        watchdog_periods: Some(3),
        ..SafetyConfig::default()
    };
    for c in &s.controllers {
        let mut twin = Twin::new(
            s.robot.clone(),
            s.rig.clone(),
            s.initial.clone(),
            s.sim.clone(),
        )
        .unwrap();
        let mut control = s.control_loop();
        let mut controller = c.build().unwrap();
        let (mut sink, mut drain) = runtime::ring(2, 4, 1000);
        let mut stats = TimingStats::new(1_000_000);
        let stop = AtomicI32::new(0);
        control
            .start(controller.as_mut(), &mut twin, &mut sink)
            .unwrap();
        let before = allocations();
        let outcome = runtime::cycles(
            &mut control,
            controller.as_mut(),
            &mut twin,
            &mut sink,
            &mut stats,
            &stop,
        );
        let after = allocations();
        assert_eq!(after - before, 0, "{}: {outcome}", c.name);
        assert!(outcome.is_completed(), "{}: {outcome}", c.name);
        // Every cycle's row went through the ring (none dropped) and reads back in order.
        let mut log = fuzzytrack::sim::Log::with_capacity(2, s.sim.samples());
        fuzzytrack::sim::LogSink::begin(&mut log, 2, controller.internal_names());
        let rows = drain.drain_into(&mut log);
        assert_eq!(sink.dropped(), 0);
        // Periods skipped after an overrun (a loaded machine) have no row.
        assert!(rows as u64 + stats.missed_periods == 50, "{rows}");
        assert!(log.time().windows(2).all(|w| w[1] > w[0]));
    }
}

/// The controller's end of a UDP link that ends the run after `limit` fresh samples (by
/// raising `stop`, as a signal would), so that the test counts cycles, not wall-clock time,
/// and counts the round trips the rig reported, to check what the runtime recorded.
struct StopAfter<'a, H> {
    inner: H,
    limit: u64,
    fresh: u64,
    round_trips: Cell<u64>,
    stop: &'a AtomicI32,
}

impl<H: fuzzytrack::hardware::Hardware> fuzzytrack::hardware::Hardware for StopAfter<'_, H> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn has_truth(&self) -> bool {
        self.inner.has_truth()
    }
    fn paces(&self) -> bool {
        self.inner.paces()
    }
    fn activate(&mut self) -> Result<(), fuzzytrack::hardware::HardwareError> {
        self.inner.activate()
    }
    fn read(
        &mut self,
        sample: &mut fuzzytrack::hardware::Sample,
    ) -> Result<fuzzytrack::hardware::Reading, fuzzytrack::hardware::HardwareError> {
        let r = self.inner.read(sample)?;
        if r == fuzzytrack::hardware::Reading::Fresh {
            self.fresh += 1;
            if self.fresh == self.limit {
                self.stop
                    .store(STOP_SIGNAL, std::sync::atomic::Ordering::Relaxed);
            }
        }
        Ok(r)
    }
    fn write(
        &mut self,
        command: &[f64],
        applied: &mut fuzzytrack::hardware::Applied,
    ) -> Result<fuzzytrack::hardware::Report, fuzzytrack::hardware::HardwareError> {
        self.inner.write(command, applied)
    }
    fn last_applied(&mut self, applied: &mut fuzzytrack::hardware::Applied) {
        self.inner.last_applied(applied);
    }
    fn round_trip_ns(&self) -> Option<i64> {
        let rt = self.inner.round_trip_ns();
        if rt.is_some() {
            self.round_trips.set(self.round_trips.get() + 1);
        }
        rt
    }
    fn deactivate(&mut self, safe: &[f64]) {
        self.inner.deactivate(safe);
    }
}

/// The signal number `StopAfter` raises (SIGUSR1: not one a terminal sends by accident).
const STOP_SIGNAL: i32 = 10;

#[test]
fn cycles_against_a_plant_over_udp_allocate_nothing() {
    // The twin served in another thread (its allocations are not counted here), lockstep and
    // on its own clock; the controller's end of the link in this one. The run ends after a
    // fixed count of cycles, not of wall-clock periods: on a loaded machine a controller on
    // a plant's own clock answers fewer of its states, but it still does CYCLES cycles, each
    // through the socket. Watchdog and link timeout are far beyond anything load can cause.
    use fuzzytrack::hardware::Hardware as _;
    use fuzzytrack::hardware::udp::server::{self, ServeConfig};
    use fuzzytrack::hardware::udp::{Key, UdpConfig, UdpRig};
    const CYCLES: u64 = 60;
    let mut s = Scenario::paper();
    // Long enough that the plant's clock cannot end the run before CYCLES cycles.
    s.sim.duration = 30.0;
    // Also with the plant sending raw ADC counts, converted and differentiated here, and with
    // both ends busy-polling.
    for (lockstep, counts, busy) in [
        (true, false, false),
        (false, false, false),
        (true, true, false),
        (false, true, false),
        (false, false, true),
    ] {
        let key = Key::new(b"a key of sixteen bytes or more").unwrap();
        let cfg = ServeConfig {
            listen: "127.0.0.1:0".parse().unwrap(),
            key: Some(key.clone()),
            lockstep,
            period: s.sim.period,
            watchdog_periods: 100_000,
            fault_at: None,
            once: true,
            idle_timeout: Some(std::time::Duration::from_secs(10)),
            lockstep_timeout: std::time::Duration::from_secs(10),
            counts,
            busy_poll: busy.then_some(std::time::Duration::from_micros(300)),
        };
        let sock = server::bind(&cfg).unwrap();
        let addr = sock.local_addr().unwrap();
        let mut twin = Twin::new(
            s.robot.clone(),
            s.rig.clone(),
            s.initial.clone(),
            s.sim.clone(),
        )
        .unwrap();
        let plant = std::thread::spawn(move || server::serve_on(&sock, &mut twin, &cfg, |_| {}));
        let stop = AtomicI32::new(0);
        let mut rig = StopAfter {
            inner: UdpRig::new(
                UdpConfig {
                    key: Some(key),
                    link_timeout_periods: 100_000,
                    lockstep_timeout: std::time::Duration::from_secs(10),
                    sensors: Some(s.rig.joints.clone()),
                    busy_poll: busy.then_some(std::time::Duration::from_micros(300)),
                    ..UdpConfig::new(addr, s.sim.period)
                },
                2,
            )
            .unwrap(),
            limit: CYCLES,
            fresh: 0,
            round_trips: Cell::new(0),
            stop: &stop,
        };
        rig.inner.configure().unwrap();
        let mut control = s.control_loop();
        let c = s.controller("FLC").unwrap();
        let mut controller = c.build().unwrap();
        let (mut sink, _drain) = runtime::ring(2, 4, 1000);
        let mut stats = TimingStats::new(1_000_000);
        control
            .start(controller.as_mut(), &mut rig, &mut sink)
            .unwrap();
        let before = allocations();
        let outcome = runtime::cycles(
            &mut control,
            controller.as_mut(),
            &mut rig,
            &mut sink,
            &mut stats,
            &stop,
        );
        let after = allocations();
        assert_eq!(
            after - before,
            0,
            "lockstep {lockstep}, counts {counts}, busy {busy}: {outcome}"
        );
        assert!(
            matches!(
                outcome,
                fuzzytrack::sim::Outcome::Stopped {
                    reason: fuzzytrack::sim::StopReason::Signal {
                        signal: STOP_SIGNAL
                    },
                    ..
                }
            ),
            "lockstep {lockstep}, counts {counts}, busy {busy}: {outcome}"
        );
        assert_eq!(
            stats.cycles, CYCLES,
            "lockstep {lockstep}, counts {counts}, busy {busy}"
        );
        // Every round trip the rig reported was recorded. In lockstep every state after the
        // first reports the round trip of the command before it; against a plant on its own
        // clock a state reports none until a command arrived in its period, which a loaded
        // machine may never manage in CYCLES cycles.
        let reported = rig.round_trips.get();
        assert_eq!(
            stats.round_trip.count(),
            reported,
            "lockstep {lockstep}, counts {counts}, busy {busy}"
        );
        if lockstep {
            assert_eq!(reported, CYCLES - 1);
        }
        plant.join().unwrap().unwrap();
    }
}
