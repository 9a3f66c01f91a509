//! The packet decoders of the UDP protocol on arbitrary bytes: they never panic, accept only
//! well-formed packets, and with a key reject any packet changed in any bit.

use fuzzytrack::hardware::udp::Key;
use fuzzytrack::hardware::udp::protocol::{
    self, Command, MAX_JOINTS, MAX_PACKET, Reject, State, command_len, state_len,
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
    ) {
        // Past the magic, version and joint count, so that the body is read.
        let mut bytes = Vec::with_capacity(8 + tail.len());
        bytes.extend_from_slice(if state { b"FTst" } else { b"FTcm" });
        bytes.extend_from_slice(&1u16.to_le_bytes());
        bytes.extend_from_slice(&(joints as u16).to_le_bytes());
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
    ) {
        let s = a_state(n, &vals, seq, session);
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

#[test]
fn a_short_key_is_refused() {
    assert!(Key::new(b"short").is_err());
    assert!(Key::new(&[7u8; 16]).is_ok());
}
