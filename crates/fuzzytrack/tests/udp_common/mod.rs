//! Loopback helpers for the UDP tests: the twin served in a thread, the controller's end run
//! in this one, and a proxy between them that loses, duplicates, delays, corrupts or injects
//! packets by a rule. Everything binds to 127.0.0.1 and is bounded in time.

#![allow(dead_code)]

use std::net::{SocketAddr, UdpSocket};
use std::os::fd::AsRawFd;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use fuzzytrack::hardware::udp::server::{self, ServeConfig, ServeError, SessionReport};
use fuzzytrack::hardware::udp::{Key, UdpConfig, UdpRig};
use fuzzytrack::hardware::{Applied, Hardware, HardwareError, Reading, Report, Sample, Twin};
use fuzzytrack::model::Robot;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, Log, Outcome, StartError};

/// The paper's scenario cut to `seconds`.
pub fn paper(seconds: f64) -> Scenario {
    let mut s = Scenario::paper();
    s.sim.duration = seconds;
    s
}

/// A key from a fixed phrase.
pub fn key(phrase: &str) -> Key {
    Key::new(phrase.as_bytes()).unwrap()
}

/// The twin, recording every command it was written (to see what the plant applied).
pub struct Recorder {
    pub twin: Twin<Robot>,
    pub written: Vec<Vec<f64>>,
}

impl Hardware for Recorder {
    fn name(&self) -> &str {
        "recorder"
    }
    fn dof(&self) -> usize {
        self.twin.dof()
    }
    fn has_truth(&self) -> bool {
        self.twin.has_truth()
    }
    fn configure(&mut self) -> Result<(), HardwareError> {
        self.twin.configure()
    }
    fn activate(&mut self) -> Result<(), HardwareError> {
        self.written.clear();
        self.twin.activate()
    }
    fn read(&mut self, sample: &mut Sample) -> Result<Reading, HardwareError> {
        self.twin.read(sample)
    }
    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        self.written.push(command.to_vec());
        self.twin.write(command, applied)
    }
    fn deactivate(&mut self, safe: &[f64]) {
        self.twin.deactivate(safe);
    }
}

fn twin(s: &Scenario) -> Twin<Robot> {
    Twin::new(
        s.robot.clone(),
        s.rig.clone(),
        s.initial.clone(),
        s.sim.clone(),
    )
    .unwrap()
}

/// Plant settings on a free loopback port: one session, 5 s to be greeted.
pub fn serve_config(s: &Scenario, lockstep: bool, key: Option<Key>) -> ServeConfig {
    ServeConfig {
        listen: "127.0.0.1:0".parse().unwrap(),
        key,
        lockstep,
        period: s.sim.period,
        watchdog_periods: 10,
        fault_at: None,
        once: true,
        idle_timeout: Some(Duration::from_secs(5)),
        lockstep_timeout: Duration::from_secs(2),
        counts: false,
        busy_poll: None,
    }
}

/// What the plant thread hands back.
pub struct Served {
    pub result: Result<(), ServeError>,
    pub sessions: Vec<SessionReport>,
    pub plant: Recorder,
}

/// Serves the twin of `s` in a thread; returns its address.
pub fn serve(s: &Scenario, cfg: ServeConfig) -> (SocketAddr, JoinHandle<Served>) {
    let sock = server::bind(&cfg).unwrap();
    let addr = sock.local_addr().unwrap();
    let mut plant = Recorder {
        twin: twin(s),
        written: Vec::new(),
    };
    let handle = std::thread::spawn(move || {
        let mut sessions = Vec::new();
        let result = server::serve_on(&sock, &mut plant, &cfg, |r| sessions.push(r.clone()));
        Served {
            result,
            sessions,
            plant,
        }
    });
    (addr, handle)
}

/// The controller's settings for a test: short timeouts.
pub fn client_config(s: &Scenario, plant: SocketAddr, key: Option<Key>) -> UdpConfig {
    UdpConfig {
        key,
        start_timeout: Duration::from_millis(1500),
        lockstep_retry: Duration::from_millis(2),
        lockstep_timeout: Duration::from_secs(1),
        sensors: Some(s.rig.joints.clone()),
        ..UdpConfig::new(plant, s.sim.period)
    }
}

/// Runs `controller` of `s` against the plant of `config`.
pub fn control(
    s: &Scenario,
    controller: &str,
    config: UdpConfig,
) -> (Result<Outcome, StartError>, Log, UdpRig) {
    let n = s.rig.dof();
    let mut rig = UdpRig::new(config, n).unwrap();
    rig.configure().unwrap();
    let mut control = s.control_loop();
    let mut log = Log::with_capacity(n, s.sim.samples());
    let mut c = s.controller(controller).unwrap().build().unwrap();
    let outcome = control.run(c.as_mut(), &mut rig, &mut log);
    (outcome, log, rig)
}

/// `run` of `controller` on `s` in process: the reference.
pub fn reference(s: &Scenario, controller: &str) -> (Outcome, Log) {
    let mut sim = s.simulation();
    let mut c = s.controller(controller).unwrap().build().unwrap();
    let outcome = sim.run(c.as_mut()).unwrap();
    (outcome, sim.log().clone())
}

/// Asserts two logs equal to the bit.
pub fn same_log(a: &Log, b: &Log) {
    assert_eq!(a.len(), b.len(), "rows");
    assert_eq!(a.time(), b.time());
    for ch in Channel::ALL {
        for i in 0..a.dof() {
            let (x, y) = (a.series(ch, i), b.series(ch, i));
            for (k, (x, y)) in x.iter().zip(y).enumerate() {
                assert!(
                    x.to_bits() == y.to_bits(),
                    "{} of joint {i} differs at row {k}: {x} vs {y}",
                    ch.name()
                );
            }
        }
    }
}

/// Direction of a packet through the proxy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    /// Controller to plant (commands).
    ToPlant,
    /// Plant to controller (states).
    ToController,
}

/// What the proxy does with a packet.
pub enum Act {
    /// Forward it.
    Pass,
    /// Lose it.
    Drop,
    /// Forward it twice.
    Twice,
    /// Forward it after this long (later packets overtake it).
    Delay(Duration),
    /// Flip the bits of byte `i % len`, then forward it.
    Corrupt(usize),
    /// Forward it, then these bytes as another packet.
    PassAnd(Vec<u8>),
    /// Forward these bytes instead.
    Replace(Vec<u8>),
}

/// Packets seen by the proxy.
#[derive(Debug, Default, Clone, Copy)]
pub struct ProxyStats {
    pub to_plant: u64,
    pub to_controller: u64,
    pub dropped: u64,
    pub duplicated: u64,
    pub delayed: u64,
    pub corrupted: u64,
    pub injected: u64,
}

/// A proxy on a free loopback port in front of `plant`.
pub struct Proxy {
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<ProxyStats>>,
}

impl Proxy {
    /// Starts forwarding; `rule(direction, index in that direction, packet)` decides. Stops
    /// by itself after `limit`.
    pub fn start<F>(plant: SocketAddr, limit: Duration, mut rule: F) -> Self
    where
        F: FnMut(Dir, u64, &[u8]) -> Act + Send + 'static,
    {
        let front = UdpSocket::bind("127.0.0.1:0").unwrap();
        let back = UdpSocket::bind("127.0.0.1:0").unwrap();
        back.connect(plant).unwrap();
        front.set_nonblocking(true).unwrap();
        back.set_nonblocking(true).unwrap();
        let addr = front.local_addr().unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let stopped = Arc::clone(&stop);
        let handle = std::thread::spawn(move || {
            let started = Instant::now();
            let mut stats = ProxyStats::default();
            let mut controller: Option<SocketAddr> = None;
            let mut later: Vec<(Instant, Dir, Vec<u8>)> = Vec::new();
            let mut buf = [0u8; 2048];
            let send = |dir: Dir, bytes: &[u8], controller: Option<SocketAddr>| match dir {
                Dir::ToPlant => {
                    let _ = back.send(bytes);
                }
                Dir::ToController => {
                    if let Some(c) = controller {
                        let _ = front.send_to(bytes, c);
                    }
                }
            };
            while !stopped.load(Ordering::Relaxed) && started.elapsed() < limit {
                let mut fds = [
                    libc::pollfd {
                        fd: front.as_raw_fd(),
                        events: libc::POLLIN,
                        revents: 0,
                    },
                    libc::pollfd {
                        fd: back.as_raw_fd(),
                        events: libc::POLLIN,
                        revents: 0,
                    },
                ];
                // SAFETY: two valid pollfds.
                unsafe { libc::poll(fds.as_mut_ptr(), 2, 1) };
                let now = Instant::now();
                let mut i = 0;
                while i < later.len() {
                    if later[i].0 <= now {
                        let (_, dir, bytes) = later.remove(i);
                        send(dir, &bytes, controller);
                    } else {
                        i += 1;
                    }
                }
                loop {
                    let (dir, len) = match front.recv_from(&mut buf) {
                        Ok((len, from)) => {
                            controller = Some(from);
                            (Dir::ToPlant, len)
                        }
                        Err(_) => match back.recv(&mut buf) {
                            Ok(len) => (Dir::ToController, len),
                            Err(_) => break,
                        },
                    };
                    let index = match dir {
                        Dir::ToPlant => {
                            stats.to_plant += 1;
                            stats.to_plant - 1
                        }
                        Dir::ToController => {
                            stats.to_controller += 1;
                            stats.to_controller - 1
                        }
                    };
                    let packet = &mut buf[..len];
                    match rule(dir, index, packet) {
                        Act::Pass => send(dir, packet, controller),
                        Act::Drop => stats.dropped += 1,
                        Act::Twice => {
                            stats.duplicated += 1;
                            send(dir, packet, controller);
                            send(dir, packet, controller);
                        }
                        Act::Delay(d) => {
                            stats.delayed += 1;
                            later.push((Instant::now() + d, dir, packet.to_vec()));
                        }
                        Act::Corrupt(at) => {
                            stats.corrupted += 1;
                            packet[at % len] ^= 0xFF;
                            send(dir, packet, controller);
                        }
                        Act::Replace(other) => {
                            stats.corrupted += 1;
                            send(dir, &other, controller);
                        }
                        Act::PassAnd(extra) => {
                            stats.injected += 1;
                            send(dir, packet, controller);
                            send(dir, &extra, controller);
                        }
                    }
                }
            }
            stats
        });
        Self {
            addr,
            stop,
            handle: Some(handle),
        }
    }

    /// Stops the proxy; its counts.
    pub fn finish(mut self) -> ProxyStats {
        self.stop.store(true, Ordering::Relaxed);
        self.handle.take().unwrap().join().unwrap()
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// A small deterministic generator for the proxy's rules.
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
