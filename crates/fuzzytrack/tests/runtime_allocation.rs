//! The real-time cycle allocates nothing: a counting allocator (per thread) watches every
//! cycle of a wall-clock-paced run of each controller of the paper's experiment, the log
//! going through the lock-free ring, with the safety supervisor on.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::AtomicI32;

use fuzzytrack::hardware::Twin;
use fuzzytrack::runtime::{self, TimingStats};
use fuzzytrack::safety::SafetyConfig;
use fuzzytrack::scenario::Scenario;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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

#[test]
fn cycles_against_a_plant_over_udp_allocate_nothing() {
    // The twin served in another thread (its allocations are not counted here), lockstep and
    // on its own clock; the controller's end of the link in this one.
    use fuzzytrack::hardware::Hardware as _;
    use fuzzytrack::hardware::udp::server::{self, ServeConfig};
    use fuzzytrack::hardware::udp::{Key, UdpConfig, UdpRig};
    let mut s = Scenario::paper();
    s.sim.duration = 0.1;
    for lockstep in [true, false] {
        let key = Key::new(b"a key of sixteen bytes or more").unwrap();
        let cfg = ServeConfig {
            listen: "127.0.0.1:0".parse().unwrap(),
            key: Some(key.clone()),
            lockstep,
            period: s.sim.period,
            watchdog_periods: 50,
            fault_at: None,
            once: true,
            idle_timeout: Some(std::time::Duration::from_secs(5)),
            lockstep_timeout: std::time::Duration::from_secs(2),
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
        let mut rig = UdpRig::new(
            UdpConfig {
                key: Some(key),
                link_timeout_periods: 50,
                ..UdpConfig::new(addr, s.sim.period)
            },
            2,
        )
        .unwrap();
        rig.configure().unwrap();
        let mut control = s.control_loop();
        let c = s.controller("FLC").unwrap();
        let mut controller = c.build().unwrap();
        let (mut sink, _drain) = runtime::ring(2, 4, 1000);
        let mut stats = TimingStats::new(1_000_000);
        let stop = AtomicI32::new(0);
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
        assert_eq!(after - before, 0, "lockstep {lockstep}: {outcome}");
        assert!(outcome.is_completed(), "lockstep {lockstep}: {outcome}");
        assert!(stats.round_trip.count() > 50);
        plant.join().unwrap().unwrap();
    }
}
