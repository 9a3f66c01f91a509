//! The monotonic clock and absolute-deadline sleeping (`clock_nanosleep` with
//! `TIMER_ABSTIME` on `CLOCK_MONOTONIC`): a period's deadline is `start + k T`, so that a late
//! wake-up does not shift every later one, as a relative sleep would.

/// Nanoseconds on `CLOCK_MONOTONIC`.
#[must_use]
pub fn now_ns() -> i64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe {
        libc::clock_gettime(libc::CLOCK_MONOTONIC, &raw mut ts);
    }
    ts.tv_sec * 1_000_000_000 + ts.tv_nsec
}

/// Sleeps until `deadline_ns` on `CLOCK_MONOTONIC` (returns at once if it has passed).
/// Restarts after a signal: the deadline is absolute.
pub fn sleep_until_ns(deadline_ns: i64) {
    let ts = libc::timespec {
        tv_sec: deadline_ns.div_euclid(1_000_000_000),
        tv_nsec: deadline_ns.rem_euclid(1_000_000_000),
    };
    loop {
        // SAFETY: `ts` is a valid timespec; the remaining-time pointer may be null with
        // TIMER_ABSTIME.
        let r = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &raw const ts,
                std::ptr::null_mut(),
            )
        };
        if r != libc::EINTR {
            return;
        }
    }
}

/// Absolute deadlines `start + k T` with skip-ahead: after an overrun the next deadline is the
/// first one still in the future, and the periods jumped over are counted as missed.
#[derive(Debug, Clone)]
pub struct Pacer {
    period_ns: i64,
    next_ns: i64,
}

impl Pacer {
    /// Deadlines every `period_ns`, the first at `first_ns`.
    #[must_use]
    pub fn new(first_ns: i64, period_ns: i64) -> Self {
        Self {
            period_ns,
            next_ns: first_ns,
        }
    }

    /// The next deadline [ns].
    #[must_use]
    pub fn deadline(&self) -> i64 {
        self.next_ns
    }

    /// Sleeps until the next deadline; returns the lateness of the wake-up [ns] (>= 0).
    pub fn wait(&mut self) -> i64 {
        sleep_until_ns(self.next_ns);
        (now_ns() - self.next_ns).max(0)
    }

    /// Moves to the following deadline, given that the period's work ended at `done_ns`.
    /// Returns the number of periods missed (0 when the work ended in time): their deadlines
    /// passed while it ran, and they are skipped.
    pub fn advance(&mut self, done_ns: i64) -> u64 {
        self.next_ns += self.period_ns;
        if done_ns <= self.next_ns {
            return 0;
        }
        let missed = (done_ns - self.next_ns) / self.period_ns + 1;
        self.next_ns += missed * self.period_ns;
        missed as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skip_ahead_counts_the_deadlines_that_passed() {
        let mut p = Pacer::new(1000, 100);
        assert_eq!(p.advance(1050), 0);
        assert_eq!(p.deadline(), 1100);
        // Work ended at 1100 exactly: still in time for 1200.
        assert_eq!(p.advance(1200), 0);
        assert_eq!(p.deadline(), 1200);
        // Ended at 1350: the deadlines 1300 passed; the next is 1400.
        assert_eq!(p.advance(1350), 1);
        assert_eq!(p.deadline(), 1400);
        // Ended at 1800: 1500, 1600, 1700, 1800 passed (1800 is not in the future).
        assert_eq!(p.advance(1801), 4);
        assert_eq!(p.deadline(), 1900);
    }

    #[test]
    fn sleeping_reaches_the_deadline() {
        let start = now_ns();
        let mut p = Pacer::new(start + 2_000_000, 1_000_000);
        let late = p.wait();
        assert!(now_ns() >= start + 2_000_000);
        assert!(late >= 0);
    }
}
