//! Waiting on a UDP socket and taking what is queued on it, for both ends of the link.
//!
//! ```text
//! readable       ppoll until a packet is queued or the deadline (sleeps; the wake-up
//!                latency of the scheduler is in every round trip)
//! wait           readable, but spinning on a zero-time ppoll inside a window where a packet
//!                is expected (the busy-poll option of both ends): no wake-up latency for a
//!                packet that comes in the window, the CPU busy only for the window
//! Batch::recv    every queued datagram, up to BATCH, in one recvmmsg (MSG_DONTWAIT): the
//!                state and the check that none newer is queued are one system call
//! ```
//!
//! Nothing here allocates.

use std::net::UdpSocket;
use std::os::fd::AsRawFd;
use std::time::Instant;

use super::protocol::MAX_PACKET;

/// Waits until `sock` has a packet to read or `deadline` passes; `true` when it has one.
/// `ppoll` sleeps to the microsecond, where a socket's receive time-out is rounded up to the
/// kernel's tick (4 ms at 250 Hz), longer than a control period.
///
/// # Errors
/// The system's error (not for an interrupted wait: that waits on).
pub fn readable(sock: &UdpSocket, deadline: Instant) -> std::io::Result<bool> {
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let ts = libc::timespec {
            tv_sec: left.as_secs() as libc::time_t,
            tv_nsec: libc::c_long::from(left.subsec_nanos() as i32),
        };
        let mut fd = libc::pollfd {
            fd: sock.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd, a valid timespec, no signal mask.
        let r = unsafe { libc::ppoll(&raw mut fd, 1, &raw const ts, std::ptr::null()) };
        match r {
            0 => return Ok(false),
            r if r > 0 => return Ok(true),
            _ => {
                let e = std::io::Error::last_os_error();
                if e.kind() != std::io::ErrorKind::Interrupted {
                    return Err(e);
                }
            }
        }
    }
}

/// Waits like [`readable`] until a packet is queued or `deadline` passes, but inside the
/// window `spin = (from, until)` by polling with a zero time-out in a loop instead of
/// sleeping, so that a packet arriving in the window is seen at once, not after the
/// scheduler's wake-up. Outside the window it sleeps; the CPU is busy only in the window.
///
/// # Errors
/// The system's error.
pub fn wait(
    sock: &UdpSocket,
    deadline: Instant,
    spin: Option<(Instant, Instant)>,
) -> std::io::Result<bool> {
    let (from, until) = spin.map_or((deadline, deadline), |(f, u)| (f, u.min(deadline)));
    loop {
        let now = Instant::now();
        if now >= from && now < until {
            if readable(sock, now)? {
                return Ok(true);
            }
            std::hint::spin_loop();
            continue;
        }
        // Asleep until the window opens, or past it until the deadline.
        let wake = if now < from {
            from.min(deadline)
        } else {
            deadline
        };
        if readable(sock, wake)? {
            return Ok(true);
        }
        if wake >= deadline {
            return Ok(false);
        }
    }
}

/// A receive that found nothing (time-out, interrupted, an ICMP refusal from a plant not yet
/// or no longer there): wait on.
pub fn quiet(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock
            | std::io::ErrorKind::TimedOut
            | std::io::ErrorKind::ConnectionRefused
            | std::io::ErrorKind::Interrupted
    )
}

/// Datagrams taken from a socket in one `recvmmsg`.
pub const BATCH: usize = 4;

/// Preallocated room for [`BATCH`] datagrams.
#[derive(Debug, Clone)]
pub struct Batch {
    bufs: [[u8; MAX_PACKET]; BATCH],
    lens: [usize; BATCH],
    truncated: [bool; BATCH],
    count: usize,
}

impl Default for Batch {
    fn default() -> Self {
        Self {
            bufs: [[0; MAX_PACKET]; BATCH],
            lens: [0; BATCH],
            truncated: [false; BATCH],
            count: 0,
        }
    }
}

impl Batch {
    /// Takes the datagrams queued on `sock`, up to [`BATCH`], without waiting; returns how
    /// many (0 when none is queued, or on a refusal by ICMP).
    ///
    /// # Errors
    /// The system's error.
    pub fn recv(&mut self, sock: &UdpSocket) -> std::io::Result<usize> {
        // SAFETY: all-zero iovec and mmsghdr are valid (null pointers, zero lengths).
        let mut iov: [libc::iovec; BATCH] = unsafe { std::mem::zeroed() };
        let mut msgs: [libc::mmsghdr; BATCH] = unsafe { std::mem::zeroed() };
        for ((v, m), buf) in iov.iter_mut().zip(&mut msgs).zip(&mut self.bufs) {
            v.iov_base = buf.as_mut_ptr().cast();
            v.iov_len = buf.len();
            m.msg_hdr.msg_iov = v;
            m.msg_hdr.msg_iovlen = 1;
        }
        // SAFETY: BATCH headers, each with one iovec into a buffer of ours of MAX_PACKET
        // bytes, alive for the call; no time-out.
        let r = unsafe {
            libc::recvmmsg(
                sock.as_raw_fd(),
                msgs.as_mut_ptr(),
                BATCH as libc::c_uint,
                libc::MSG_DONTWAIT,
                std::ptr::null_mut(),
            )
        };
        if r < 0 {
            let e = std::io::Error::last_os_error();
            self.count = 0;
            return if quiet(&e) { Ok(0) } else { Err(e) };
        }
        self.count = r as usize;
        for (i, m) in msgs.iter().take(self.count).enumerate() {
            self.lens[i] = m.msg_len as usize;
            self.truncated[i] = m.msg_hdr.msg_flags & libc::MSG_TRUNC != 0;
        }
        Ok(self.count)
    }

    /// Datagram `i` of the last [`recv`](Self::recv), or `None` when it did not fit in
    /// [`MAX_PACKET`] bytes (too long for any packet of the protocol).
    #[must_use]
    pub fn packet(&self, i: usize) -> Option<&[u8]> {
        (!self.truncated[i]).then(|| &self.bufs[i][..self.lens[i]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_batch_takes_every_queued_datagram_and_flags_the_oversized() {
        let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        tx.connect(rx.local_addr().unwrap()).unwrap();
        let mut batch = Batch::default();
        assert_eq!(batch.recv(&rx).unwrap(), 0, "nothing queued: no wait");
        // Five datagrams, the third longer than any packet of the protocol.
        for len in [10, 20, MAX_PACKET + 1, 40, 50] {
            tx.send(&vec![7u8; len]).unwrap();
        }
        let soon = Instant::now() + Duration::from_secs(5);
        assert!(readable(&rx, soon).unwrap());
        for _ in 0..100 {
            // Loopback delivers at once, but let the five be queued before counting.
            if batch.recv(&rx).unwrap() > 0 {
                break;
            }
        }
        let mut lens: Vec<Option<usize>> = (0..batch.count)
            .map(|i| batch.packet(i).map(<[u8]>::len))
            .collect();
        if batch.count < 5 {
            let more = batch.recv(&rx).unwrap();
            lens.extend((0..more).map(|i| batch.packet(i).map(<[u8]>::len)));
        }
        assert_eq!(lens, [Some(10), Some(20), None, Some(40), Some(50)]);
        // A window that ends before the deadline: spins, then sleeps to the deadline.
        let start = Instant::now();
        let window = Some((start, start + Duration::from_millis(2)));
        assert!(!wait(&rx, start + Duration::from_millis(5), window).unwrap());
        assert!(start.elapsed() >= Duration::from_millis(5));
        // A packet that comes in the window, or before it opens, is taken.
        tx.send(&[1]).unwrap();
        let start = Instant::now();
        let later = Some((
            start + Duration::from_secs(1),
            start + Duration::from_secs(2),
        ));
        assert!(wait(&rx, start + Duration::from_secs(5), later).unwrap());
        assert!(start.elapsed() < Duration::from_secs(1));
    }
}
