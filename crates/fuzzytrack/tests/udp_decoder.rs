//! The packet decoders of the UDP protocol on arbitrary bytes: they never panic, accept only
//! well-formed packets, and with a key reject any packet changed in any bit.

use fuzzytrack::hardware::udp::Key;
use fuzzytrack::hardware::udp::protocol::{
    self, Command, Kind, MAX_JOINTS, MAX_PACKET, Reject, State, command_len, state_len,
};
use proptest::prelude::*;

fn key() -> Key {
    Key::new(b"sixteen or more bytes of key").unwrap()
}

fn a_state(n: usize, vals: &[f64], seq: u64, session: u64) -> State {
    let mut s = State::new(n);
    s.seq = seq;
    s.session = session;
    s.hello = session ^ 0xA5A5;
    s.time_ns = seq * 1_000_000;
    s.status = 5;
    s.fault = 2;
    s.success_rate = 0.75;
    s.round_trip_ns = 1234;
    for i in 0..n {
        s.q_meas[i] = vals[i % vals.len()];
        s.qd_est[i] = -vals[(i + 1) % vals.len()];
        s.q[i] = 2.0 * vals[i % vals.len()];
        s.qd[i] = f64::from(i as u32);
        s.dac[i] = 0.5;
        s.drive[i] = -0.25;
        s.current[i] = 1e-3;
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn decoding_arbitrary_bytes_never_panics(
        bytes in proptest::collection::vec(any::<u8>(), 0..MAX_PACKET + 64),
        joints in 0usize..MAX_JOINTS + 4,
        keyed in any::<bool>(),
    ) {
        let k = key();
        let k = keyed.then_some(&k);
        let mut s = State::new(2);
        let before = s;
        if protocol::decode_state(&bytes, joints, k, &mut s).is_err() {
            prop_assert_eq!(format!("{s:?}"), format!("{before:?}"), "unchanged when dropped");
        }
        let mut c = Command::new(2);
        let _ = protocol::decode_command(&bytes, joints, k, &mut c);
    }

    #[test]
    fn arbitrary_bytes_with_a_valid_header_still_never_panic(
        tail in proptest::collection::vec(any::<u8>(), 0..MAX_PACKET),
        joints in 1usize..=MAX_JOINTS,
        state in any::<bool>(),
        counts in any::<bool>(),
    ) {
        // Past the magic, version, joint count and kind (a state of angles or of raw counts),
        // so that the body is read.
        let mut bytes = Vec::with_capacity(8 + tail.len());
        bytes.extend_from_slice(if state { b"FTst" } else { b"FTcm" });
        bytes.extend_from_slice(&1u16.to_le_bytes());
        bytes.push(joints as u8);
        bytes.push(u8::from(state && counts));
        bytes.extend_from_slice(&tail);
        let len = if state { state_len(joints, false) } else { command_len(joints, false) };
        bytes.resize(len, 0x5A);
        let ok = if state {
            protocol::decode_state(&bytes, joints, None, &mut State::new(1)).is_ok()
        } else {
            protocol::decode_command(&bytes, joints, None, &mut Command::new(1)).is_ok()
        };
        prop_assert!(ok, "a well-formed packet without a key is accepted");
        // With a key, the same bytes lack a valid tag.
        bytes.resize(len + 32, 0);
        let k = key();
        let r = if state {
            protocol::decode_state(&bytes, joints, Some(&k), &mut State::new(1))
        } else {
            protocol::decode_command(&bytes, joints, Some(&k), &mut Command::new(1))
        };
        prop_assert_eq!(r, Err(Reject::Tag));
    }

    #[test]
    fn states_round_trip_and_any_changed_bit_is_refused_with_a_key(
        n in 1usize..=MAX_JOINTS,
        vals in proptest::collection::vec(-1e6f64..1e6, 1..8),
        seq in any::<u64>(),
        session in any::<u64>(),
        bit in any::<usize>(),
        counts in proptest::option::of(proptest::collection::vec(any::<i64>(), MAX_JOINTS)),
    ) {
        let mut s = a_state(n, &vals, seq, session);
        if let Some(c) = &counts {
            // Raw counts: the position field holds them, the velocity field NaN.
            s.kind = Kind::Counts;
            s.counts[..n].copy_from_slice(&c[..n]);
            s.q_meas = [f64::NAN; MAX_JOINTS];
            s.qd_est[..n].fill(f64::NAN);
        }
        let k = key();
        let mut buf = [0u8; MAX_PACKET + 1];
        let len = protocol::encode_state(&s, Some(&k), &mut buf);
        prop_assert_eq!(len, state_len(n, true));
        let mut back = State::new(n);
        protocol::decode_state(&buf[..len], n, Some(&k), &mut back).unwrap();
        prop_assert_eq!(format!("{back:?}"), format!("{s:?}"));
        let at = bit % (8 * len);
        buf[at / 8] ^= 1 << (at % 8);
        prop_assert!(protocol::decode_state(&buf[..len], n, Some(&k), &mut back).is_err());
        // Another key.
        buf[at / 8] ^= 1 << (at % 8);
        let other = Key::new(b"another key of sixteen bytes").unwrap();
        prop_assert_eq!(
            protocol::decode_state(&buf[..len], n, Some(&other), &mut back),
            Err(Reject::Tag)
        );
        // Cut short, or one byte too long.
        prop_assert_eq!(
            protocol::decode_state(&buf[..len - 1], n, Some(&k), &mut back),
            Err(Reject::Size)
        );
        prop_assert_eq!(
            protocol::decode_state(&buf[..=len], n, Some(&k), &mut back),
            Err(Reject::Size)
        );
    }

    #[test]
    fn commands_round_trip_and_any_changed_bit_is_refused_with_a_key(
        n in 1usize..=MAX_JOINTS,
        u in proptest::collection::vec(-30.0f64..30.0, MAX_JOINTS),
        seq in any::<u64>(),
        flags in 0u32..4,
        bit in any::<usize>(),
    ) {
        let mut c = Command::new(n);
        c.seq = seq;
        c.session = seq.rotate_left(7);
        c.flags = flags;
        c.u[..n].copy_from_slice(&u[..n]);
        let k = key();
        let mut buf = [0u8; MAX_PACKET];
        let len = protocol::encode_command(&c, Some(&k), &mut buf);
        prop_assert_eq!(len, command_len(n, true));
        let mut back = Command::new(n);
        protocol::decode_command(&buf[..len], n, Some(&k), &mut back).unwrap();
        prop_assert_eq!(back, c);
        let at = bit % (8 * len);
        buf[at / 8] ^= 1 << (at % 8);
        prop_assert!(protocol::decode_command(&buf[..len], n, Some(&k), &mut back).is_err());
    }
}

#[test]
fn a_state_is_not_a_command_and_the_joint_count_must_match() {
    let s = a_state(2, &[0.1, 0.2], 3, 4);
    let mut buf = [0u8; MAX_PACKET];
    let len = protocol::encode_state(&s, None, &mut buf);
    let mut c = Command::new(2);
    // A state of 2 joints (168 bytes) is not a command of 2 joints (48 bytes).
    assert_eq!(
        protocol::decode_command(&buf[..len], 2, None, &mut c),
        Err(Reject::Size)
    );
    let mut st = State::new(3);
    assert_eq!(
        protocol::decode_state(&buf[..len], 3, None, &mut st),
        Err(Reject::Size)
    );
    // Same length, another joint count in the header.
    buf[6] = 3;
    assert_eq!(
        protocol::decode_state(&buf[..len], 2, None, &mut st),
        Err(Reject::Joints)
    );
    buf[6] = 2;
    buf[4] = 2;
    assert_eq!(
        protocol::decode_state(&buf[..len], 2, None, &mut st),
        Err(Reject::Version)
    );
    buf[4] = 1;
    buf[0] = b'X';
    assert_eq!(
        protocol::decode_state(&buf[..len], 2, None, &mut st),
        Err(Reject::Magic)
    );
    assert!(protocol::decode_state(&buf[..len], 0, None, &mut st).is_err());
    assert!(protocol::decode_state(&buf[..len], MAX_JOINTS + 1, None, &mut st).is_err());
}

/// A state of raw counts, one joint, no key: 56 + 56 bytes written out from the table of
/// `docs/protocol.md`, not by the encoder.
#[rustfmt::skip]
const HAND_BUILT_COUNTS: [u8; 112] = [
    b'F', b'T', b's', b't',                         //  0 magic
    0x01, 0x00,                                     //  4 version 1
    0x01,                                           //  6 joints 1
    0x01,                                           //  7 kind 1: raw counts
    0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11, //  8 session 0x1122334455667788
    0x07, 0, 0, 0, 0, 0, 0, 0,                      // 16 sequence 7
    0xC0, 0xCF, 0x6A, 0, 0, 0, 0, 0,                // 24 plant time 7 ms = 7 000 000 ns
    0x0C, 0, 0, 0,                                  // 32 status TRUTH | LOCKSTEP
    0, 0, 0, 0,                                     // 36 fault none
    0x00, 0x00, 0x80, 0x3F,                         // 40 success rate 1.0f32
    0xFF, 0xFF, 0xFF, 0xFF,                         // 44 round trip unknown
    0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01, // 48 hello 0x0102030405060708
    0x2E, 0xFB, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, // 56 counts -1234 (i64)
    0, 0, 0, 0, 0, 0, 0xF8, 0x7F,                   // 64 qd_est NaN
    0, 0, 0, 0, 0, 0, 0xD0, 0x3F,                   // 72 q 0.25
    0, 0, 0, 0, 0, 0, 0xE0, 0xBF,                   // 80 qd -0.5
    0, 0, 0, 0, 0, 0, 0x00, 0x40,                   // 88 dac 2.0
    0, 0, 0, 0, 0, 0, 0xF8, 0x3F,                   // 96 drive 1.5
    0, 0, 0, 0, 0, 0, 0x00, 0x00,                   // 104 current 0.0
];

#[test]
fn a_hand_built_state_of_raw_counts_decodes_to_the_spec_s_values() {
    let mut s = State::new(1);
    protocol::decode_state(&HAND_BUILT_COUNTS, 1, None, &mut s).unwrap();
    assert_eq!(s.kind, Kind::Counts);
    assert_eq!(s.counts[0], -1234);
    assert!(s.q_meas[0].is_nan() && s.qd_est[0].is_nan());
    assert_eq!(
        (s.session, s.seq, s.time_ns, s.status, s.fault, s.hello),
        (
            0x1122_3344_5566_7788,
            7,
            7_000_000,
            12,
            0,
            0x0102_0304_0506_0708
        )
    );
    assert_eq!((s.success_rate, s.round_trip_ns), (1.0, u32::MAX));
    assert_eq!(
        (s.q[0], s.qd[0], s.dac[0], s.drive[0], s.current[0]),
        (0.25, -0.5, 2.0, 1.5, 0.0)
    );
    // The encoder writes the same bytes.
    let mut buf = [0u8; MAX_PACKET];
    let len = protocol::encode_state(&s, None, &mut buf);
    assert_eq!(&buf[..len], &HAND_BUILT_COUNTS[..]);
    // The paper's sensor chain (a 16-bit ADC on ±10 V, a 0.033 V/° potentiometer): the spec's
    // `q = c lsb / S`, lsb = 20 V / 65536, worked out here in degrees.
    let joint = fuzzytrack::rig::RigParams::paper().joints[0];
    let want_deg = -1234.0 * (20.0 / 65536.0) / 0.033;
    let q = joint.angle_of_counts(s.counts[0] as f64).unwrap();
    assert!((q.to_degrees() - want_deg).abs() < 1e-12, "{q}");
    assert!((want_deg - -11.411_72).abs() < 1e-5);
}

#[test]
fn a_state_of_an_unknown_kind_or_size_is_refused() {
    let mut s = State::new(1);
    let before = s;
    let mut bytes = HAND_BUILT_COUNTS;
    bytes[7] = 2;
    assert_eq!(
        protocol::decode_state(&bytes, 1, None, &mut s),
        Err(Reject::Kind)
    );
    assert_eq!(
        protocol::decode_state(&HAND_BUILT_COUNTS[..111], 1, None, &mut s),
        Err(Reject::Size)
    );
    let mut longer = HAND_BUILT_COUNTS.to_vec();
    longer.push(0);
    assert_eq!(
        protocol::decode_state(&longer, 1, None, &mut s),
        Err(Reject::Size)
    );
    bytes[7] = 1;
    bytes[6] = 2;
    assert_eq!(
        protocol::decode_state(&bytes, 1, None, &mut s),
        Err(Reject::Joints)
    );
    assert_eq!(
        format!("{s:?}"),
        format!("{before:?}"),
        "unchanged when dropped"
    );
    // Kind 0 of the same bytes: an angle of whatever the counts' bits are as a float.
    bytes[6] = 1;
    bytes[7] = 0;
    protocol::decode_state(&bytes, 1, None, &mut s).unwrap();
    assert_eq!(s.kind, Kind::Angles);
    assert_eq!(s.q_meas[0].to_bits(), -1234i64 as u64);
}

#[test]
fn a_short_key_is_refused() {
    assert!(Key::new(b"short").is_err());
    assert!(Key::new(&[7u8; 16]).is_ok());
}
