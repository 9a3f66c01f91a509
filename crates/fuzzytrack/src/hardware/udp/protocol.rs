//! The joint-level UDP protocol (`docs/protocol.md`): fixed-size little-endian packets,
//! encoded and decoded in place with no allocation.
//!
//! ```text
//! state (plant -> controller), 56 + 56 n bytes (+ 32 with a key):
//!   0  magic "FTst"   4 version u16 = 1   6 joints u8   7 kind u8 (0 angles, 1 counts)
//!   8  session u64    16 seq u64
//!  24  plant time [ns] u64   32 status u32   36 fault u32   40 success rate f32
//!  44  round trip [ns] u32   48 hello nonce u64
//!  56  per joint: q_meas qd_est q qd dac drive current (f64 x 7); of kind 1, q_meas is
//!      the sensor's raw counts (i64) and qd_est NaN
//! command (controller -> plant), 32 + 8 n bytes (+ 32 with a key):
//!   0  magic "FTcm"   4 version u16 = 1   6 joints u16   8 session u64 (the nonce in a
//!      HELLO)   16 seq (echo) u64
//!  24  flags u32      28 reserved u32      32 per joint: command f64
//! tag: HMAC-SHA256 of every byte before it, with the shared key
//! ```

use hmac::{Hmac, KeyInit, Mac};
use sha2::Sha256;

/// Protocol version.
pub const VERSION: u16 = 1;
/// Most joints a packet can carry.
pub const MAX_JOINTS: usize = 16;
/// Magic of a state packet.
pub const STATE_MAGIC: [u8; 4] = *b"FTst";
/// Magic of a command packet.
pub const COMMAND_MAGIC: [u8; 4] = *b"FTcm";
/// Bytes of the state header.
pub const STATE_HEADER: usize = 56;
/// Bytes per joint in a state packet.
pub const STATE_JOINT: usize = 56;
/// Bytes of the command header.
pub const COMMAND_HEADER: usize = 32;
/// Bytes of an HMAC-SHA256 tag.
pub const TAG: usize = 32;
/// Largest packet.
pub const MAX_PACKET: usize = STATE_HEADER + STATE_JOINT * MAX_JOINTS + TAG;

/// Status bits of a state packet.
pub mod status {
    /// The plant has latched a safe state (zero drive); see the fault bits.
    pub const FAULT: u32 = 1 << 0;
    /// The last period ran on a held command (the command for it did not arrive in time).
    pub const HOLDING: u32 = 1 << 1;
    /// The `q`, `qd` fields are the true state (a simulated plant).
    pub const TRUTH: u32 = 1 << 2;
    /// The plant advances one period per command (no clock of its own).
    pub const LOCKSTEP: u32 = 1 << 3;
    /// The plant stopped on the controller's request (end of run).
    pub const STOPPED: u32 = 1 << 4;
}

/// Fault bits of a state packet.
pub mod fault {
    /// No valid command for the plant's watchdog count of periods.
    pub const WATCHDOG: u32 = 1 << 0;
    /// The simulated plant diverged numerically.
    pub const DIVERGED: u32 = 1 << 1;
    /// The device reported an error.
    pub const DEVICE: u32 = 1 << 2;
    /// A fault injected for testing (`rig serve --fault-at`).
    pub const INJECTED: u32 = 1 << 3;
}

/// What the position field of a state holds (byte 7 of the header).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kind {
    /// `q_meas` [rad] and `qd_est` [rad/s], as the plant's sensor chain made them (kind 0).
    #[default]
    Angles,
    /// The position sensor's raw counts (i64) in place of `q_meas`, and NaN in place of
    /// `qd_est`: the controller converts them with its sensor model and estimates the
    /// velocity (kind 1).
    Counts,
}

impl Kind {
    /// Its byte in the header.
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Self::Angles => 0,
            Self::Counts => 1,
        }
    }

    /// From its byte in the header.
    #[must_use]
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Angles),
            1 => Some(Self::Counts),
            _ => None,
        }
    }
}

/// Flags of a command packet.
pub mod flags {
    /// The controller asks to start (sent before the first state arrives).
    pub const HELLO: u32 = 1 << 0;
    /// The run is over: go to the safe state without a fault.
    pub const STOP: u32 = 1 << 1;
}

/// Why a packet was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reject {
    /// Wrong length for the joint count and key in use.
    Size,
    /// Not a packet of this protocol, or of the other direction.
    Magic,
    /// Another protocol version.
    Version,
    /// Another joint count.
    Joints,
    /// A kind of state this receiver does not know (see [`Kind`]).
    Kind,
    /// The tag does not match (corrupted, or another key).
    Tag,
}

/// The shared key, ready to tag packets. Tagging does not allocate.
#[derive(Clone)]
pub struct Key(Hmac<Sha256>);

impl std::fmt::Debug for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Key(..)")
    }
}

impl Key {
    /// A key from its bytes (at least 16).
    ///
    /// # Errors
    /// A message when the key is too short.
    pub fn new(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < 16 {
            return Err(format!(
                "the key has {} bytes; at least 16 are needed",
                bytes.len()
            ));
        }
        Ok(Self(
            Hmac::<Sha256>::new_from_slice(bytes).map_err(|e| e.to_string())?,
        ))
    }

    fn tag(&self, data: &[u8], out: &mut [u8]) {
        let mut m = self.0.clone();
        m.update(data);
        out.copy_from_slice(&m.finalize().into_bytes());
    }

    fn verify(&self, data: &[u8], tag: &[u8]) -> bool {
        let mut m = self.0.clone();
        m.update(data);
        m.verify_slice(tag).is_ok()
    }
}

/// A fresh non-zero 64-bit number for a session id or a HELLO nonce: from the kernel's
/// random source, or, failing that, from the clock, the process id and a counter.
#[must_use]
pub fn fresh_nonce() -> u64 {
    use std::io::Read as _;
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let mut bytes = [0u8; 8];
    let random = std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut bytes))
        .is_ok();
    let n = if random {
        u64::from_le_bytes(bytes)
    } else {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let c = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        t ^ (u64::from(std::process::id()) << 40) ^ c.rotate_left(20)
    };
    n.max(1)
}

/// Bytes of a state packet for `n` joints.
#[must_use]
pub fn state_len(n: usize, key: bool) -> usize {
    STATE_HEADER + STATE_JOINT * n + if key { TAG } else { 0 }
}

/// Bytes of a command packet for `n` joints.
#[must_use]
pub fn command_len(n: usize, key: bool) -> usize {
    COMMAND_HEADER + 8 * n + if key { TAG } else { 0 }
}

/// A state packet's contents. Fixed size: no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Joints.
    pub joints: usize,
    /// The plant's session (random at start).
    pub session: u64,
    /// The nonce of the HELLO that opened the session, echoed: the controller's proof that
    /// the session is fresh (not a replay of an older one).
    pub hello: u64,
    /// Period index.
    pub seq: u64,
    /// Plant time [ns].
    pub time_ns: u64,
    /// [`status`] bits.
    pub status: u32,
    /// [`fault`] bits.
    pub fault: u32,
    /// Share of the last periods whose command arrived in time [0, 1].
    pub success_rate: f32,
    /// Round trip of the last command as the plant measured it (state sent to command
    /// received) [ns]; `u32::MAX` unknown.
    pub round_trip_ns: u32,
    /// What the position field holds.
    pub kind: Kind,
    /// Measured position [rad] (of [`Kind::Angles`]; NaN once decoded from counts).
    pub q_meas: [f64; MAX_JOINTS],
    /// The position sensor's raw counts (of [`Kind::Counts`]; 0 otherwise).
    pub counts: [i64; MAX_JOINTS],
    /// Estimated velocity [rad/s].
    pub qd_est: [f64; MAX_JOINTS],
    /// True position [rad] (with [`status::TRUTH`]), else NaN.
    pub q: [f64; MAX_JOINTS],
    /// True velocity [rad/s], else NaN.
    pub qd: [f64; MAX_JOINTS],
    /// DAC output over the previous period.
    pub dac: [f64; MAX_JOINTS],
    /// Drive output over the previous period.
    pub drive: [f64; MAX_JOINTS],
    /// Motor current at the start of the previous period [A].
    pub current: [f64; MAX_JOINTS],
}

impl State {
    /// An empty state for `joints` joints.
    #[must_use]
    pub fn new(joints: usize) -> Self {
        Self {
            joints,
            session: 0,
            hello: 0,
            seq: 0,
            time_ns: 0,
            status: 0,
            fault: 0,
            success_rate: 1.0,
            round_trip_ns: u32::MAX,
            kind: Kind::Angles,
            q_meas: [f64::NAN; MAX_JOINTS],
            counts: [0; MAX_JOINTS],
            qd_est: [f64::NAN; MAX_JOINTS],
            q: [f64::NAN; MAX_JOINTS],
            qd: [f64::NAN; MAX_JOINTS],
            dac: [f64::NAN; MAX_JOINTS],
            drive: [f64::NAN; MAX_JOINTS],
            current: [f64::NAN; MAX_JOINTS],
        }
    }
}

/// A command packet's contents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Joints.
    pub joints: usize,
    /// The plant's session, echoed; in a HELLO, the controller's fresh nonce instead.
    pub session: u64,
    /// The sequence number of the state this command answers.
    pub seq: u64,
    /// [`flags`] bits.
    pub flags: u32,
    /// Command per joint [drive unit].
    pub u: [f64; MAX_JOINTS],
}

impl Command {
    /// An empty command for `joints` joints.
    #[must_use]
    pub fn new(joints: usize) -> Self {
        Self {
            joints,
            session: 0,
            seq: 0,
            flags: 0,
            u: [0.0; MAX_JOINTS],
        }
    }
}

fn put_u16(b: &mut [u8], at: usize, v: u16) {
    b[at..at + 2].copy_from_slice(&v.to_le_bytes());
}
fn put_u32(b: &mut [u8], at: usize, v: u32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}
fn put_u64(b: &mut [u8], at: usize, v: u64) {
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
}
fn put_f64(b: &mut [u8], at: usize, v: f64) {
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
}
fn put_i64(b: &mut [u8], at: usize, v: i64) {
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
}
fn get_i64(b: &[u8], at: usize) -> i64 {
    let mut a = [0; 8];
    a.copy_from_slice(&b[at..at + 8]);
    i64::from_le_bytes(a)
}
fn get_u16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}
fn get_u32(b: &[u8], at: usize) -> u32 {
    let mut a = [0; 4];
    a.copy_from_slice(&b[at..at + 4]);
    u32::from_le_bytes(a)
}
fn get_u64(b: &[u8], at: usize) -> u64 {
    let mut a = [0; 8];
    a.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(a)
}
fn get_f64(b: &[u8], at: usize) -> f64 {
    f64::from_bits(get_u64(b, at))
}

fn seal(buf: &mut [u8], body: usize, key: Option<&Key>) -> usize {
    match key {
        Some(k) => {
            let (data, tag) = buf.split_at_mut(body);
            k.tag(data, &mut tag[..TAG]);
            body + TAG
        }
        None => body,
    }
}

/// The common checks: length, magic, version, joints, tag. A state's joint count is the
/// byte at 6 (the byte at 7 is its [`Kind`]); a command's is the u16 at 6.
fn open(
    buf: &[u8],
    magic: [u8; 4],
    len: usize,
    joints: usize,
    key: Option<&Key>,
) -> Result<(), Reject> {
    if buf.len() != len {
        return Err(Reject::Size);
    }
    if buf[..4] != magic {
        return Err(Reject::Magic);
    }
    if get_u16(buf, 4) != VERSION {
        return Err(Reject::Version);
    }
    let n = if magic == STATE_MAGIC {
        usize::from(buf[6])
    } else {
        usize::from(get_u16(buf, 6))
    };
    if n != joints {
        return Err(Reject::Joints);
    }
    if let Some(k) = key {
        let body = len - TAG;
        if !k.verify(&buf[..body], &buf[body..]) {
            return Err(Reject::Tag);
        }
    }
    Ok(())
}

/// Encodes `s` into `buf` (at least [`state_len`] bytes); returns the length.
pub fn encode_state(s: &State, key: Option<&Key>, buf: &mut [u8]) -> usize {
    let n = s.joints;
    buf[..4].copy_from_slice(&STATE_MAGIC);
    put_u16(buf, 4, VERSION);
    buf[6] = n as u8;
    buf[7] = s.kind.code();
    put_u64(buf, 8, s.session);
    put_u64(buf, 16, s.seq);
    put_u64(buf, 24, s.time_ns);
    put_u32(buf, 32, s.status);
    put_u32(buf, 36, s.fault);
    buf[40..44].copy_from_slice(&s.success_rate.to_le_bytes());
    put_u32(buf, 44, s.round_trip_ns);
    put_u64(buf, 48, s.hello);
    for i in 0..n {
        let at = STATE_HEADER + STATE_JOINT * i;
        match s.kind {
            Kind::Angles => {
                put_f64(buf, at, s.q_meas[i]);
                put_f64(buf, at + 8, s.qd_est[i]);
            }
            Kind::Counts => {
                put_i64(buf, at, s.counts[i]);
                put_f64(buf, at + 8, f64::NAN);
            }
        }
        for (j, v) in [s.q[i], s.qd[i], s.dac[i], s.drive[i], s.current[i]]
            .into_iter()
            .enumerate()
        {
            put_f64(buf, at + 16 + 8 * j, v);
        }
    }
    seal(buf, STATE_HEADER + STATE_JOINT * n, key)
}

/// Decodes a state packet for `joints` joints into `s`.
///
/// # Errors
/// Why it was dropped; `s` is then unchanged.
pub fn decode_state(
    buf: &[u8],
    joints: usize,
    key: Option<&Key>,
    s: &mut State,
) -> Result<(), Reject> {
    if joints == 0 || joints > MAX_JOINTS {
        return Err(Reject::Joints);
    }
    open(
        buf,
        STATE_MAGIC,
        state_len(joints, key.is_some()),
        joints,
        key,
    )?;
    let kind = Kind::from_code(buf[7]).ok_or(Reject::Kind)?;
    s.joints = joints;
    s.kind = kind;
    s.session = get_u64(buf, 8);
    s.seq = get_u64(buf, 16);
    s.time_ns = get_u64(buf, 24);
    s.status = get_u32(buf, 32);
    s.fault = get_u32(buf, 36);
    s.success_rate = f32::from_le_bytes([buf[40], buf[41], buf[42], buf[43]]);
    s.round_trip_ns = get_u32(buf, 44);
    s.hello = get_u64(buf, 48);
    for i in 0..joints {
        let at = STATE_HEADER + STATE_JOINT * i;
        match kind {
            Kind::Angles => {
                s.q_meas[i] = get_f64(buf, at);
                s.counts[i] = 0;
            }
            Kind::Counts => {
                s.q_meas[i] = f64::NAN;
                s.counts[i] = get_i64(buf, at);
            }
        }
        s.qd_est[i] = get_f64(buf, at + 8);
        s.q[i] = get_f64(buf, at + 16);
        s.qd[i] = get_f64(buf, at + 24);
        s.dac[i] = get_f64(buf, at + 32);
        s.drive[i] = get_f64(buf, at + 40);
        s.current[i] = get_f64(buf, at + 48);
    }
    Ok(())
}

/// Encodes `c` into `buf` (at least [`command_len`] bytes); returns the length.
pub fn encode_command(c: &Command, key: Option<&Key>, buf: &mut [u8]) -> usize {
    let n = c.joints;
    buf[..4].copy_from_slice(&COMMAND_MAGIC);
    put_u16(buf, 4, VERSION);
    put_u16(buf, 6, n as u16);
    put_u64(buf, 8, c.session);
    put_u64(buf, 16, c.seq);
    put_u32(buf, 24, c.flags);
    put_u32(buf, 28, 0);
    for i in 0..n {
        put_f64(buf, COMMAND_HEADER + 8 * i, c.u[i]);
    }
    seal(buf, COMMAND_HEADER + 8 * n, key)
}

/// Decodes a command packet for `joints` joints into `c`.
///
/// # Errors
/// Why it was dropped; `c` is then unchanged.
pub fn decode_command(
    buf: &[u8],
    joints: usize,
    key: Option<&Key>,
    c: &mut Command,
) -> Result<(), Reject> {
    if joints == 0 || joints > MAX_JOINTS {
        return Err(Reject::Joints);
    }
    open(
        buf,
        COMMAND_MAGIC,
        command_len(joints, key.is_some()),
        joints,
        key,
    )?;
    c.joints = joints;
    c.session = get_u64(buf, 8);
    c.seq = get_u64(buf, 16);
    c.flags = get_u32(buf, 24);
    for i in 0..joints {
        c.u[i] = get_f64(buf, COMMAND_HEADER + 8 * i);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_is_the_documented_one() {
        let mut s = State::new(2);
        s.session = 0x0102_0304_0506_0708;
        s.seq = 9;
        s.q_meas[1] = 1.5;
        let mut buf = [0u8; MAX_PACKET];
        let len = encode_state(&s, None, &mut buf);
        assert_eq!(len, 56 + 2 * 56);
        assert_eq!(&buf[..4], b"FTst");
        assert_eq!(buf[4..8], [1, 0, 2, 0]);
        assert_eq!(buf[8], 0x08, "little-endian");
        assert_eq!(buf[16], 9);
        assert_eq!(buf[56 + 56..56 + 56 + 8], 1.5f64.to_le_bytes());
        let c = Command::new(2);
        assert_eq!(encode_command(&c, None, &mut buf), 32 + 16);
    }
}
