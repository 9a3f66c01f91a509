//! The controller's end of the UDP protocol against the twin served in a thread, over
//! loopback, through a proxy that misbehaves: in lockstep the log equals `run`'s to the bit
//! whatever the network does (losses are recovered by resending; duplicates, replays,
//! corruption are dropped); in real time each fault gets its reaction within a stated number
//! of periods; a wrong key or no plant at all is a clear error, never a hang.

mod udp_common;

use std::time::{Duration, Instant};

use fuzzytrack::hardware::udp::protocol::{self, State, fault, status};
use fuzzytrack::hardware::udp::server::ServeConfig;
use fuzzytrack::hardware::{Fault, HardwareError};
use fuzzytrack::sim::{Outcome, StartError};
use udp_common::{
    Act, Dir, Lcg, Proxy, client_config, control, key, paper, reference, same_log, serve,
    serve_config,
};

const LIMIT: Duration = Duration::from_secs(60);

/// The real-time tests run one at a time, at a 4 ms period, so that the busy machine they
/// share does not starve a plant's watchdog by accident.
static REAL_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn real_time(
    seconds: f64,
) -> (
    std::sync::MutexGuard<'static, ()>,
    fuzzytrack::scenario::Scenario,
) {
    let guard = REAL_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let mut s = paper(seconds);
    s.sim.period = 0.004;
    (guard, s)
}

fn counter(rig: &fuzzytrack::hardware::udp::UdpRig, name: &str) -> u64 {
    use fuzzytrack::hardware::Hardware as _;
    rig.counters()
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
}

#[test]
fn lockstep_reproduces_the_run_bit_for_bit_with_and_without_a_key() {
    let s = paper(2.5);
    let (expected_outcome, expected) = reference(&s, "FLC");
    for k in [None, Some(key("a shared key of the test"))] {
        let (addr, plant) = serve(&s, serve_config(&s, true, k.clone()));
        let (outcome, log, rig) = control(&s, "FLC", client_config(&s, addr, k));
        assert_eq!(outcome.unwrap(), expected_outcome);
        same_log(&log, &expected);
        // (Resends, and the duplicate states they bring, happen when the machine is busy.)
        assert_eq!(counter(&rig, "dropped_tag"), 0);
        assert_eq!(counter(&rig, "dropped_session"), 0);
        let served = plant.join().unwrap();
        served.result.unwrap();
        assert_eq!(served.sessions.len(), 1);
        assert_eq!(served.sessions[0].periods, s.sim.samples() as u64);
        assert_eq!(served.sessions[0].ended, "the controller stopped the run");
    }
}

#[test]
fn busy_polling_at_both_ends_changes_nothing_but_the_waiting() {
    // Lockstep: the same bits. On the plant's clock: every command applied in its period but
    // those a loaded machine delays (the watchdog is far), the run completed.
    let s = paper(1.0);
    let (expected_outcome, expected) = reference(&s, "FLC");
    let busy = |lockstep, s: &fuzzytrack::scenario::Scenario| ServeConfig {
        busy_poll: Some(Duration::from_micros(300)),
        watchdog_periods: 1000,
        ..serve_config(s, lockstep, None)
    };
    let (addr, plant) = serve(&s, busy(true, &s));
    let config = fuzzytrack::hardware::udp::UdpConfig {
        busy_poll: Some(Duration::from_micros(300)),
        ..client_config(&s, addr, None)
    };
    let (outcome, log, _) = control(&s, "FLC", config);
    assert_eq!(outcome.unwrap(), expected_outcome);
    same_log(&log, &expected);
    plant.join().unwrap().result.unwrap();
    let (_serial, s) = real_time(0.4);
    let (addr, plant) = serve(&s, busy(false, &s));
    let config = fuzzytrack::hardware::udp::UdpConfig {
        busy_poll: Some(Duration::from_micros(300)),
        link_timeout_periods: 1000,
        ..client_config(&s, addr, None)
    };
    let (outcome, log, _) = control(&s, "FLC", config);
    assert!(outcome.as_ref().unwrap().is_completed(), "{outcome:?}");
    assert!(!log.is_empty());
    let served = plant.join().unwrap();
    served.result.unwrap();
    // (The plant's clock runs on while the controller ends its run.)
    assert!(served.sessions[0].periods >= s.sim.samples() as u64);
    assert_eq!(served.sessions[0].ended, "the controller stopped the run");
}

#[test]
fn lockstep_through_a_bad_network_still_reproduces_the_run() {
    // Random losses (2 %), bursts of 6 lost packets every 700, duplicates, packets delayed
    // past later ones (reordering), corrupted bytes, and replays of packets seen before, in
    // both directions. With a key, corruption anywhere is caught by the tag.
    let s = paper(2.5);
    let (expected_outcome, expected) = reference(&s, "FLC");
    let k = key("another shared key, 32 bytes long");
    let (addr, plant) = serve(&s, serve_config(&s, true, Some(k.clone())));
    let mut rng = Lcg(7);
    let mut seen: Vec<Vec<u8>> = Vec::new();
    let proxy = Proxy::start(addr, LIMIT, move |dir, i, p| {
        let x = rng.next();
        if dir == Dir::ToController && i % 50 == 0 {
            seen.push(p.to_vec());
        }
        if (i % 700 < 6 && i > 0) || x < 0.02 {
            Act::Drop
        } else if x < 0.04 {
            Act::Twice
        } else if x < 0.05 {
            Act::Delay(Duration::from_millis(3))
        } else if x < 0.07 {
            Act::Corrupt((x * 1e6) as usize)
        } else if x < 0.08 && seen.len() > 2 {
            Act::PassAnd(seen[seen.len() - 2].clone())
        } else {
            Act::Pass
        }
    });
    let (outcome, log, rig) = control(&s, "FLC", client_config(&s, proxy.addr, Some(k)));
    let stats = proxy.finish();
    assert_eq!(outcome.unwrap(), expected_outcome);
    same_log(&log, &expected);
    // The faults did happen, and were recovered from or dropped.
    assert!(stats.dropped > 50 && stats.corrupted > 50 && stats.duplicated > 50);
    assert!(stats.delayed > 20 && stats.injected > 20, "{stats:?}");
    assert!(counter(&rig, "resent") > 50);
    assert!(counter(&rig, "dropped_tag") > 10);
    assert!(counter(&rig, "dropped_stale") > 10);
    let served = plant.join().unwrap();
    served.result.unwrap();
    let report = &served.sessions[0];
    assert!(
        report.dropped[2] > 10,
        "the plant dropped bad tags: {report:?}"
    );
    assert_eq!(report.periods, s.sim.samples() as u64);
}

#[test]
fn a_wrong_key_is_never_acted_on_and_ends_in_a_clear_error() {
    let s = paper(0.5);
    let mut cfg = serve_config(&s, true, Some(key("the plant's key, 16+ bytes")));
    cfg.idle_timeout = Some(Duration::from_secs(2));
    let (addr, plant) = serve(&s, cfg);
    let started = Instant::now();
    let wrong = client_config(&s, addr, Some(key("the controller's own key")));
    let (outcome, log, _) = control(&s, "FLC", wrong);
    let waited = started.elapsed();
    match outcome {
        Err(StartError::Hardware(HardwareError::Fault(Fault::NoPlant { .. }))) => {}
        other => panic!("{other:?}"),
    }
    assert!(waited < Duration::from_millis(2500), "{waited:?}");
    assert_eq!(log.len(), 0);
    // No key at all against a keyed plant: the packets have the wrong size.
    let (outcome, _, _) = control(&s, "FLC", client_config(&s, addr, None));
    assert!(outcome.is_err());
    let served = plant.join().unwrap();
    assert!(served.sessions.is_empty(), "no session was started");
    assert!(served.plant.written.is_empty(), "nothing was applied");
    assert!(served.result.is_err());
}

#[test]
fn no_plant_at_start_is_a_clear_error_within_the_start_timeout() {
    let s = paper(0.5);
    // A port nobody listens on.
    let addr = std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap();
    let started = Instant::now();
    let (outcome, _, _) = control(&s, "FLC", client_config(&s, addr, None));
    let waited = started.elapsed();
    let e = outcome.unwrap_err();
    assert!(e.to_string().contains("no plant answered"), "{e}");
    assert!(waited >= Duration::from_millis(1400) && waited < Duration::from_secs(3));
}

#[test]
fn a_session_replayed_from_an_earlier_run_is_refused() {
    // Record the plant's states of one run, then replay them in front of the next run's: the
    // controller opens only the session that answers its own HELLO.
    let s = paper(0.3);
    let k = key("a key used for two runs");
    let (addr, plant) = serve(&s, serve_config(&s, true, Some(k.clone())));
    let recorded = std::sync::Arc::new(std::sync::Mutex::new(Vec::<Vec<u8>>::new()));
    let rec = std::sync::Arc::clone(&recorded);
    let proxy = Proxy::start(addr, LIMIT, move |dir, _, p| {
        if dir == Dir::ToController {
            rec.lock().unwrap().push(p.to_vec());
        }
        Act::Pass
    });
    let (first, log1, _) = control(&s, "FLC", client_config(&s, proxy.addr, Some(k.clone())));
    first.unwrap();
    drop(proxy);
    plant.join().unwrap().result.unwrap();
    let old = recorded.lock().unwrap().clone();
    assert!(old.len() > 200);

    let (addr, plant) = serve(&s, serve_config(&s, true, Some(k.clone())));
    let mut replay = old.into_iter();
    let proxy = Proxy::start(addr, LIMIT, move |dir, _, _| match dir {
        // Every state of the new run comes after one of the old run.
        Dir::ToController => replay.next().map_or(Act::Pass, Act::PassAnd),
        Dir::ToPlant => Act::Pass,
    });
    let (second, log2, rig) = control(&s, "FLC", client_config(&s, proxy.addr, Some(k)));
    second.unwrap();
    same_log(&log1, &log2);
    assert!(counter(&rig, "dropped_session") > 200);
    plant.join().unwrap().result.unwrap();
}

#[test]
fn a_plant_fault_ends_the_run_in_the_period_it_is_reported() {
    let s = paper(1.0);
    let mut cfg = serve_config(&s, true, None);
    cfg.fault_at = Some(400);
    let (addr, plant) = serve(&s, cfg);
    let (outcome, log, _) = control(&s, "FLC", client_config(&s, addr, None));
    match outcome.unwrap() {
        Outcome::Fault {
            time,
            fault: Fault::Plant { bits },
        } => {
            assert_eq!(bits, fault::INJECTED);
            // The state of period 401 carries the fault: the run ends there.
            assert!((time - 0.401).abs() < 1e-9, "{time}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(log.len(), 401, "the log so far is kept");
    let served = plant.join().unwrap();
    let written = &served.plant.written;
    assert_eq!(written.len(), 401);
    assert!(
        written[400].iter().all(|&u| u == 0.0),
        "zero drive once latched"
    );
}

#[test]
fn a_silent_plant_ends_a_real_time_run_within_the_link_timeout() {
    // The plant's packets stop after 300 states (the plant process died). Its watchdog is far
    // beyond what a loaded machine's stalls can trip (here the controller's reaction is
    // tested, not the plant's: 10 periods tripped it at 0.44 s at load 10).
    let (_serial, s) = real_time(4.0);
    let cfg = ServeConfig {
        watchdog_periods: 10_000,
        ..serve_config(&s, false, None)
    };
    let (addr, _plant) = serve(&s, cfg);
    let proxy = Proxy::start(addr, LIMIT, plant_silent_after(300));
    let cfg = client_config(&s, proxy.addr, None);
    let limit = cfg.link_timeout_periods;
    let started = Instant::now();
    let (outcome, log, _) = control(&s, "FLC", cfg);
    let last_row = *log.time().last().unwrap();
    match outcome.unwrap() {
        Outcome::Fault {
            time,
            fault: Fault::LinkLost { periods },
        } => {
            assert_eq!(periods, limit + 1);
            let after = ((time - last_row) / s.sim.period).round() as u32;
            assert!(
                after <= limit + 2,
                "stopped {after} periods after the last state"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(
        log.len() >= 250,
        "the log so far is kept: {} rows",
        log.len()
    );
    assert!(started.elapsed() < Duration::from_secs(5));
    drop(proxy);
}

#[test]
fn a_silent_lockstep_plant_ends_the_run_after_the_lockstep_timeout_counting_resends() {
    // The plant's states stop after 300 (its process died): in lockstep no period passes, the
    // controller resends its command every 2 ms for the 1 s lockstep timeout, then stops with
    // the wait and the resends, not a count of periods that never were.
    let s = paper(4.0);
    let (addr, _plant) = serve(&s, serve_config(&s, true, None));
    let proxy = Proxy::start(addr, LIMIT, plant_silent_after(300));
    let cfg = client_config(&s, proxy.addr, None);
    let (timeout, retry) = (cfg.lockstep_timeout, cfg.lockstep_retry);
    let started = Instant::now();
    let (outcome, log, rig) = control(&s, "FLC", cfg);
    match outcome.unwrap() {
        Outcome::Fault {
            fault: Fault::NoAnswer { waited_ms, resends },
            ..
        } => {
            let waited = Duration::from_millis(u64::from(waited_ms));
            assert!(waited >= timeout && waited < 3 * timeout, "{waited:?}");
            // At most one resend per retry interval; at least one.
            let most = (waited.as_secs_f64() / retry.as_secs_f64()).ceil() as u32;
            assert!(
                resends >= 1 && resends <= most,
                "{resends} resends in {waited:?}"
            );
            // The link's counter also counts the STOPs resent at the end.
            assert!(counter(&rig, "resent") >= u64::from(resends));
            let text = Fault::NoAnswer { waited_ms, resends }.to_string();
            assert!(
                text.starts_with("link lost") && text.contains("resends"),
                "{text}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(
        (290..=300).contains(&log.len()),
        "the log so far is kept: {} rows",
        log.len()
    );
    assert!(started.elapsed() < Duration::from_secs(5));
    drop(proxy);
}

#[test]
fn a_restarted_controller_starts_at_once_after_the_watchdog_latched() {
    // Controller A's commands stop reaching the plant after 200 (it died); the watchdog
    // latches the safe state. Controller B, a new process at another address, says hello:
    // the latched session ends at once and B's run starts, without waiting for the plant to
    // give up on A (1000 silent periods, 4 s at this period).
    let (_serial, s) = real_time(0.4);
    let cfg = ServeConfig {
        once: false,
        idle_timeout: Some(Duration::from_secs(3)),
        ..serve_config(&s, false, None)
    };
    let (addr, plant) = serve(&s, cfg);
    let proxy = Proxy::start(addr, LIMIT, |dir, i, _| {
        if dir == Dir::ToPlant && i > 50 {
            Act::Drop
        } else {
            Act::Pass
        }
    });
    let (outcome, _, _) = control(&s, "FLC", client_config(&s, proxy.addr, None));
    assert!(
        matches!(outcome, Ok(Outcome::Fault { fault: Fault::Plant { bits }, .. }) if bits == fault::WATCHDOG),
        "{outcome:?}"
    );
    let restarted = Instant::now();
    let (outcome, log, _) = control(&s, "FLC", client_config(&s, addr, None));
    assert_eq!(outcome.unwrap(), Outcome::Completed);
    // 100 periods; a busy machine may let a few states arrive too late to be answered.
    assert!((50..=100).contains(&log.len()), "{} rows", log.len());
    // Hello every 100 ms, 100 periods of 4 ms: well under the old session's 4 s.
    assert!(
        restarted.elapsed() < Duration::from_millis(1500),
        "{:?}",
        restarted.elapsed()
    );
    drop(proxy);
    let served = plant.join().unwrap();
    assert_eq!(served.sessions.len(), 2);
    assert_eq!(served.sessions[0].fault, fault::WATCHDOG);
    assert!(
        served.sessions[0]
            .ended
            .contains("a new controller said hello"),
        "{}",
        served.sessions[0].ended
    );
}

#[test]
fn a_silent_controller_trips_the_plants_watchdog_which_zeroes_the_drive() {
    // The controller's commands stop reaching the plant after 200 (the controller died):
    // the plant holds the last command for its watchdog's 10 periods, then latches zero
    // drive with FAULT | WATCHDOG; the controller, still hearing the plant, ends on the fault.
    let (_serial, s) = real_time(4.0);
    let (addr, plant) = serve(&s, serve_config(&s, false, None));
    let proxy = Proxy::start(addr, LIMIT, |dir, i, _| {
        if dir == Dir::ToPlant && i > 200 {
            Act::Drop
        } else {
            Act::Pass
        }
    });
    let (outcome, _, _) = control(&s, "FLC", client_config(&s, proxy.addr, None));
    match outcome.unwrap() {
        Outcome::Fault {
            fault: Fault::Plant { bits },
            ..
        } => assert_eq!(bits, fault::WATCHDOG),
        other => panic!("{other:?}"),
    }
    drop(proxy);
    let served = plant.join().unwrap();
    let report = &served.sessions[0];
    assert_eq!(report.fault, fault::WATCHDOG);
    // The written commands: the last applied command held exactly 10 periods, then zero.
    let w = &served.plant.written;
    let last_live = w.iter().rposition(|u| u.iter().all(|&x| x != 0.0)).unwrap();
    let held = w[..=last_live]
        .iter()
        .rev()
        .take_while(|u| **u == w[last_live])
        .count();
    assert!(held >= 11, "held {held} periods");
    assert!(
        w[last_live + 1..]
            .iter()
            .all(|u| u.iter().all(|&x| x == 0.0))
    );
    assert!(w.len() > last_live + 1);
}

#[test]
fn states_report_holding_and_the_success_rate_when_commands_are_lost() {
    // Every fifth command lost in real time: the plant holds (HOLDING), the success rate
    // falls to about 0.8, and the run completes.
    let (_serial, s) = real_time(2.4);
    let (addr, plant) = serve(&s, serve_config(&s, false, None));
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::<(u32, f32)>::new()));
    let sink = std::sync::Arc::clone(&seen);
    let proxy = Proxy::start(addr, LIMIT, move |dir, i, p| match dir {
        Dir::ToPlant if i % 5 == 4 => Act::Drop,
        Dir::ToController => {
            let mut st = State::new(2);
            if protocol::decode_state(p, 2, None, &mut st).is_ok() {
                sink.lock().unwrap().push((st.status, st.success_rate));
            }
            Act::Pass
        }
        Dir::ToPlant => Act::Pass,
    });
    let (outcome, _, _) = control(&s, "FLC", client_config(&s, proxy.addr, None));
    drop(proxy);
    assert_eq!(outcome.unwrap(), Outcome::Completed);
    let seen = seen.lock().unwrap();
    let holding = seen
        .iter()
        .filter(|(st, _)| st & status::HOLDING != 0)
        .count();
    assert!(
        holding as f64 > 0.1 * seen.len() as f64,
        "{holding} of {}",
        seen.len()
    );
    let (_, rate) = seen[seen.len() - 1];
    assert!((0.65..=0.9).contains(&rate), "success rate {rate}");
    let served = plant.join().unwrap();
    assert!(served.sessions[0].held > 50);
    assert_eq!(served.sessions[0].fault, 0);
}

/// A proxy rule for a plant whose states stop after the first `states` (its process died):
/// every later state is dropped, every command passes.
fn plant_silent_after(states: u64) -> impl FnMut(Dir, u64, &[u8]) -> Act + Send + 'static {
    move |dir, i, _| {
        if dir == Dir::ToController && i >= states {
            Act::Drop
        } else {
            Act::Pass
        }
    }
}
