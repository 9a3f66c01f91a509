//! The plant's end of the protocol: any [`Hardware`] (the digital twin) served as a device
//! (`fuzzytrack rig serve`).
//!
//! ```text
//! wait      for a HELLO (valid, and with the key if there is one); new session, period 0
//! each k    state k: the hardware's sample (angles, or with `counts` the sensors' raw
//!           counts), what it applied over period k-1, status bits
//! lockstep  the command echoing k steps the plant one period; a repeat of k-1 gets state k
//!           again; STOP ends the session
//! realtime  every T on the plant's own clock: the command echoing k (if it came in time)
//!           is applied over period k, else the last one is held (HOLDING); after
//!           `watchdog_periods` misses in a row the plant latches a safe state: zero drive,
//!           FAULT | WATCHDOG, until a new HELLO
//! ```

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use super::protocol::{self, Command, Key, Kind, MAX_PACKET, Reject, State, fault, flags, status};
use crate::hardware::{Applied, Hardware, HardwareError, Sample};
use crate::runtime::clock;

/// Settings of a served plant.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// Address to listen on.
    pub listen: SocketAddr,
    /// The shared key (required for any address but loopback).
    pub key: Option<Key>,
    /// One period per command (`true`) or the plant's own clock.
    pub lockstep: bool,
    /// Control period [s].
    pub period: f64,
    /// Periods a missing command is held before the plant latches its safe state.
    pub watchdog_periods: u32,
    /// Report a fault at this period (a testing aid).
    pub fault_at: Option<u64>,
    /// Serve one session, then return.
    pub once: bool,
    /// Give up waiting for a HELLO after this long (`None`: wait for ever).
    pub idle_timeout: Option<Duration>,
    /// In lockstep, end a session after this long without a command.
    pub lockstep_timeout: Duration,
    /// Send the position sensors' raw counts ([`Kind::Counts`], from [`Sample::counts`])
    /// instead of angles and velocities. A joint whose hardware has no counts latches the
    /// DEVICE fault at once.
    pub counts: bool,
    /// Spin instead of sleeping for this long after sending a state, when its command is due:
    /// a command arriving then is taken without the scheduler's wake-up latency. Costs up to
    /// this over the period of the serving thread's CPU. `None`: always sleep in `ppoll`.
    pub busy_poll: Option<Duration>,
}

/// What one session saw.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SessionReport {
    /// Where the controller was.
    pub peer: Option<SocketAddr>,
    /// Periods the plant ran.
    pub periods: u64,
    /// Commands applied in their period.
    pub applied: u64,
    /// Periods run on a held command.
    pub held: u64,
    /// Packets dropped: wrong size, header, tag, session, stale sequence, other sender.
    pub dropped: [u64; 6],
    /// How the session ended.
    pub ended: String,
    /// The fault bits latched, if any.
    pub fault: u32,
}

/// Why serving stopped.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// An address other than loopback without a shared key.
    #[error("{0}")]
    NeedsKey(String),
    /// The socket could not be opened.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// The error.
        source: std::io::Error,
    },
    /// A socket operation failed.
    #[error("socket: {0}")]
    Io(#[from] std::io::Error),
    /// The hardware could not start.
    #[error("the plant could not start: {0}")]
    Hardware(HardwareError),
    /// No controller said hello in time.
    #[error("no controller said hello within {0:?}")]
    Idle(Duration),
}

/// The plant's side of a session.
struct Plant<'a, H: Hardware + ?Sized> {
    hw: &'a mut H,
    cfg: &'a ServeConfig,
    sock: &'a UdpSocket,
    peer: SocketAddr,
    sample: Sample,
    applied: Applied,
    state: State,
    command: Command,
    u: Vec<f64>,
    inbuf: [u8; MAX_PACKET],
    outbuf: [u8; MAX_PACKET],
    sent_at: Instant,
    report: SessionReport,
    latched: u32,
    misses: u32,
    recent: [bool; 100],
    /// The last period whose command arrived (no spinning for it once it has).
    answered: Option<u64>,
}

/// Opens the socket of `cfg.listen` (port 0: any free port; see `local_addr`).
///
/// # Errors
/// [`ServeError::NeedsKey`] for an address other than loopback without a key,
/// [`ServeError::Bind`] when the socket cannot be had.
pub fn bind(cfg: &ServeConfig) -> Result<UdpSocket, ServeError> {
    super::UdpConfig::check_address(&cfg.listen, cfg.key.is_some())
        .map_err(ServeError::NeedsKey)?;
    UdpSocket::bind(cfg.listen).map_err(|source| ServeError::Bind {
        addr: cfg.listen,
        source,
    })
}

/// Binds `cfg.listen` and serves `hw` there (see [`serve_on`]).
///
/// # Errors
/// See [`bind`] and [`serve_on`].
pub fn serve<H: Hardware + ?Sized>(
    hw: &mut H,
    cfg: &ServeConfig,
    on_session: impl FnMut(&SessionReport),
) -> Result<(), ServeError> {
    let sock = bind(cfg)?;
    serve_on(&sock, hw, cfg, on_session)
}

/// Serves `hw` on `sock` until the first session ends (with `once`) or for ever, calling
/// `on_session` with the report of each session served.
///
/// # Errors
/// A [`ServeError`] when the socket fails, the hardware cannot start, or no controller said
/// hello within the idle timeout.
pub fn serve_on<H: Hardware + ?Sized>(
    sock: &UdpSocket,
    hw: &mut H,
    cfg: &ServeConfig,
    mut on_session: impl FnMut(&SessionReport),
) -> Result<(), ServeError> {
    // Waits are `readable`'s; a receive never blocks.
    sock.set_nonblocking(true)?;
    hw.configure().map_err(ServeError::Hardware)?;
    let n = hw.dof();
    let mut inbuf = [0u8; MAX_PACKET];
    loop {
        // Wait for a HELLO.
        let started = Instant::now();
        let peer = loop {
            let deadline = match cfg.idle_timeout {
                Some(t) if started.elapsed() >= t => return Err(ServeError::Idle(t)),
                Some(t) => started + t,
                None => Instant::now() + Duration::from_secs(1),
            };
            if !super::readable(sock, deadline)? {
                continue;
            }
            let (len, from) = match sock.recv_from(&mut inbuf) {
                Ok(x) => x,
                Err(e) if is_timeout(&e) => continue,
                Err(e) => return Err(e.into()),
            };
            let mut c = Command::new(n);
            if protocol::decode_command(&inbuf[..len], n, cfg.key.as_ref(), &mut c).is_ok()
                && c.flags & flags::HELLO != 0
            {
                break (from, c.session);
            }
        };
        let (peer, hello) = peer;
        let mut plant = Plant {
            hw: &mut *hw,
            cfg,
            sock,
            peer,
            sample: Sample::new(n),
            applied: Applied::new(n),
            state: State::new(n),
            command: Command::new(n),
            u: vec![0.0; n],
            inbuf: [0; MAX_PACKET],
            outbuf: [0; MAX_PACKET],
            sent_at: Instant::now(),
            report: SessionReport {
                peer: Some(peer),
                ..SessionReport::default()
            },
            latched: 0,
            misses: 0,
            recent: [true; 100],
            answered: None,
        };
        plant.state.hello = hello;
        plant.run()?;
        on_session(&plant.report);
        if cfg.once {
            return Ok(());
        }
    }
}

fn is_timeout(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock
            | std::io::ErrorKind::TimedOut
            | std::io::ErrorKind::Interrupted
            | std::io::ErrorKind::ConnectionRefused
    )
}

enum Got {
    /// A command echoing the current period.
    Current,
    /// A repeat of the previous period's command (lockstep: send the state again).
    Repeat,
    /// The controller ended the run.
    Stop,
    /// A new controller said hello after the watchdog latched the safe state (the old one is
    /// gone): the session ends at once so that the new one starts.
    Hello,
    /// Nothing before the deadline.
    Nothing,
}

impl<H: Hardware + ?Sized> Plant<'_, H> {
    fn run(&mut self) -> Result<(), ServeError> {
        self.hw.activate().map_err(ServeError::Hardware)?;
        self.state.session = protocol::fresh_nonce();
        let mut k: u64 = 0;
        self.sense(k)?;
        self.send_state()?;
        let period_ns = (self.cfg.period * 1e9).round() as i64;
        let mut next_tick = clock::now_ns() + period_ns;
        loop {
            let got = if self.cfg.lockstep {
                self.receive(k, Instant::now() + self.cfg.lockstep_timeout)?
            } else {
                let deadline = Instant::now()
                    + Duration::from_nanos((next_tick - clock::now_ns()).max(0) as u64);
                let mut got = Got::Nothing;
                while Instant::now() < deadline {
                    match self.receive(k, deadline)? {
                        Got::Current => got = Got::Current,
                        Got::Stop => {
                            got = Got::Stop;
                            break;
                        }
                        Got::Hello => {
                            got = Got::Hello;
                            break;
                        }
                        _ => {}
                    }
                }
                clock::sleep_until_ns(next_tick);
                next_tick += period_ns;
                got
            };
            match got {
                Got::Stop => {
                    self.report.ended = "the controller stopped the run".into();
                    self.state.status |= status::STOPPED;
                    self.hw.deactivate(&vec![0.0; self.u.len()]);
                    let _ = self.send_state();
                    return Ok(());
                }
                Got::Repeat => {
                    self.send_state()?;
                    continue;
                }
                Got::Hello => {
                    self.report.ended =
                        "controller silent, safe state latched; a new controller said hello".into();
                    return Ok(());
                }
                Got::Nothing if self.cfg.lockstep => {
                    self.report.ended =
                        format!("no command for {:?} in lockstep", self.cfg.lockstep_timeout);
                    self.hw.deactivate(&vec![0.0; self.u.len()]);
                    return Ok(());
                }
                Got::Nothing => {
                    self.misses += 1;
                    self.report.held += 1;
                    self.state.status |= status::HOLDING;
                    if self.misses > self.cfg.watchdog_periods && self.latched == 0 {
                        self.latched = fault::WATCHDOG;
                    }
                }
                Got::Current => {
                    self.misses = 0;
                    self.state.status &= !status::HOLDING;
                    self.report.applied += 1;
                    let n = self.u.len();
                    self.u.copy_from_slice(&self.command.u[..n]);
                }
            }
            self.recent[(k % 100) as usize] = matches!(got, Got::Current);
            if self.cfg.fault_at == Some(k) && self.latched == 0 {
                self.latched = fault::INJECTED;
            }
            if self.latched != 0 {
                self.u.fill(0.0);
            }
            // One period under the command (or the held one, or zero when latched).
            if let Err(e) = self.hw.write(&self.u, &mut self.applied) {
                self.latched |= match e {
                    HardwareError::Diverged { .. } => fault::DIVERGED,
                    _ => fault::DEVICE,
                };
            }
            k += 1;
            self.report.periods = k;
            self.sense(k)?;
            self.send_state()?;
            if self.latched != 0 && self.report.fault == 0 {
                self.report.fault = self.latched;
            }
            if self.latched != 0 && self.cfg.lockstep {
                self.report.ended = format!("fault latched (bits {:#x})", self.latched);
                return Ok(());
            }
            if self.latched != 0 && self.misses > self.cfg.watchdog_periods + 1000 {
                // The controller is gone: the drive is at zero; wait for a new HELLO.
                self.report.ended = "controller silent; safe state latched".into();
                return Ok(());
            }
        }
    }

    /// Samples the hardware at period `k` into the state packet.
    fn sense(&mut self, k: u64) -> Result<(), ServeError> {
        let n = self.u.len();
        if let Err(e) = self.hw.read(&mut self.sample) {
            self.latched |= match e {
                HardwareError::Diverged { .. } => fault::DIVERGED,
                _ => fault::DEVICE,
            };
        }
        let s = &mut self.state;
        s.seq = k;
        s.time_ns = (k as f64 * self.cfg.period * 1e9).round() as u64;
        if self.cfg.counts {
            s.kind = Kind::Counts;
            for (c, &v) in s.counts[..n].iter_mut().zip(&self.sample.counts) {
                // Whole numbers: the cast is exact. A reading without counts cannot be sent.
                if v.is_finite() && v.abs() < 9.0e15 {
                    *c = v as i64;
                } else {
                    *c = 0;
                    self.latched |= fault::DEVICE;
                }
            }
        } else {
            s.q_meas[..n].copy_from_slice(&self.sample.q_meas);
            s.qd_est[..n].copy_from_slice(&self.sample.qd_est);
        }
        let truth = self.hw.has_truth();
        if truth {
            s.q[..n].copy_from_slice(&self.sample.q);
            s.qd[..n].copy_from_slice(&self.sample.qd);
        }
        s.dac[..n].copy_from_slice(&self.applied.dac);
        s.drive[..n].copy_from_slice(&self.applied.drive);
        s.current[..n].copy_from_slice(&self.applied.current);
        s.status = (s.status & status::HOLDING)
            | if truth { status::TRUTH } else { 0 }
            | if self.cfg.lockstep {
                status::LOCKSTEP
            } else {
                0
            }
            | if self.latched != 0 { status::FAULT } else { 0 };
        s.fault = self.latched;
        let ok = self.recent.iter().filter(|&&r| r).count();
        s.success_rate = ok as f32 / self.recent.len() as f32;
        Ok(())
    }

    fn send_state(&mut self) -> Result<(), ServeError> {
        let len = protocol::encode_state(&self.state, self.cfg.key.as_ref(), &mut self.outbuf);
        match self.sock.send_to(&self.outbuf[..len], self.peer) {
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {}
            Err(e) => return Err(e.into()),
        }
        self.sent_at = Instant::now();
        Ok(())
    }

    /// Receives until `deadline` or the first packet that matters for period `k`.
    fn receive(&mut self, k: u64, deadline: Instant) -> Result<Got, ServeError> {
        let n = self.u.len();
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Ok(Got::Nothing);
            }
            let spin = self
                .cfg
                .busy_poll
                .filter(|_| self.answered != Some(k))
                .map(|w| (self.sent_at, self.sent_at + w));
            if !super::socket::wait(self.sock, deadline, spin)? {
                return Ok(Got::Nothing);
            }
            let (len, from) = match self.sock.recv_from(&mut self.inbuf) {
                Ok(x) => x,
                Err(e) if is_timeout(&e) => {
                    continue;
                }
                Err(e) => return Err(e.into()),
            };
            let mut c = Command::new(n);
            if self.latched & fault::WATCHDOG != 0
                && protocol::decode_command(&self.inbuf[..len], n, self.cfg.key.as_ref(), &mut c)
                    .is_ok()
                && c.flags & flags::HELLO != 0
                && c.session != self.state.session
            {
                // The controller was lost and the drive is at zero: a restarted one (any
                // address; with a key, only one that holds it) need not wait for the session
                // to time out.
                return Ok(Got::Hello);
            }
            if from != self.peer {
                self.report.dropped[5] += 1;
                continue;
            }
            match protocol::decode_command(&self.inbuf[..len], n, self.cfg.key.as_ref(), &mut c) {
                Err(Reject::Size) => self.report.dropped[0] += 1,
                Err(Reject::Tag) => self.report.dropped[2] += 1,
                Err(_) => self.report.dropped[1] += 1,
                Ok(()) if c.session != self.state.session => {
                    // A HELLO from the same peer while running: a restarted controller.
                    self.report.dropped[3] += 1;
                }
                Ok(()) if c.flags & flags::STOP != 0 => return Ok(Got::Stop),
                Ok(()) if c.seq == k && !c.u[..n].iter().all(|u| u.is_finite()) => {
                    self.report.dropped[1] += 1;
                }
                Ok(()) if c.seq == k => {
                    let rtt = self.sent_at.elapsed().as_nanos();
                    self.state.round_trip_ns = u32::try_from(rtt).unwrap_or(u32::MAX - 1);
                    self.command = c;
                    self.answered = Some(k);
                    return Ok(Got::Current);
                }
                Ok(()) if k > 0 && c.seq == k - 1 => return Ok(Got::Repeat),
                Ok(()) => self.report.dropped[4] += 1,
            }
        }
    }
}
