//! `fuzzytrack rig serve`: the scenario's digital twin served as a device over UDP
//! (`docs/protocol.md`), for `fuzzytrack control --rig udp://...`.

use std::net::SocketAddr;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::anyhow;
use clap::{Args, Subcommand};
use fuzzytrack::hardware::Twin;
use fuzzytrack::hardware::udp::Key;
use fuzzytrack::hardware::udp::server::{self, ServeConfig};
use fuzzytrack::runtime::{self, RtPolicy};

use super::rt_options::{self, RtArgs};
use crate::{CliError, term};

/// `fuzzytrack rig ...`
#[derive(Subcommand)]
pub enum RigCommand {
    /// Serve the scenario's twin over UDP (loopback by default; any other address needs a
    /// shared key).
    Serve(ServeArgs),
}

/// `fuzzytrack rig serve`
#[derive(Args)]
pub struct ServeArgs {
    /// Scenario file, or the name of a built-in scenario [default: paper].
    pub scenario: Option<String>,
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:7700", value_name = "HOST:PORT")]
    pub listen: String,
    /// Advance one period per command (the default): `control` then reproduces `run` bit for
    /// bit.
    #[arg(long, conflicts_with = "realtime")]
    pub lockstep: bool,
    /// Keep the plant's own clock: a period passes whether a command came or not.
    #[arg(long)]
    pub realtime: bool,
    /// Periods a missing command is held before the plant latches its safe state.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub watchdog: u32,
    /// Serve one session, then exit.
    #[arg(long)]
    pub once: bool,
    /// Exit when no controller has said hello for this long [s].
    #[arg(long, value_name = "S")]
    pub idle_timeout: Option<f64>,
    /// File holding the shared key (or set FUZZYTRACK_KEY).
    #[arg(long, value_name = "FILE")]
    pub key_file: Option<std::path::PathBuf>,
    /// Report a plant fault at period K (a testing aid).
    #[arg(long, value_name = "K")]
    pub fault_at: Option<u64>,
    /// Run on the idealised rig.
    #[arg(long)]
    pub ideal: bool,
    /// Send each joint's position as its sensor's raw counts (the twin's ADC codes or encoder
    /// counts) instead of angles and velocities; the controller converts them with the
    /// scenario's sensor model and estimates the velocity (docs/protocol.md, kind 1).
    #[arg(long)]
    pub counts: bool,
    /// Spin instead of sleeping for US µs after each state, when its command is due: no
    /// wake-up latency for a command arriving then; costs up to US per period of one CPU.
    #[arg(long, value_name = "US")]
    pub busy_poll: Option<u64>,
    #[command(flatten)]
    pub rt: RtArgs,
}

fn bad(message: String) -> CliError {
    CliError::BadInput(anyhow!(message))
}

/// The shared key: `--key-file`, else `FUZZYTRACK_KEY`, else none. A trailing newline of the
/// file is not part of the key.
pub fn key(file: Option<&std::path::Path>) -> Result<Option<Key>, CliError> {
    let bytes = match file {
        Some(f) => {
            let mut b =
                std::fs::read(f).map_err(|e| bad(format!("--key-file {}: {e}", f.display())))?;
            while b.last().is_some_and(|c| *c == b'\n' || *c == b'\r') {
                b.pop();
            }
            b
        }
        None => match std::env::var_os("FUZZYTRACK_KEY") {
            Some(v) => v.into_encoded_bytes(),
            None => return Ok(None),
        },
    };
    Key::new(&bytes)
        .map(Some)
        .map_err(|e| bad(format!("shared key: {e}")))
}

/// `--busy-poll US` as a window: at most one control period.
pub fn busy_poll(us: Option<u64>, period: f64) -> Result<Option<Duration>, CliError> {
    match us {
        None => Ok(None),
        Some(us) if us == 0 || us as f64 > period * 1e6 => Err(bad(format!(
            "--busy-poll {us}: microseconds from 1 to the control period ({} µs)",
            period * 1e6
        ))),
        Some(us) => Ok(Some(Duration::from_micros(us))),
    }
}

/// Runs `fuzzytrack rig ...`.
pub fn run(c: &RigCommand) -> Result<ExitCode, CliError> {
    let RigCommand::Serve(a) = c;
    let s = super::load_scenario(a.scenario.as_deref())?;
    let s = if a.ideal { s.idealised() } else { s };
    let listen: SocketAddr = a
        .listen
        .parse()
        .map_err(|e| bad(format!("--listen {}: {e} (HOST:PORT)", a.listen)))?;
    let key = key(a.key_file.as_deref())?;
    // A lockstep plant's periods do not depend on time: no real-time set-up unless asked.
    let rt = a.rt.config(
        if a.realtime {
            RtPolicy::Warn
        } else {
            RtPolicy::Ignore
        },
        rt_options::first_allowed_cpu(),
    )?;
    let without_counts = s.rig.joints.iter().position(|j| !j.has_counts());
    if let (true, Some(i)) = (a.counts, without_counts) {
        return Err(bad(format!(
            "--counts: {}: rig.joint[{i}].sensor reads no counts (an exact sensor, or an ADC \
             with adc_bits = 0{}); raw counts need a potentiometer read by a quantising ADC, \
             or an encoder",
            s.origin,
            if a.ideal { ", as --ideal makes it" } else { "" }
        )));
    }
    let mut twin = Twin::new(
        s.robot.clone(),
        s.rig.clone(),
        s.initial.clone(),
        s.sim.clone(),
    )
    .map_err(|e| bad(format!("{}: {e}", s.origin)))?;
    let cfg = ServeConfig {
        listen,
        key,
        lockstep: !a.realtime,
        period: s.sim.period,
        watchdog_periods: a.watchdog,
        fault_at: a.fault_at,
        once: a.once,
        idle_timeout: a.idle_timeout.map(Duration::from_secs_f64),
        lockstep_timeout: Duration::from_secs(2),
        counts: a.counts,
        busy_poll: busy_poll(a.busy_poll, s.sim.period)?,
    };
    let sock = server::bind(&cfg).map_err(|e| match e {
        server::ServeError::NeedsKey(m) => bad(format!("--listen: {m}")),
        other => CliError::Unavailable(anyhow!(other)),
    })?;
    let local = sock
        .local_addr()
        .map_err(|e| CliError::Unavailable(anyhow!("--listen {listen}: {e}")))?;
    // The serving thread is this one: memory locked, SCHED_FIFO, pinned, as asked.
    let setup =
        runtime::setup::apply(&rt).map_err(|refused| rt_options::enforce_error(&refused))?;
    term::note(&format!(
        "fuzzytrack: serving the twin of {} ({} joints, {} ms, {}{}) on udp://{local}{} ({})",
        s.name,
        s.rig.dof(),
        s.sim.period * 1e3,
        if a.realtime { "realtime" } else { "lockstep" },
        if a.counts { ", raw counts" } else { "" },
        if cfg.key.is_some() {
            ", authenticated"
        } else {
            ""
        },
        rt_options::granted(&setup)
    ));
    // After the line with the port, which scripts read first.
    rt_options::warn_refused(&setup);
    server::serve_on(&sock, &mut twin, &cfg, |r| {
        term::note(&format!(
            "fuzzytrack: session with {} ended after {} periods ({} commands applied, {} held, \
             fault bits {:#x}, dropped [size, header, tag, session, stale, sender] {:?}): {}",
            r.peer.map_or_else(|| "?".into(), |p| p.to_string()),
            r.periods,
            r.applied,
            r.held,
            r.fault,
            r.dropped,
            r.ended
        ));
    })
    .map_err(|e| match e {
        server::ServeError::Idle(_) => CliError::Failed(anyhow!(e)),
        other => CliError::Failed(anyhow!(other)),
    })?;
    Ok(ExitCode::SUCCESS)
}
