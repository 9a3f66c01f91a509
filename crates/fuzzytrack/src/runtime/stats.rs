//! Timing statistics in cyclictest's terms: a histogram with 1 µs bins of the wake-up lateness
//! (the time from a period's deadline to the moment the thread runs), min / median / p99 /
//! p99.9 / max, overruns and missed periods with their cycle numbers, the compute time of each
//! cycle and the round trip to the plant. Everything is preallocated: recording allocates
//! nothing.

/// Largest value with a bin of its own [µs]; above it, values are counted as overflows (their
/// maximum is still kept exactly).
pub const HISTOGRAM_US: usize = 10_000;

/// Cycle numbers of overruns kept (the count goes on beyond).
pub const OVERRUN_CYCLES_KEPT: usize = 1000;

/// A histogram of durations with 1 µs bins.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    bins: Vec<u64>,
    overflow: u64,
    count: u64,
    sum_ns: i128,
    min_ns: i64,
    max_ns: i64,
}

impl Default for Histogram {
    fn default() -> Self {
        Self::new()
    }
}

impl Histogram {
    /// An empty histogram (bins 0 to [`HISTOGRAM_US`] µs).
    #[must_use]
    pub fn new() -> Self {
        Self {
            bins: vec![0; HISTOGRAM_US + 1],
            overflow: 0,
            count: 0,
            sum_ns: 0,
            min_ns: i64::MAX,
            max_ns: i64::MIN,
        }
    }

    /// Records one duration [ns] (negative ones count as 0). Does not allocate.
    #[inline]
    pub fn record(&mut self, ns: i64) {
        let ns = ns.max(0);
        let us = (ns / 1000) as usize;
        if us <= HISTOGRAM_US {
            self.bins[us] += 1;
        } else {
            self.overflow += 1;
        }
        self.count += 1;
        self.sum_ns += i128::from(ns);
        self.min_ns = self.min_ns.min(ns);
        self.max_ns = self.max_ns.max(ns);
    }

    /// Values recorded.
    #[must_use]
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Values above [`HISTOGRAM_US`].
    #[must_use]
    pub fn overflow(&self) -> u64 {
        self.overflow
    }

    /// Counts per 1 µs bin: `bins()[i]` holds the values in `[i, i + 1)` µs.
    #[must_use]
    pub fn bins(&self) -> &[u64] {
        &self.bins
    }

    /// Smallest value [µs].
    #[must_use]
    pub fn min_us(&self) -> Option<f64> {
        (self.count > 0).then(|| self.min_ns as f64 / 1e3)
    }

    /// Largest value [µs].
    #[must_use]
    pub fn max_us(&self) -> Option<f64> {
        (self.count > 0).then(|| self.max_ns as f64 / 1e3)
    }

    /// Mean [µs].
    #[must_use]
    pub fn mean_us(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum_ns as f64 / self.count as f64 / 1e3)
    }

    /// The `p`-quantile (0 < p <= 1) as the upper edge of its bin [µs]: the smallest `x` such
    /// that at least a fraction `p` of the values are below `x`. An overflow quantile is the
    /// maximum.
    #[must_use]
    pub fn quantile_us(&self, p: f64) -> Option<f64> {
        if self.count == 0 {
            return None;
        }
        let need = (p * self.count as f64).ceil().max(1.0) as u64;
        let mut seen = 0;
        for (i, &c) in self.bins.iter().enumerate() {
            seen += c;
            if seen >= need {
                return Some(((i + 1) as f64).min(self.max_ns as f64 / 1e3).max(i as f64));
            }
        }
        self.max_us()
    }
}

/// The timing of a real-time run.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingStats {
    /// Control period [ns].
    pub period_ns: i64,
    /// Cycles run (one per period the controller ran).
    pub cycles: u64,
    /// Wake-up lateness after each deadline (clock-paced runs).
    pub lateness: Histogram,
    /// Compute time of each cycle, from wake-up (or the sample's arrival) to the command
    /// written.
    pub compute: Histogram,
    /// Deviation of the interval between two samples from the period (plant-paced runs).
    pub arrival_jitter: Histogram,
    /// Round trip to the plant as the hardware measured it.
    pub round_trip: Histogram,
    /// Cycles whose work ran past the next deadline.
    pub overruns: u64,
    /// Periods skipped after overruns.
    pub missed_periods: u64,
    /// Cycle numbers of the first [`OVERRUN_CYCLES_KEPT`] overruns.
    pub overrun_cycles: Vec<u64>,
}

impl TimingStats {
    /// Empty statistics for a period of `period_ns`.
    #[must_use]
    pub fn new(period_ns: i64) -> Self {
        Self {
            period_ns,
            cycles: 0,
            lateness: Histogram::new(),
            compute: Histogram::new(),
            arrival_jitter: Histogram::new(),
            round_trip: Histogram::new(),
            overruns: 0,
            missed_periods: 0,
            overrun_cycles: Vec::with_capacity(OVERRUN_CYCLES_KEPT),
        }
    }

    /// An overrun at `cycle` that skipped `missed` periods. Does not allocate.
    pub fn overrun(&mut self, cycle: u64, missed: u64) {
        self.overruns += 1;
        self.missed_periods += missed;
        if self.overrun_cycles.len() < self.overrun_cycles.capacity() {
            self.overrun_cycles.push(cycle);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_known_set() {
        let mut h = Histogram::new();
        // 1000 values: 0.5 µs, 1.5 µs, ..., 999.5 µs.
        for i in 0..1000 {
            h.record(i * 1000 + 500);
        }
        assert_eq!(h.count(), 1000);
        assert_eq!(h.min_us(), Some(0.5));
        assert_eq!(h.max_us(), Some(999.5));
        assert_eq!(h.mean_us(), Some(500.0));
        // The median lies in bin 499: [499, 500) µs.
        assert_eq!(h.quantile_us(0.5), Some(500.0));
        assert_eq!(h.quantile_us(0.99), Some(990.0));
        assert_eq!(h.quantile_us(0.999), Some(999.0));
        assert_eq!(h.quantile_us(1.0), Some(999.5));
        h.record(50_000_000);
        assert_eq!(h.overflow(), 1);
        assert_eq!(h.quantile_us(1.0), Some(50_000.0));
    }
}
