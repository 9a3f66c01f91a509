//! `fuzzytrack control`: one controller of a scenario in real time, against a rig.
//!
//! The same control loop as `run`, paced by the wall clock (`--rig twin`, a DAQ card) or by
//! the plant's packets (`--rig udp://...`). Writes what `run` writes (results.json,
//! results.csv, the time series in the same columns, scenario.toml, figures) and the timing:
//! `timing.json` (cyclictest's terms) and `timing-histogram.csv` (1 µs bins).
//!
//! Exit codes: 0 completed; 1 ended early (diverged, tripped, a hardware fault); 2 bad input;
//! 3 the rig or the real-time set-up could not be had (nothing ran); 128 + the signal when
//! stopped by SIGINT (130) or SIGTERM (143), after the safe command was sent and the log and
//! results were written.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow};
use clap::Args;
use fuzzytrack::hardware::udp::{UdpConfig, UdpRig};
use fuzzytrack::hardware::{Hardware, Twin};
use fuzzytrack::runtime::{self, RtPolicy, RtReport, TimingStats};
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Log, Outcome};
use serde::Serialize;

use super::rt_options::{self, RtArgs};
use crate::output::{OutputDir, interrupt};
use crate::report::{self, RunResult};
use crate::{CliError, RunOptions, term};

/// `fuzzytrack control`
#[derive(Args)]
pub struct ControlArgs {
    /// Name of the controller in the scenario (case-insensitive), e.g. FLC.
    #[arg(long, short)]
    pub controller: String,
    /// The rig: `twin` (the scenario's digital twin paced by the wall clock),
    /// `udp://HOST:PORT` (a plant speaking docs/protocol.md, e.g. `fuzzytrack rig serve`) or
    /// `comedi` / `comedi:DEVICE` (a DAQ card wired as the scenario's [daq] says, through
    /// comedilib; DEVICE replaces daq.device; a build with `--features comedi`).
    #[arg(long, default_value = "twin", value_name = "RIG")]
    pub rig: String,
    /// File holding the shared key for a UDP rig (or set FUZZYTRACK_KEY); required for any
    /// address but loopback.
    #[arg(long, value_name = "FILE")]
    pub key_file: Option<std::path::PathBuf>,
    /// Periods without a state from a UDP plant before the link counts as lost.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub link_timeout: u32,
    /// Spin instead of sleeping for US µs before each of a UDP plant's states is due: no
    /// wake-up latency for a state arriving then; costs about US per period of the control
    /// thread's CPU (200 at 1 ms: 20 %).
    #[arg(long, value_name = "US")]
    pub busy_poll: Option<u64>,
    /// How long to wait for a UDP plant's first state [s].
    #[arg(long, default_value_t = 3.0, value_name = "S")]
    pub start_timeout: f64,
    /// Length of the run [s] [default: the scenario's].
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    #[command(flatten)]
    pub rt: RtArgs,
    #[command(flatten)]
    pub run: RunOptions,
}

fn bad(message: String) -> CliError {
    CliError::BadInput(anyhow!(message))
}

/// The scenario with `--duration` applied.
fn scenario(a: &ControlArgs) -> Result<Scenario, CliError> {
    let mut s = super::scenario_for(&a.run)?;
    if let Some(d) = a.duration {
        if !(d.is_finite() && d >= s.sim.period) {
            return Err(bad(format!(
                "--duration {d}: must be at least one control period ({} s)",
                s.sim.period
            )));
        }
        s.sim.duration = d;
    }
    Ok(s)
}

/// The hardware named by `--rig`.
fn hardware(a: &ControlArgs, s: &Scenario) -> Result<Box<dyn Hardware + Send>, CliError> {
    let rig = a.rig.as_str();
    if rig == "comedi" || rig.starts_with("comedi:") {
        return comedi_rig(rig.strip_prefix("comedi:"), s);
    }
    if let Some(addr) = rig.strip_prefix("udp://") {
        let plant = std::net::ToSocketAddrs::to_socket_addrs(addr)
            .ok()
            .and_then(|mut it| it.next())
            .ok_or_else(|| bad(format!("--rig {rig}: not an address (udp://HOST:PORT)")))?;
        if !(a.start_timeout.is_finite() && a.start_timeout > 0.0 && a.start_timeout <= 3600.0) {
            return Err(bad(format!(
                "--start-timeout {}: a number of seconds in (0, 3600]",
                a.start_timeout
            )));
        }
        if a.link_timeout == 0 {
            return Err(bad("--link-timeout 0: at least 1 period".into()));
        }
        let config = UdpConfig {
            key: super::rig::key(a.key_file.as_deref())?,
            start_timeout: Duration::from_secs_f64(a.start_timeout),
            link_timeout_periods: a.link_timeout,
            busy_poll: super::rig::busy_poll(a.busy_poll, s.sim.period)?,
            // For a plant that sends raw counts.
            sensors: Some(s.rig.joints.clone()),
            ..UdpConfig::new(plant, s.sim.period)
        };
        return Ok(Box::new(
            UdpRig::new(config, s.rig.dof()).map_err(|e| bad(format!("--rig {rig}: {e}")))?,
        ));
    }
    match rig {
        "twin" => Ok(Box::new(
            Twin::new(
                s.robot.clone(),
                s.rig.clone(),
                s.initial.clone(),
                s.sim.clone(),
            )
            .map_err(|e| bad(format!("{}: {e}", s.origin)))?,
        )),
        other => Err(bad(format!(
            "--rig {other}: unknown rig (twin, udp://HOST:PORT, comedi or comedi:DEVICE)"
        ))),
    }
}

/// The arm behind a Comedi card, wired as the scenario's `[daq]` says; `device` replaces
/// `daq.device`.
#[cfg(feature = "comedi")]
fn comedi_rig(device: Option<&str>, s: &Scenario) -> Result<Box<dyn Hardware + Send>, CliError> {
    use fuzzytrack::hardware::daq::DaqRig;
    use fuzzytrack::hardware::daq::comedilib::Comedilib;
    let Some(mut config) = s.daq.clone() else {
        return Err(bad(format!(
            "--rig comedi: {} has no [daq] section saying how the card is wired (see \
             scenarios/paper-pcidas6014.toml)",
            s.origin
        )));
    };
    if let Some(d) = device {
        if d.is_empty() {
            return Err(bad(
                "--rig comedi:: a device file after the colon, e.g. comedi:/dev/comedi0".into(),
            ));
        }
        d.clone_into(&mut config.device);
    }
    let velocity = s.rig.joints.iter().map(|j| j.velocity).collect();
    let rig = DaqRig::new(config, velocity, s.sim.period, Comedilib::new())
        .map_err(|e| bad(format!("{}: {e}", s.origin)))?;
    Ok(Box::new(rig))
}

/// Without the `comedi` feature: how to get it.
#[cfg(not(feature = "comedi"))]
fn comedi_rig(_device: Option<&str>, _s: &Scenario) -> Result<Box<dyn Hardware + Send>, CliError> {
    Err(bad(
        "--rig comedi: this fuzzytrack was built without the Comedi backend; install \
         comedilib (Debian: apt-get install libcomedi-dev) and build with `cargo install \
         --path crates/fuzzytrack-cli --features comedi`"
            .into(),
    ))
}

/// What the control thread hands back.
struct Ran {
    outcome: Result<Outcome, String>,
    stats: TimingStats,
    setup: Result<RtReport, RtReport>,
    wall_seconds: f64,
}

/// Runs `fuzzytrack control`.
pub fn run(a: &ControlArgs) -> Result<ExitCode, CliError> {
    let s = scenario(a)?;
    let rt =
        a.rt.config(RtPolicy::Warn, runtime::setup::last_allowed_cpu())?;
    let Some(named) = s.controller(&a.controller) else {
        let names: Vec<&str> = s.controllers.iter().map(|c| c.name.as_str()).collect();
        return Err(bad(format!(
            "{}: no controller called {} (it has: {})",
            s.origin,
            a.controller,
            names.join(", ")
        )));
    };
    super::warn_setup(&s, true);
    // One controller: the memory check has no other to leave out.
    crate::budget::check_runs(
        &s,
        &[named],
        !a.run.no_files,
        a.run.max_memory.as_deref(),
        &|_| String::new(),
    )?;
    // The rig's settings are checked, and the rig opened, before anything is written.
    let mut hw = hardware(a, &s)?;
    hw.configure()
        .map_err(|e| CliError::Unavailable(anyhow!("{}: {e}", a.rig)))?;
    let dest = super::out_dir(&a.run, &format!("{}-{}-control", s.name, named.name));
    let out = if a.run.no_files {
        None
    } else {
        Some(OutputDir::create(&dest, a.run.force)?)
    };
    let mut controller = named.build().expect("validated with the scenario");
    let n = s.rig.dof();
    let mut control = s.control_loop();
    let internals = controller.internal_names().len();
    let (mut sink, drain) = runtime::ring(n, internals, 4096);
    let done = Arc::new(AtomicBool::new(false));
    let drainer = runtime::spawn_drain(
        drain,
        Log::with_capacity(n, s.sim.samples()),
        Arc::clone(&done),
        Duration::from_millis(5),
    );
    interrupt::defer();
    term::note(&format!(
        "fuzzytrack: {} on {} against {} in real time, {} s at {} ms (Ctrl-C sends the safe \
         command and stops)",
        named.name,
        s.name,
        hw.name(),
        s.sim.duration,
        s.sim.period * 1e3
    ));
    let period_ns = (s.sim.period * 1e9).round() as i64;
    let ran = std::thread::scope(|scope| {
        scope
            .spawn(|| {
                let setup = runtime::setup::apply(&rt);
                let mut stats = TimingStats::new(period_ns);
                if setup.is_err() {
                    return Ran {
                        outcome: Err("real-time set-up refused".into()),
                        stats,
                        setup,
                        wall_seconds: 0.0,
                    };
                }
                let start = Instant::now();
                let outcome = runtime::run(
                    &mut control,
                    controller.as_mut(),
                    hw.as_mut(),
                    &mut sink,
                    &mut stats,
                    &interrupt::DEFERRED,
                )
                .map_err(|e| e.to_string());
                runtime::setup::restore_normal_scheduling();
                Ran {
                    outcome,
                    stats,
                    setup,
                    wall_seconds: start.elapsed().as_secs_f64(),
                }
            })
            .join()
            .expect("the control thread does not panic")
    });
    done.store(true, std::sync::atomic::Ordering::Release);
    let (log, drain) = drainer.join().expect("the log thread does not panic");
    rt_options::warn_refused(ran.setup.as_ref().unwrap_or_else(|r| r));
    let outcome = match (ran.outcome, &ran.setup) {
        (Ok(o), _) => o,
        (Err(_), Err(refused)) => return Err(rt_options::enforce_error(refused)),
        (Err(e), _) => return Err(CliError::Unavailable(anyhow!("{}: {e}", a.rig))),
    };
    let timing = timing_json(
        &ran.stats,
        &ran.setup,
        drain.dropped(),
        hw.name(),
        hw.paces(),
    );
    summarise(&named.name, &outcome, &ran.stats, drain.dropped());
    let metrics =
        fuzzytrack::metrics::from_log(&log, s.sim.period, &s.command_limits(), &s.metrics);
    let runs = vec![RunResult {
        name: named.name.clone(),
        outcome,
        metrics,
        samples: log.len(),
        log,
        wall_seconds: ran.wall_seconds,
        spread: None,
    }];
    let mut results =
        serde_json::to_value(report::results(&s, a.run.ideal, &runs)).context("results")?;
    let counters: serde_json::Map<String, serde_json::Value> = hw
        .counters()
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v.into()))
        .collect();
    results["rig"] = serde_json::json!({
        "name": hw.name(),
        "truth": hw.has_truth(),
        "link": counters,
    });
    results["timing"] = serde_json::to_value(&timing).context("timing")?;
    let json = serde_json::to_string_pretty(&results).context("cannot encode the results")?;
    if let Some(out) = out {
        super::compare::write_outputs(&out, &s, &runs, &json, true)?;
        out.write(
            "timing.json",
            format!(
                "{}\n",
                serde_json::to_string_pretty(&timing).context("timing")?
            )
            .as_bytes(),
        )?;
        out.write("timing-histogram.csv", histogram_csv(&ran.stats).as_bytes())?;
        let dest = out.commit()?;
        term::note(&format!(
            "fuzzytrack: results written to {}",
            dest.display()
        ));
    }
    if a.run.json {
        term::print_stdout(&(json + "\n")).context("cannot write to stdout")?;
    } else {
        term::print_stdout(&report::table(&s, a.run.ideal, &runs))
            .context("cannot write to stdout")?;
    }
    Ok(match outcome {
        Outcome::Completed => ExitCode::SUCCESS,
        Outcome::Stopped {
            reason: fuzzytrack::sim::StopReason::Signal { signal },
            ..
        } => ExitCode::from(u8::try_from(128 + signal).unwrap_or(1)),
        _ => ExitCode::from(1),
    })
}

fn summarise(name: &str, outcome: &Outcome, stats: &TimingStats, dropped: u64) {
    let us = |x: Option<f64>| x.map_or_else(|| "-".to_owned(), |v| format!("{v:.0}"));
    term::note(&format!(
        "  {name:<10} {outcome}: {} cycles, {} overruns, {} missed periods; lateness [µs] \
         median {} p99 {} max {}; compute [µs] p99 {} max {}{}",
        stats.cycles,
        stats.overruns,
        stats.missed_periods,
        us(stats.lateness.quantile_us(0.5)),
        us(stats.lateness.quantile_us(0.99)),
        us(stats.lateness.max_us()),
        us(stats.compute.quantile_us(0.99)),
        us(stats.compute.max_us()),
        if dropped > 0 {
            format!("; {dropped} log rows dropped (the log thread fell behind)")
        } else {
            String::new()
        }
    ));
}

/// `timing.json`.
#[derive(Serialize)]
struct Timing {
    /// `clock` (our deadlines) or `plant` (the plant's packets).
    pacing: &'static str,
    rig: String,
    clock: &'static str,
    period_us: f64,
    cycles: u64,
    overruns: u64,
    missed_periods: u64,
    /// The first 1000 overrunning cycles (0-based).
    overrun_cycles: Vec<u64>,
    log_rows_dropped: u64,
    /// Wake-up lateness after each deadline [µs] (clock-paced runs).
    lateness_us: Summary,
    /// From wake-up (or the sample's arrival) to the command written [µs].
    compute_us: Summary,
    /// |interval between samples - period| [µs] (plant-paced runs).
    arrival_jitter_us: Summary,
    /// Round trip to the plant as measured by the hardware [µs].
    round_trip_us: Summary,
    /// mlockall, SCHED_FIFO, affinity: "ok" or why not.
    setup: Vec<SetupItem>,
}

#[derive(Serialize)]
struct SetupItem {
    what: &'static str,
    asked: String,
    result: String,
}

#[derive(Serialize)]
struct Summary {
    samples: u64,
    min: Option<f64>,
    median: Option<f64>,
    p99: Option<f64>,
    p999: Option<f64>,
    max: Option<f64>,
    mean: Option<f64>,
    /// Values beyond the histogram's last bin (10 ms).
    overflow: u64,
}

fn summary(h: &runtime::Histogram) -> Summary {
    Summary {
        samples: h.count(),
        min: h.min_us(),
        median: h.quantile_us(0.5),
        p99: h.quantile_us(0.99),
        p999: h.quantile_us(0.999),
        max: h.max_us(),
        mean: h.mean_us(),
        overflow: h.overflow(),
    }
}

fn timing_json(
    stats: &TimingStats,
    setup: &Result<RtReport, RtReport>,
    dropped: u64,
    rig: &str,
    plant_paced: bool,
) -> Timing {
    let report = match setup {
        Ok(r) | Err(r) => r,
    };
    Timing {
        pacing: if plant_paced { "plant" } else { "clock" },
        rig: rig.to_owned(),
        clock: "CLOCK_MONOTONIC",
        period_us: stats.period_ns as f64 / 1e3,
        cycles: stats.cycles,
        overruns: stats.overruns,
        missed_periods: stats.missed_periods,
        overrun_cycles: stats.overrun_cycles.clone(),
        log_rows_dropped: dropped,
        lateness_us: summary(&stats.lateness),
        compute_us: summary(&stats.compute),
        arrival_jitter_us: summary(&stats.arrival_jitter),
        round_trip_us: summary(&stats.round_trip),
        setup: report
            .items
            .iter()
            .map(|i| SetupItem {
                what: i.what,
                asked: i.asked.clone(),
                result: match &i.result {
                    Ok(()) => "ok".into(),
                    Err(e) => e.clone(),
                },
            })
            .collect(),
    }
}

/// `timing-histogram.csv`: cyclictest's `-h` layout, one line per 1 µs bin up to the largest
/// bin used.
fn histogram_csv(stats: &TimingStats) -> String {
    use std::fmt::Write as _;
    let hs = [
        &stats.lateness,
        &stats.compute,
        &stats.arrival_jitter,
        &stats.round_trip,
    ];
    let last = hs
        .iter()
        .filter_map(|h| h.bins().iter().rposition(|&c| c > 0))
        .max()
        .unwrap_or(0);
    let mut s = String::from("us,lateness,compute,arrival_jitter,round_trip\n");
    for i in 0..=last {
        let _ = writeln!(
            s,
            "{i},{},{},{},{}",
            hs[0].bins()[i],
            hs[1].bins()[i],
            hs[2].bins()[i],
            hs[3].bins()[i]
        );
    }
    let _ = writeln!(
        s,
        "overflow,{},{},{},{}",
        hs[0].overflow(),
        hs[1].overflow(),
        hs[2].overflow(),
        hs[3].overflow()
    );
    s
}
