//! The recording of a run: one row per control sample, preallocated.
//!
//! Each per-joint [`Channel`] is stored as a contiguous series per joint, so that
//! `log.series(Channel::E, 0)` is a slice over time. Controller internals (the SMC's sliding
//! surface `s`, the FLC's Lyapunov function `V`, ...) are stored the same way under the names
//! the controller gives.

/// A per-joint recorded quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Reference position `q_ref` [rad].
    QRef,
    /// Reference velocity `qd_ref` [rad/s].
    QdRef,
    /// Reference acceleration `qdd_ref` [rad/s²].
    QddRef,
    /// True position `q` [rad].
    Q,
    /// True velocity `qd` [rad/s].
    Qd,
    /// Measured position `q_meas` [rad].
    QMeas,
    /// Estimated velocity `qd_est` [rad/s].
    QdEst,
    /// True position error `e = q_ref - q` [rad].
    E,
    /// True velocity error `ed = qd_ref - qd` [rad/s].
    Ed,
    /// Controller output at this sample [drive unit: V or N m].
    Command,
    /// DAC output held over the following period (after computation delay, clipping and
    /// quantisation) [drive unit].
    Dac,
    /// Drive output over the following period: motor terminal voltage [V] or joint torque
    /// [N m] for a torque drive.
    Drive,
    /// Motor current at the start of the period [A]; 0 for a torque drive.
    Current,
}

impl Channel {
    /// Every channel, in storage order.
    pub const ALL: [Self; 13] = [
        Self::QRef,
        Self::QdRef,
        Self::QddRef,
        Self::Q,
        Self::Qd,
        Self::QMeas,
        Self::QdEst,
        Self::E,
        Self::Ed,
        Self::Command,
        Self::Dac,
        Self::Drive,
        Self::Current,
    ];

    /// Column name stem (`q_ref`, `e`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::QRef => "q_ref",
            Self::QdRef => "qd_ref",
            Self::QddRef => "qdd_ref",
            Self::Q => "q",
            Self::Qd => "qd",
            Self::QMeas => "q_meas",
            Self::QdEst => "qd_est",
            Self::E => "e",
            Self::Ed => "ed",
            Self::Command => "command",
            Self::Dac => "dac",
            Self::Drive => "drive",
            Self::Current => "current",
        }
    }

    /// Unit of the channel; `drive_unit` is the command's unit (`V` or `N m`).
    #[must_use]
    pub fn unit(self, drive_unit: &'static str, torque_drive: bool) -> &'static str {
        match self {
            Self::QRef | Self::Q | Self::QMeas | Self::E => "rad",
            Self::QdRef | Self::Qd | Self::QdEst | Self::Ed => "rad/s",
            Self::QddRef => "rad/s^2",
            Self::Command | Self::Dac => drive_unit,
            Self::Drive => {
                if torque_drive {
                    "N m"
                } else {
                    "V"
                }
            }
            Self::Current => "A",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The recording of one run.
#[derive(Debug, Clone)]
pub struct Log {
    dof: usize,
    capacity: usize,
    rows: usize,
    time: Vec<f64>,
    data: Vec<f64>,
    internal_names: &'static [&'static str],
    internals: Vec<f64>,
}

impl Log {
    /// A log for `dof` joints with room for `capacity` samples.
    #[must_use]
    pub fn with_capacity(dof: usize, capacity: usize) -> Self {
        Self {
            dof,
            capacity,
            rows: 0,
            time: Vec::with_capacity(capacity),
            data: vec![0.0; Channel::ALL.len() * dof * capacity],
            internal_names: &[],
            internals: Vec::new(),
        }
    }

    /// The memory [bytes] that [`Log::with_capacity`] allocates for `dof` joints and
    /// `capacity` samples, plus room for `internals` internal signals per joint (what
    /// [`Log::reset`] adds for a controller that has them). Computed without allocating, so
    /// that a caller can refuse a run too large for the machine before it starts.
    #[must_use]
    pub fn bytes_for(dof: usize, capacity: usize, internals: usize) -> u64 {
        let per_sample = 1 + (Channel::ALL.len() + internals) * dof;
        (per_sample as u64)
            .saturating_mul(capacity as u64)
            .saturating_mul(std::mem::size_of::<f64>() as u64)
    }

    /// Clears the log and makes room for a controller's internal signals. Allocates only if
    /// this controller has more internal signals than any before.
    pub fn reset(&mut self, internal_names: &'static [&'static str]) {
        self.rows = 0;
        self.time.clear();
        self.internal_names = internal_names;
        let need = internal_names.len() * self.dof * self.capacity;
        if self.internals.len() < need {
            self.internals.resize(need, 0.0);
        }
    }

    /// Samples it has room for.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Number of recorded samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rows
    }

    /// Whether nothing was recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Sample times [s].
    #[must_use]
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// The series of `channel` for `joint`, one value per sample.
    #[must_use]
    pub fn series(&self, channel: Channel, joint: usize) -> &[f64] {
        let start = (channel.index() * self.dof + joint) * self.capacity;
        &self.data[start..start + self.rows]
    }

    /// Names of the controller's internal signals.
    #[must_use]
    pub fn internal_names(&self) -> &'static [&'static str] {
        self.internal_names
    }

    /// The series of internal signal `k` (in [`Log::internal_names`] order) for `joint`.
    #[must_use]
    pub fn internal(&self, k: usize, joint: usize) -> &[f64] {
        let start = (k * self.dof + joint) * self.capacity;
        &self.internals[start..start + self.rows]
    }

    /// The series of the internal signal called `name` for `joint`, if the controller has it.
    #[must_use]
    pub fn internal_by_name(&self, name: &str, joint: usize) -> Option<&[f64]> {
        let k = self.internal_names.iter().position(|n| *n == name)?;
        Some(self.internal(k, joint))
    }
}

impl Log {
    /// Hands the recorded rows to `sink` as the run did: [`LogSink::begin`](super::LogSink)
    /// with the joint count and the internal signals, then every row in order.
    pub fn replay<S: super::LogSink + ?Sized>(&self, sink: &mut S) {
        let n = self.dof;
        sink.begin(n, self.internal_names);
        let mut values = vec![0.0; Channel::ALL.len() * n];
        let mut internals = vec![0.0; self.internal_names.len() * n];
        for (r, &t) in self.time.iter().enumerate() {
            for (c, &ch) in Channel::ALL.iter().enumerate() {
                for j in 0..n {
                    values[c * n + j] = self.series(ch, j)[r];
                }
            }
            for k in 0..self.internal_names.len() {
                for j in 0..n {
                    internals[k * n + j] = self.internal(k, j)[r];
                }
            }
            sink.record(&super::Row::from_flat(t, n, &values, &internals));
        }
    }
}

impl super::LogSink for Log {
    /// Clears the log for a run (see [`Log::reset`]).
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]) {
        debug_assert_eq!(
            dof, self.dof,
            "a log records the joint count it was made for"
        );
        self.reset(internal_names);
    }

    /// Appends the row; a full log records nothing more. One store per value, at a stride of
    /// the log's capacity (each series is contiguous over time), unrolled for up to seven
    /// joints.
    #[inline]
    fn record(&mut self, row: &super::Row<'_>) {
        let r = self.rows;
        if r >= self.capacity {
            return;
        }
        self.time.push(row.t);
        self.rows = r + 1;
        match self.dof {
            1 => self.store::<1>(r, row),
            2 => self.store::<2>(r, row),
            3 => self.store::<3>(r, row),
            4 => self.store::<4>(r, row),
            5 => self.store::<5>(r, row),
            6 => self.store::<6>(r, row),
            7 => self.store::<7>(r, row),
            _ => self.store_any(r, row),
        }
        let internals = row.internals();
        if !internals.is_empty() {
            let column = &mut self.internals[r..];
            let mut at = 0;
            for &v in internals {
                column[at] = v;
                at += self.capacity;
            }
        }
    }
}

impl Log {
    /// Row `r` of every channel series for `N` joints: series `c N + j` (channel `c`, joint
    /// `j`) starts at `(c N + j) * capacity`, so its row `r` is `data[r..][(c N + j) * capacity]`.
    #[inline]
    fn store<const N: usize>(&mut self, r: usize, row: &super::Row<'_>) {
        let cap = self.capacity;
        // Row `r` of series `s` (channel `c`, joint `j`: `s = c N + j`) is `data[s * cap + r]`.
        // One check for the whole row: the last series' value is in the buffer.
        assert!(r < cap && self.data.len() >= Channel::ALL.len() * N * cap);
        let at = self.data.as_mut_ptr().wrapping_add(r);
        for (c, values) in row.channels().iter().enumerate() {
            let values: &[f64; N] = (*values)
                .try_into()
                .expect("a row has one value per joint in every channel");
            for (j, &v) in values.iter().enumerate() {
                // SAFETY: `(c N + j) cap + r < 13 N cap <= data.len()` for `c < 13`, `j < N`
                // and `r < cap` (asserted above), so the write is inside `data`.
                unsafe { *at.add((c * N + j) * cap) = v };
            }
        }
    }

    /// [`Log::store`] for any joint count.
    fn store_any(&mut self, r: usize, row: &super::Row<'_>) {
        let (n, cap) = (self.dof, self.capacity);
        let column = &mut self.data[r..];
        let mut at = 0;
        for values in row.channels() {
            for &v in &values[..n] {
                column[at] = v;
                at += cap;
            }
        }
    }
}
