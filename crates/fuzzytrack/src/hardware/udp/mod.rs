//! A plant across UDP: the controller's end of the protocol of `docs/protocol.md` (the
//! client, [`UdpRig`]) and the plant's end serving the digital twin ([`server`]).
//!
//! The plant owns the clock: it sends a state packet every period (or, in lockstep, after
//! each command); the controller answers each with a command echoing its sequence number.
//! Packets of the wrong size, magic, version or joint count, with a bad tag, of another
//! session or with a sequence number not newer than the last one accepted are dropped and
//! counted, never acted on. Nothing here allocates after `configure`.
//!
//! A plant may send its position sensors' raw counts instead of angles ([`protocol::Kind`]);
//! the controller then converts them with the scenario's sensor model
//! ([`JointRigParams::angle_of_counts`], the twin's own conversion) and estimates the velocity
//! with the scenario's estimator over the samples' spacing, `(k - k_prev) T`:
//!
//! ```text
//! q_meas,k = angle_of_counts(c_k)      qd_est,k = estimator(q_meas,k, q_meas,prev, (k - k_prev) T)
//! ```

pub mod protocol;
pub mod server;
pub mod socket;

use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

pub use protocol::Key;
use protocol::{Command, Kind, MAX_PACKET, Reject, State, flags, status};
pub use socket::readable;
use socket::{BATCH, Batch};

use super::{Applied, Fault, Hardware, HardwareError, Reading, Report, Sample};
use crate::rig::{DifferentiatorState, JointRigParams, VelocityEstimator};

/// Settings of the controller's end.
#[derive(Debug, Clone)]
pub struct UdpConfig {
    /// The plant's address.
    pub plant: SocketAddr,
    /// The shared key (required for any address but loopback).
    pub key: Option<Key>,
    /// Control period [s].
    pub period: f64,
    /// How long to wait for the plant's first state before giving up.
    pub start_timeout: Duration,
    /// Periods without a valid state before the link counts as lost (a plant on its own
    /// clock).
    pub link_timeout_periods: u32,
    /// A lockstep plant: resend the command after this long without an answer ...
    pub lockstep_retry: Duration,
    /// ... and give up after this long without one.
    pub lockstep_timeout: Duration,
    /// Spin instead of sleeping for this long before the plant's next state is due (the last
    /// one's arrival plus a period; in lockstep, from the command on): a state arriving then
    /// is taken without the scheduler's wake-up latency. Costs about this over the period
    /// of the control thread's CPU. `None`: always sleep in `ppoll`.
    pub busy_poll: Option<Duration>,
    /// The scenario's rig (each joint's position sensor and velocity estimator), to convert
    /// the states of a plant that sends raw counts; `None` refuses such a plant.
    pub sensors: Option<Vec<JointRigParams>>,
}

impl UdpConfig {
    /// Settings for the plant at `plant` with the given control period: no key, 3 s to
    /// start, 10 periods of silence, lockstep retries every 5 ms for up to 2 s.
    #[must_use]
    pub fn new(plant: SocketAddr, period: f64) -> Self {
        Self {
            plant,
            key: None,
            period,
            start_timeout: Duration::from_secs(3),
            link_timeout_periods: 10,
            lockstep_retry: Duration::from_millis(5),
            lockstep_timeout: Duration::from_secs(2),
            busy_poll: None,
            sensors: None,
        }
    }
}

impl UdpConfig {
    /// Loopback needs no key; any other address does.
    ///
    /// # Errors
    /// A message naming the address.
    pub fn check_address(addr: &SocketAddr, key: bool) -> Result<(), String> {
        if !addr.ip().is_loopback() && !key {
            return Err(format!(
                "{addr} is not a loopback address: a shared key is required (--key-file FILE or \
                 the FUZZYTRACK_KEY environment variable), and every packet is then \
                 authenticated"
            ));
        }
        Ok(())
    }
}

/// Packets dropped by the controller's end, by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Dropped {
    /// Wrong size.
    pub size: u64,
    /// Wrong magic, version or joint count.
    pub header: u64,
    /// A kind of state this controller cannot use: unknown, raw counts it has no sensor model
    /// for, or another kind than the session's first state.
    pub kind: u64,
    /// Bad tag.
    pub tag: u64,
    /// Another session.
    pub session: u64,
    /// Not newer than the last accepted (duplicate, reordered, replayed).
    pub stale: u64,
}

/// The controller's end of the link to a plant.
#[derive(Debug)]
pub struct UdpRig {
    name: String,
    config: UdpConfig,
    dof: usize,
    socket: Option<UdpSocket>,
    state: State,
    pending: bool,
    command: Command,
    batch: Batch,
    out: [u8; MAX_PACKET],
    out_len: usize,
    session: u64,
    hello: u64,
    last_seq: Option<u64>,
    received: Option<u64>,
    lockstep: bool,
    truth: bool,
    silent_periods: u32,
    round_trip: Option<i64>,
    dropped: Dropped,
    resent: u64,
    stale_periods: u64,
    /// The kind of the session's states (fixed by its first state).
    kind: Option<Kind>,
    /// Why the last state of raw counts was refused.
    refused: Option<Refusal>,
    differentiators: Vec<DifferentiatorState>,
    /// Sequence number of the last state converted from counts.
    last_converted: Option<u64>,
    /// When the plant's next state is due (the last one's arrival plus a period).
    next_due: Option<Instant>,
}

/// Why a controller cannot use a plant's raw counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Refusal {
    /// No sensor model was given.
    NoModel,
    /// The joint's sensor has no counts.
    NoCounts(usize),
    /// The joint's velocity estimator needs the true velocity, which the plant does not send.
    NeedsTruth(usize),
}

impl Refusal {
    fn explain(self, plant: &str) -> String {
        let head = format!("{plant} sends its sensors' raw counts (docs/protocol.md, kind 1)");
        match self {
            Self::NoModel => format!("{head}, and this controller has no sensor model for them"),
            Self::NoCounts(i) => format!(
                "{head}, but the scenario's rig.joint[{i}].sensor reads no counts (exact, or an \
                 ADC without bits): run the controller on the plant's scenario"
            ),
            Self::NeedsTruth(i) => format!(
                "{head}, but the scenario's rig.joint[{i}].velocity is exact, which needs the \
                 true velocity, and the plant does not send it: use backward_difference or \
                 filtered"
            ),
        }
    }
}

impl UdpRig {
    /// A link to the plant of `config` for `dof` joints (nothing is opened yet).
    ///
    /// # Errors
    /// A message when the address needs a key or the joint count is out of range.
    pub fn new(config: UdpConfig, dof: usize) -> Result<Self, String> {
        UdpConfig::check_address(&config.plant, config.key.is_some())?;
        if dof == 0 || dof > protocol::MAX_JOINTS {
            return Err(format!(
                "{dof} joints: the protocol carries 1 to {}",
                protocol::MAX_JOINTS
            ));
        }
        if let Some(sensors) = config.sensors.as_ref().filter(|s| s.len() != dof) {
            return Err(format!(
                "a sensor model of {} joints for {dof} joints",
                sensors.len()
            ));
        }
        Ok(Self {
            name: format!("udp://{}", config.plant),
            config,
            dof,
            socket: None,
            state: State::new(dof),
            pending: false,
            command: Command::new(dof),
            batch: Batch::default(),
            out: [0; MAX_PACKET],
            out_len: 0,
            session: 0,
            hello: 0,
            last_seq: None,
            received: None,
            lockstep: false,
            truth: false,
            silent_periods: 0,
            round_trip: None,
            dropped: Dropped::default(),
            resent: 0,
            stale_periods: 0,
            kind: None,
            refused: None,
            differentiators: vec![DifferentiatorState::default(); dof],
            last_converted: None,
            next_due: None,
        })
    }

    /// Packets dropped so far.
    #[must_use]
    pub fn dropped(&self) -> Dropped {
        self.dropped
    }

    /// The kind of the session's states (angles or raw counts), once the first one came.
    #[must_use]
    pub fn kind(&self) -> Option<Kind> {
        self.kind
    }

    /// Whether the plant runs in lockstep.
    #[must_use]
    pub fn lockstep(&self) -> bool {
        self.lockstep
    }

    fn socket(&self) -> &UdpSocket {
        self.socket.as_ref().expect("configured")
    }

    fn send_out(&self) -> Result<(), HardwareError> {
        match self.socket().send(&self.out[..self.out_len]) {
            Ok(_) => Ok(()),
            // The plant is gone (ICMP port unreachable on a connected socket): the next
            // receive times out and the link is lost; sending goes on meanwhile.
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => Ok(()),
            Err(e) => Err(Fault::Io { kind: e.kind() }.into()),
        }
    }

    fn encode(&mut self, flags_: u32) {
        self.command.session = if flags_ & flags::HELLO != 0 {
            self.hello
        } else {
            self.session
        };
        self.command.flags = flags_;
        self.out_len =
            protocol::encode_command(&self.command, self.config.key.as_ref(), &mut self.out);
    }

    /// Checks datagram `i` of the last batch; `true` when it is a valid state newer than the
    /// last accepted, now in `self.state`. Counts what it drops.
    fn accept(&mut self, i: usize) -> bool {
        let mut s = self.state;
        let key = self.config.key.as_ref();
        let decoded = match self.batch.packet(i) {
            Some(packet) => protocol::decode_state(packet, self.dof, key, &mut s),
            None => Err(Reject::Size),
        };
        match decoded {
            Err(Reject::Size) => self.dropped.size += 1,
            Err(Reject::Tag) => self.dropped.tag += 1,
            Err(Reject::Kind) => self.dropped.kind += 1,
            Err(_) => self.dropped.header += 1,
            Ok(()) if s.hello != self.hello || (self.session != 0 && s.session != self.session) => {
                self.dropped.session += 1;
            }
            Ok(()) if self.newest().is_some_and(|l| s.seq <= l) => self.dropped.stale += 1,
            Ok(()) if !self.usable(&s) => self.dropped.kind += 1,
            Ok(()) => {
                self.kind = Some(s.kind);
                self.state = s;
                self.received = Some(s.seq);
                return true;
            }
        }
        false
    }

    /// Whether a state's kind is the session's and, for raw counts, whether the sensor model
    /// converts them (else the reason is kept for the error at start).
    fn usable(&mut self, s: &State) -> bool {
        if self.kind.is_some_and(|k| k != s.kind) {
            return false;
        }
        if s.kind == Kind::Counts {
            self.refused = self.counts_refusal(s.status & status::TRUTH != 0);
            return self.refused.is_none();
        }
        true
    }

    fn counts_refusal(&self, truth: bool) -> Option<Refusal> {
        let Some(sensors) = &self.config.sensors else {
            return Some(Refusal::NoModel);
        };
        sensors.iter().enumerate().find_map(|(i, j)| {
            if !j.has_counts() {
                Some(Refusal::NoCounts(i))
            } else if j.velocity == VelocityEstimator::Exact && !truth {
                Some(Refusal::NeedsTruth(i))
            } else {
                None
            }
        })
    }

    /// The measured angles and estimated velocities of the state of raw counts in
    /// `self.state`, into `sample`.
    fn convert(&mut self, sample: &mut Sample) {
        let s = &self.state;
        let sensors = self.config.sensors.as_deref().unwrap_or_default();
        // The spacing of the samples: one period, or more after states the plant sent and
        // this controller did not answer.
        let gap = self
            .last_converted
            .map_or(1, |last| s.seq.saturating_sub(last).max(1));
        self.last_converted = Some(s.seq);
        let dt = gap as f64 * self.config.period;
        for (i, joint) in sensors.iter().enumerate() {
            let counts = s.counts[i] as f64;
            let q = joint.angle_of_counts(counts).unwrap_or(f64::NAN);
            let qd_true = if self.truth { s.qd[i] } else { f64::NAN };
            sample.counts[i] = counts;
            sample.q_meas[i] = q;
            sample.qd_est[i] = self.differentiators[i].update(&joint.velocity, q, qd_true, dt);
        }
    }

    /// The sequence number of the newest state accepted (consumed or not).
    fn newest(&self) -> Option<u64> {
        self.received.max(self.last_seq)
    }

    /// Waits until `deadline` for a valid state newer than the last accepted; `true` when one
    /// is in `self.state`. Takes every datagram queued with it, so that a controller that
    /// fell behind answers the plant's latest state, not an old one.
    fn receive_until(&mut self, deadline: Instant) -> Result<bool, HardwareError> {
        loop {
            if Instant::now() >= deadline {
                return Ok(false);
            }
            let spin = self.config.busy_poll.map(|w| {
                let due = self.next_due.unwrap_or_else(Instant::now);
                (due.checked_sub(w).unwrap_or(due), deadline)
            });
            let sock = self.socket.as_ref().expect("configured");
            if !socket::wait(sock, deadline, spin).map_err(|e| Fault::Io { kind: e.kind() })? {
                return Ok(false);
            }
            if self.take_queued()? {
                self.next_due = (!self.lockstep).then(|| Instant::now() + self.period());
                return Ok(true);
            }
        }
    }

    /// Every datagram queued on the socket, a batch per system call (one, while the
    /// controller keeps up); `true` when one was a valid state newer than the last accepted.
    fn take_queued(&mut self) -> Result<bool, HardwareError> {
        let mut fresh = false;
        loop {
            let sock = self.socket.as_ref().expect("configured");
            let got = self
                .batch
                .recv(sock)
                .map_err(|e| Fault::Io { kind: e.kind() })?;
            for i in 0..got {
                fresh |= self.accept(i);
            }
            if got < BATCH {
                return Ok(fresh);
            }
        }
    }

    fn period(&self) -> Duration {
        Duration::from_secs_f64(self.config.period)
    }
}

impl Hardware for UdpRig {
    fn name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> usize {
        self.dof
    }

    fn has_truth(&self) -> bool {
        self.truth
    }

    fn paces(&self) -> bool {
        true
    }

    fn round_trip_ns(&self) -> Option<i64> {
        self.round_trip
    }

    fn counters(&self) -> Vec<(&'static str, u64)> {
        let d = self.dropped;
        vec![
            ("dropped_size", d.size),
            ("dropped_header", d.header),
            ("dropped_kind", d.kind),
            ("dropped_tag", d.tag),
            ("dropped_session", d.session),
            ("dropped_stale", d.stale),
            ("resent", self.resent),
            ("stale_periods", self.stale_periods),
        ]
    }

    /// Binds an ephemeral port on the interface that reaches the plant (loopback for a
    /// loopback plant) and connects to the plant, so that packets from anywhere else are
    /// not even received.
    fn configure(&mut self) -> Result<(), HardwareError> {
        let local: SocketAddr = match self.config.plant.ip() {
            IpAddr::V4(ip) if ip.is_loopback() => (ip, 0).into(),
            IpAddr::V6(ip) if ip.is_loopback() => (ip, 0).into(),
            IpAddr::V4(_) => ([0, 0, 0, 0], 0).into(),
            IpAddr::V6(_) => (std::net::Ipv6Addr::UNSPECIFIED, 0).into(),
        };
        let setup = |e: std::io::Error| HardwareError::Setup(format!("{}: {e}", self.name));
        let socket = UdpSocket::bind(local).map_err(setup)?;
        socket.connect(self.config.plant).map_err(setup)?;
        // Waits are `readable`'s; a receive never blocks.
        socket.set_nonblocking(true).map_err(setup)?;
        self.socket = Some(socket);
        Ok(())
    }

    /// Says hello every 100 ms until the plant's first state arrives (a new session), or
    /// gives up after the start timeout.
    fn activate(&mut self) -> Result<(), HardwareError> {
        let start = Instant::now();
        self.session = 0;
        self.hello = protocol::fresh_nonce();
        self.last_seq = None;
        self.received = None;
        self.kind = None;
        self.refused = None;
        self.last_converted = None;
        self.next_due = None;
        for d in &mut self.differentiators {
            d.reset();
        }
        self.command = Command::new(self.dof);
        self.encode(flags::HELLO);
        while start.elapsed() < self.config.start_timeout {
            self.send_out()?;
            let wait = (Instant::now() + Duration::from_millis(100))
                .min(start + self.config.start_timeout);
            if self.receive_until(wait)? {
                self.session = self.state.session;
                self.lockstep = self.state.status & status::LOCKSTEP != 0;
                self.truth = self.state.status & status::TRUTH != 0;
                self.pending = true;
                self.silent_periods = 0;
                return Ok(());
            }
        }
        if let Some(r) = self.refused {
            return Err(HardwareError::Setup(r.explain(&self.name)));
        }
        Err(Fault::NoPlant {
            waited_ms: start.elapsed().as_millis() as u32,
        }
        .into())
    }

    /// The next state: waits up to 1.5 periods for it (a stale period after that; in lockstep,
    /// resends the last command instead), and gives up when the link has been silent for the
    /// link timeout.
    fn read(&mut self, sample: &mut Sample) -> Result<Reading, HardwareError> {
        if !self.pending {
            if self.lockstep {
                // No clock on the plant's side: no period passes while a packet is lost.
                // Resend the command until the plant answers (it answers a repeat with its
                // latest state), up to the lockstep timeout.
                let since = Instant::now();
                let mut tries: u32 = 0;
                while !self.receive_until(Instant::now() + self.config.lockstep_retry)? {
                    let waited = since.elapsed();
                    if waited >= self.config.lockstep_timeout {
                        return Err(Fault::NoAnswer {
                            waited_ms: u32::try_from(waited.as_millis()).unwrap_or(u32::MAX),
                            resends: tries,
                        }
                        .into());
                    }
                    tries = tries.saturating_add(1);
                    self.resent += 1;
                    self.send_out()?;
                }
            } else if !self.receive_until(Instant::now() + self.period().mul_f64(1.5))? {
                self.silent_periods += 1;
                if self.silent_periods > self.config.link_timeout_periods {
                    return Err(Fault::LinkLost {
                        periods: self.silent_periods,
                    }
                    .into());
                }
                self.stale_periods += 1;
                return Ok(Reading::Stale);
            }
        }
        self.pending = false;
        self.silent_periods = 0;
        let s = &self.state;
        if s.status & status::FAULT != 0 {
            return Err(Fault::Plant { bits: s.fault }.into());
        }
        self.last_seq = Some(s.seq);
        self.round_trip = (s.round_trip_ns != u32::MAX).then_some(i64::from(s.round_trip_ns));
        let n = self.dof;
        sample.k = s.seq;
        if s.kind == Kind::Counts {
            self.convert(sample);
        } else {
            sample.q_meas.copy_from_slice(&s.q_meas[..n]);
            sample.qd_est.copy_from_slice(&s.qd_est[..n]);
            sample.counts.fill(f64::NAN);
        }
        let s = &self.state;
        if self.truth {
            sample.q.copy_from_slice(&s.q[..n]);
            sample.qd.copy_from_slice(&s.qd[..n]);
        } else {
            sample.q.copy_from_slice(&sample.q_meas);
            sample.qd.copy_from_slice(&sample.qd_est);
        }
        sample.applied.dac.copy_from_slice(&s.dac[..n]);
        sample.applied.drive.copy_from_slice(&s.drive[..n]);
        sample.applied.current.copy_from_slice(&s.current[..n]);
        Ok(Reading::Fresh)
    }

    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        self.command.seq = self.last_seq.unwrap_or(0);
        self.command.u[..self.dof].copy_from_slice(command);
        self.encode(0);
        applied.clear();
        self.send_out().map(|()| Report::Later)
    }

    /// The state that reports the last command: one already received (a state with a fault
    /// ends the run before it is read), or the next one, waited for a few periods (in
    /// lockstep resending the command, up to the lockstep timeout).
    fn last_applied(&mut self, applied: &mut Applied) {
        applied.clear();
        let unread = self.received.is_some() && self.received > self.last_seq;
        if !unread {
            let wait = if self.lockstep {
                self.config.lockstep_timeout
            } else {
                self.period().mul_f64(5.0).max(Duration::from_millis(50))
            };
            let deadline = Instant::now() + wait;
            loop {
                let step = if self.lockstep {
                    (Instant::now() + self.config.lockstep_retry).min(deadline)
                } else {
                    deadline
                };
                match self.receive_until(step) {
                    Ok(true) => break,
                    Ok(false) if Instant::now() < deadline => {
                        self.resent += 1;
                        if self.send_out().is_err() {
                            return;
                        }
                    }
                    Ok(false) | Err(_) => return,
                }
            }
        }
        let n = self.dof;
        let s = &self.state;
        applied.dac.copy_from_slice(&s.dac[..n]);
        applied.drive.copy_from_slice(&s.drive[..n]);
        applied.current.copy_from_slice(&s.current[..n]);
        self.last_seq = Some(s.seq);
    }

    /// Sends the safe command with the stop flag, three times (UDP may lose one).
    fn deactivate(&mut self, safe: &[f64]) {
        if self.socket.is_none() {
            return;
        }
        self.command.seq = self.last_seq.unwrap_or(0);
        self.command.u[..self.dof].copy_from_slice(safe);
        self.encode(flags::STOP);
        for _ in 0..3 {
            let _ = self.send_out();
        }
    }
}
