//! The log of a real-time run: the control thread hands each row to a preallocated lock-free
//! single-producer single-consumer ring ([`rtrb`]); another thread drains it into a [`Log`].
//! Pushing a row copies a few hundred bytes and never allocates, locks or blocks: when the ring
//! is full (the drain stalled for the ring's length), the row is dropped and counted.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::sim::{Channel, Log, LogSink, Row};

const CHANNELS: usize = Channel::ALL.len();

/// The control thread's end of the ring: a [`LogSink`].
pub struct RingSink {
    producer: rtrb::Producer<f64>,
    scratch: Vec<f64>,
    dof: usize,
    width: usize,
    dropped: Arc<AtomicU64>,
    names: Arc<std::sync::OnceLock<&'static [&'static str]>>,
}

/// The drain's end of the ring.
pub struct RingDrain {
    consumer: rtrb::Consumer<f64>,
    scratch: Vec<f64>,
    dof: usize,
    max_internals: usize,
    dropped: Arc<AtomicU64>,
    names: Arc<std::sync::OnceLock<&'static [&'static str]>>,
}

/// A ring with room for `rows` rows of `dof` joints and up to `max_internals` internal
/// signals per joint.
#[must_use]
pub fn ring(dof: usize, max_internals: usize, rows: usize) -> (RingSink, RingDrain) {
    let max_width = 1 + CHANNELS * dof + max_internals * dof;
    let (producer, consumer) = rtrb::RingBuffer::new(max_width * rows.max(1));
    let dropped = Arc::new(AtomicU64::new(0));
    let names = Arc::new(std::sync::OnceLock::new());
    (
        RingSink {
            producer,
            scratch: vec![0.0; max_width],
            dof,
            width: 1 + CHANNELS * dof,
            dropped: Arc::clone(&dropped),
            names: Arc::clone(&names),
        },
        RingDrain {
            consumer,
            scratch: vec![0.0; max_width],
            dof,
            max_internals,
            dropped,
            names,
        },
    )
}

impl RingSink {
    /// Rows dropped because the ring was full.
    #[must_use]
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

impl LogSink for RingSink {
    /// Fixes the row width; a controller with more internal signals than the ring was made
    /// for has them cut (the ring was sized for the controller that runs).
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]) {
        assert_eq!(dof, self.dof, "the ring was made for {} joints", self.dof);
        let _ = self.names.set(internal_names);
        self.width = (1 + CHANNELS * dof + internal_names.len() * dof).min(self.scratch.len());
    }

    #[inline]
    fn record(&mut self, row: &Row<'_>) {
        let n = self.dof;
        self.scratch[0] = row.t;
        for (c, ch) in Channel::ALL.into_iter().enumerate() {
            self.scratch[1 + c * n..1 + (c + 1) * n].copy_from_slice(row.channel(ch));
        }
        let internals = row.internals();
        let room = self.width - 1 - CHANNELS * n;
        let m = internals.len().min(room);
        self.scratch[1 + CHANNELS * n..1 + CHANNELS * n + m].copy_from_slice(&internals[..m]);
        if self
            .producer
            .push_entire_slice(&self.scratch[..self.width])
            .is_err()
        {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }
}

impl RingDrain {
    /// Moves every complete row waiting in the ring into `log`. Returns the rows moved.
    pub fn drain_into(&mut self, log: &mut Log) -> usize {
        let names: &'static [&'static str] = self.names.get().copied().unwrap_or(&[]);
        let n = self.dof;
        let m = names.len().min(self.max_internals) * n;
        let width = 1 + CHANNELS * n + m;
        let mut moved = 0;
        while self.consumer.slots() >= width {
            if self
                .consumer
                .pop_entire_slice(&mut self.scratch[..width])
                .is_err()
            {
                break;
            }
            let (values, internals) = self.scratch[1..width].split_at(CHANNELS * n);
            log.record(&Row::from_flat(self.scratch[0], n, values, internals));
            moved += 1;
        }
        moved
    }

    /// The controller's internal signal names, once the run has begun.
    #[must_use]
    pub fn internal_names(&self) -> Option<&'static [&'static str]> {
        self.names.get().copied()
    }

    /// Whether the control thread's end is gone.
    #[must_use]
    pub fn is_abandoned(&self) -> bool {
        self.consumer.is_abandoned()
    }

    /// Rows dropped because the ring was full.
    #[must_use]
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}
