//! The data of a run's figures, gathered as the run goes in memory that does not depend on
//! its length: a [`Trace`] is a [`LogSink`] that keeps, of every series a figure draws, its
//! min-max envelope and its range, and of the commands the samples of the zoom.
//!
//! The figures thin every series to the min-max envelope of [`COLUMNS`] columns anyway
//! ([`crate::plot`]): for each column of `ceil(n / COLUMNS)` samples, the first sample with the
//! smallest value and the first with the largest, in time order (every sample when there are
//! at most `2 COLUMNS`). Knowing the run's length `n` beforehand, a trace builds exactly these
//! points as the samples come, with the range of each series and the samples of the 50 ms zoom
//! of [`crate::plot::command`]; a figure drawn from a trace is the figure drawn from the whole
//! log, to the byte. A run that ends early (diverged, tripped) has another length than the one
//! planned: its trace is built again, with the real length, from the run's streamed time
//! series ([`crate::timeseries::replay_csv`], which reads back every value to the bit).
//!
//! What a trace holds: `2 COLUMNS` points of each of the `4 n + m n` series drawn (`n` joints;
//! desired and actual angle in degrees, error and DAC output per joint; `m` internal signals
//! per joint), and the DAC outputs over 50 ms: about 0.5 MB for the paper's arm at 1 kHz,
//! whether the run lasts 10 s or 10^5 s.

use fuzzytrack::sim::{Channel, Log, LogSink, Row};

/// Columns of the envelope of a series drawn over the whole run.
pub const COLUMNS: usize = 1500;

/// The min-max envelope and the range of one series, built sample by sample.
#[derive(Debug, Clone)]
pub struct Envelope {
    /// Samples per column; 0 keeps every sample.
    per: usize,
    points: Vec<(f64, f64)>,
    /// Smallest and largest finite value (`+inf`, `-inf` when there is none).
    lo: f64,
    hi: f64,
    /// The current column: samples in it, and its first smallest and largest.
    count: usize,
    min: (usize, f64, f64),
    max: (usize, f64, f64),
}

impl Envelope {
    /// An envelope of a series of `n` samples.
    #[must_use]
    pub fn new(n: usize) -> Self {
        let per = if n <= 2 * COLUMNS {
            0
        } else {
            n.div_ceil(COLUMNS)
        };
        Self {
            per,
            points: Vec::with_capacity(if per == 0 { n } else { 2 * COLUMNS + 2 }),
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            count: 0,
            min: (0, 0.0, 0.0),
            max: (0, 0.0, 0.0),
        }
    }

    /// The next sample, `y` at time `t`.
    #[inline]
    pub fn push(&mut self, t: f64, y: f64) {
        if y.is_finite() {
            self.lo = self.lo.min(y);
            self.hi = self.hi.max(y);
        }
        if self.per == 0 {
            self.points.push((t, y));
            return;
        }
        let i = self.count;
        if i == 0 {
            self.min = (0, t, y);
            self.max = (0, t, y);
        } else {
            if y < self.min.2 {
                self.min = (i, t, y);
            }
            if y > self.max.2 {
                self.max = (i, t, y);
            }
        }
        self.count += 1;
        if self.count == self.per {
            let (a, b) = self.column();
            self.points.push(a);
            self.points.extend(b);
            self.count = 0;
        }
    }

    /// The points of the current column: its first smallest and first largest sample, in
    /// time order (one point when they are the same sample).
    fn column(&self) -> ((f64, f64), Option<(f64, f64)>) {
        let (a, b) = if self.min.0 <= self.max.0 {
            (self.min, self.max)
        } else {
            (self.max, self.min)
        };
        ((a.1, a.2), (b.0 != a.0).then_some((b.1, b.2)))
    }

    /// The envelope's points, in time order, the column still open included.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let open = (self.count > 0).then(|| self.column());
        let open = open
            .into_iter()
            .flat_map(|(a, b)| std::iter::once(a).chain(b));
        self.points.iter().copied().chain(open)
    }

    /// The smallest and largest finite value (`+inf`, `-inf` when there is none).
    #[must_use]
    pub fn range(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }
}

/// What the figures of one run draw (see the module doc).
#[derive(Debug, Clone)]
pub struct Trace {
    samples: usize,
    period: f64,
    window_start: f64,
    zoom: (f64, f64),
    dof: usize,
    internal_names: &'static [&'static str],
    rows: usize,
    last_t: f64,
    /// Per joint: desired angle [deg], actual angle [deg], error [rad], DAC output; then the
    /// internal signals, `k * dof + joint`.
    series: Vec<Envelope>,
    zoom_t: Vec<f64>,
    /// The DAC outputs of the zoom's samples, `dof` per sample.
    zoom_u: Vec<f64>,
    /// The time of the first sample after the zoom's.
    after_zoom: Option<f64>,
}

/// The series of a joint a figure draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drawn {
    /// `q_ref` [deg].
    QRefDeg,
    /// `q` [deg].
    QDeg,
    /// `e = q_ref - q` [rad].
    E,
    /// The DAC output (the command the drive receives).
    Dac,
}

const DRAWN: usize = 4;

impl Trace {
    /// The trace of a run of `samples` samples at `period` [s] (the time of sample `k` is `k
    /// period`, as the loop computes it), whose measures start at `window_start` [s].
    #[must_use]
    pub fn new(samples: usize, period: f64, window_start: f64) -> Self {
        let last = samples.saturating_sub(1) as u64 as f64 * period;
        Self::ending_at(
            samples,
            period,
            window_start,
            if samples == 0 { None } else { Some(last) },
        )
    }

    fn ending_at(samples: usize, period: f64, window_start: f64, last: Option<f64>) -> Self {
        let t_end = last.unwrap_or(1.0).max(1e-3);
        Self {
            samples,
            period,
            window_start,
            zoom: crate::plot::zoom_window(window_start, t_end),
            dof: 0,
            internal_names: &[],
            rows: 0,
            last_t: f64::NAN,
            series: Vec::new(),
            zoom_t: Vec::new(),
            zoom_u: Vec::new(),
            after_zoom: None,
        }
    }

    /// The trace of a whole recorded run.
    #[must_use]
    pub fn from_log(log: &Log, period: f64, window_start: f64) -> Self {
        let mut trace =
            Self::ending_at(log.len(), period, window_start, log.time().last().copied());
        log.replay(&mut trace);
        trace
    }

    /// Whether the run had the length this trace was planned for (else its envelopes have
    /// the wrong columns: see [`Trace::again`]).
    #[must_use]
    pub fn is_complete(&self) -> bool {
        let planned = self.samples.saturating_sub(1) as u64 as f64 * self.period;
        self.rows == self.samples && (self.rows == 0 || self.last_t == planned)
    }

    /// An empty trace planned for the run this one saw (its real length and end), to be
    /// filled again from the run's time series.
    #[must_use]
    pub fn again(&self) -> Self {
        Self::ending_at(
            self.rows,
            self.period,
            self.window_start,
            (self.rows > 0).then_some(self.last_t),
        )
    }

    /// Joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The controller's internal signals.
    #[must_use]
    pub fn internal_names(&self) -> &'static [&'static str] {
        self.internal_names
    }

    /// The end of the time axis [s]: the last sample's time (1 s for an empty run), at least
    /// 1 ms.
    #[must_use]
    pub fn t_end(&self) -> f64 {
        (if self.rows == 0 { 1.0 } else { self.last_t }).max(1e-3)
    }

    /// The series `what` of `joint`.
    #[must_use]
    pub fn series(&self, what: Drawn, joint: usize) -> &Envelope {
        &self.series[joint * DRAWN + what as usize]
    }

    /// Internal signal `name` of `joint`, if the controller has it.
    #[must_use]
    pub fn internal(&self, name: &str, joint: usize) -> Option<&Envelope> {
        let k = self.internal_names.iter().position(|n| *n == name)?;
        Some(&self.series[DRAWN * self.dof + k * self.dof + joint])
    }

    /// The zoom of the commands: its window [s], the times of its samples, their DAC outputs
    /// (`dof` per sample) and the time of the sample after them, if any.
    #[must_use]
    pub fn zoom(&self) -> ((f64, f64), &[f64], &[f64], Option<f64>) {
        (self.zoom, &self.zoom_t, &self.zoom_u, self.after_zoom)
    }
}

impl LogSink for Trace {
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]) {
        self.dof = dof;
        self.internal_names = internal_names;
        self.rows = 0;
        let count = (DRAWN + internal_names.len()) * dof;
        self.series = (0..count).map(|_| Envelope::new(self.samples)).collect();
        let zoom_samples = ((self.zoom.1 - self.zoom.0) / self.period).ceil();
        let zoom_samples = (zoom_samples.min(self.samples as f64) as usize).saturating_add(2);
        self.zoom_t = Vec::with_capacity(zoom_samples);
        self.zoom_u = Vec::with_capacity(zoom_samples * dof);
        self.after_zoom = None;
    }

    fn record(&mut self, row: &Row<'_>) {
        let t = row.t;
        self.rows += 1;
        self.last_t = t;
        let (q_ref, q, e, dac) = (
            row.channel(Channel::QRef),
            row.channel(Channel::Q),
            row.channel(Channel::E),
            row.channel(Channel::Dac),
        );
        for (j, s) in self.series[..DRAWN * self.dof]
            .chunks_exact_mut(DRAWN)
            .enumerate()
        {
            s[Drawn::QRefDeg as usize].push(t, q_ref[j].to_degrees());
            s[Drawn::QDeg as usize].push(t, q[j].to_degrees());
            s[Drawn::E as usize].push(t, e[j]);
            s[Drawn::Dac as usize].push(t, dac[j]);
        }
        for (s, &v) in self.series[DRAWN * self.dof..]
            .iter_mut()
            .zip(row.internals())
        {
            s.push(t, v);
        }
        let (z0, z1) = self.zoom;
        if t + 1e-12 < z0 {
        } else if t > z1 + 1e-12 {
            if !self.zoom_t.is_empty() && self.after_zoom.is_none() {
                self.after_zoom = Some(t);
            }
        } else {
            self.zoom_t.push(t);
            self.zoom_u.extend_from_slice(dac);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fixed-seed xorshift in [-1, 1), with ties, repeated values and the odd NaN.
    fn series(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut s = seed | 1;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let y = (0..n)
            .map(|_| match next() % 50 {
                0 => f64::NAN,
                1..=9 => 0.25,
                _ => ((next() >> 11) as f64 / (1u64 << 52) as f64) - 1.0,
            })
            .collect();
        (t, y)
    }

    #[test]
    fn the_envelope_built_sample_by_sample_is_the_one_built_from_the_whole_series() {
        for (n, seed) in [
            (0, 1),
            (1, 2),
            (2999, 3),
            (3000, 4),
            (3001, 5),
            (4500, 6),
            (10_001, 7),
            (123_457, 8),
        ] {
            let (t, y) = series(n, seed);
            let mut online = Envelope::new(n);
            for (&a, &b) in t.iter().zip(&y) {
                online.push(a, b);
            }
            let whole = crate::plot::envelope(&t, &y, COLUMNS);
            let bits = |p: &mut dyn Iterator<Item = (f64, f64)>| -> Vec<(u64, u64)> {
                p.map(|(a, b)| (a.to_bits(), b.to_bits())).collect()
            };
            assert_eq!(
                bits(&mut online.points()),
                bits(&mut whole.into_iter()),
                "n = {n}"
            );
            let finite: Vec<f64> = y.iter().copied().filter(|v| v.is_finite()).collect();
            let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(online.range(), (lo, hi), "n = {n}");
        }
    }
}
