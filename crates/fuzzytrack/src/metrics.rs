//! Performance measures of a run, per joint.
//!
//! Over the samples `t_j` of the window `[t_start, t_end]` (`N` samples, period `T`), with the
//! tracking error `e_j = q_ref(t_j) - q(t_j)` [rad]:
//!
//! ```text
//! RMS   = sqrt( (1/N) sum e_j² )                 paper eq. (29)
//! e_max = max |e_j|                               paper eq. (30)
//! IAE   = sum |e_j| T           [rad s]
//! ISE   = sum e_j² T            [rad² s]
//! ITAE  = sum t_j |e_j| T       [rad s²]  (t_j from the start of the run)
//! ```
//!
//! The paper counts RMS and `e_max` from `t = 2 s` on "to avoid the transient period"; that
//! is the default window. The error is computed twice: from the true angle (what the arm
//! really did) and from the measured angle (what the rig's software could see, and so what the
//! paper could report).
//!
//! Command measures over the same window, with `u_j` the applied (held DAC) output:
//! `RMS(u)`, `max |u|`, the fraction of samples whose requested command reaches the DAC
//! limit, and the total variation `TV = sum |u_j - u_(j-1)|` [V] (chattering).
//!
//! Settling time of the initial error, from the start of the run to the end of the window
//! (`t_end`: `window_end`, or the last sample): with the band `b = max(fraction |e(0)|, floor)`,
//!
//! ```text
//! t_s = the first sample time after which |e| <= b on every sample up to t_end,
//! settled  <=>  t_end - t_s >= hold                       (hold > 0, default 1 s)
//! ```
//!
//! A run that enters the band for good less than `hold` before `t_end` is *not settled*
//! (`None`); in particular one that is inside only on its last sample. The hold makes
//! "settled" a statement about staying, not about where the record happens to stop: 1 s is
//! a tenth of the paper's run and a hundred mechanical time constants of its joints (10 ms).

use crate::sim::{Channel, Log, LogSink, Row};

/// Settings of the measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsConfig {
    /// Start of the window [s]. The paper's: 2 s.
    pub window_start: f64,
    /// End of the window [s]; `None` for the end of the run.
    pub window_end: Option<f64>,
    /// Settling band as a fraction of the initial error `|e(0)|`.
    pub settling_fraction: f64,
    /// Smallest settling band [rad].
    pub settling_floor: f64,
    /// Time the error must stay inside the band, up to the end of the window, for the run to
    /// count as settled [s]. Positive; default 1 s.
    pub settling_hold: f64,
}

impl Default for MetricsConfig {
    /// The paper's window (from 2 s), settling to 5 % of the initial error but at least 0.1°,
    /// held for at least 1 s.
    fn default() -> Self {
        Self {
            window_start: 2.0,
            window_end: None,
            settling_fraction: 0.05,
            settling_floor: 0.1f64.to_radians(),
            settling_hold: 1.0,
        }
    }
}

impl MetricsConfig {
    /// Validates the settings.
    ///
    /// # Errors
    /// A [`crate::ParamError`] naming the setting: the first of [`MetricsConfig::problems`].
    pub fn validate(&self) -> Result<(), crate::ParamError> {
        crate::error::first(self.problems())
    }

    /// Every rule the settings break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<crate::ParamError> {
        use crate::error::check;
        let mut out = crate::error::Broken::default();
        let start = out.check(check::non_negative("window_start", self.window_start));
        if let Some(end) = self.window_end
            && let Some(end) = out.check(check::finite("window_end", end))
            && let Some(start) = start
            && end <= start
        {
            out.push(crate::ParamError::new(
                "window_end",
                end,
                format!("must be after window_start ({start})"),
            ));
        }
        out.check(check::in_range(
            "settling_fraction",
            self.settling_fraction,
            0.0,
            1.0,
        ));
        out.check(check::non_negative("settling_floor", self.settling_floor));
        out.check(check::positive("settling_hold", self.settling_hold));
        out.into_vec()
    }
}

/// Measures of one error signal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorMetrics {
    /// Root-mean-square error, eq. (29) [rad].
    pub rms: f64,
    /// Maximum absolute error, eq. (30) [rad].
    pub max_abs: f64,
    /// Integral of the absolute error [rad s].
    pub iae: f64,
    /// Integral of the squared error [rad² s].
    pub ise: f64,
    /// Integral of time times absolute error [rad s²].
    pub itae: f64,
    /// Settling time of the initial error [s]; `None` if it does not settle (see the module
    /// doc: inside the band up to the end of the window, for at least the hold time).
    pub settling_time: Option<f64>,
}

/// Measures of one joint's command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CommandMetrics {
    /// RMS of the applied command [drive unit].
    pub rms: f64,
    /// Peak absolute applied command [drive unit].
    pub peak: f64,
    /// Peak absolute requested command, before the DAC's limit [drive unit].
    pub peak_requested: f64,
    /// Fraction of samples whose requested command is at or beyond the DAC limit [-].
    pub saturated_fraction: f64,
    /// Total variation of the applied command [drive unit].
    pub total_variation: f64,
}

/// All measures of one joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointMetrics {
    /// From the true error `q_ref - q`.
    pub error: ErrorMetrics,
    /// From the measured error `q_ref - q_meas`.
    pub measured_error: ErrorMetrics,
    /// The command.
    pub command: CommandMetrics,
}

/// Index range of the samples inside `[start, end]`.
fn window(time: &[f64], start: f64, end: Option<f64>) -> std::ops::Range<usize> {
    // A sample is in the window if t >= start (with a tolerance for accumulated rounding of
    // k * T).
    let eps = 1e-9;
    let lo = time.partition_point(|&t| t < start - eps);
    let hi = match end {
        Some(e) => time.partition_point(|&t| t <= e + eps),
        None => time.len(),
    };
    lo..hi.max(lo)
}

/// Error measures of `e` sampled at `time` with period `dt` over the configured window.
#[must_use]
pub fn error_metrics(time: &[f64], e: &[f64], dt: f64, config: &MetricsConfig) -> ErrorMetrics {
    let w = window(time, config.window_start, config.window_end);
    let mut m = ErrorMetrics::default();
    let count = w.len();
    for j in w {
        let a = e[j].abs();
        m.max_abs = m.max_abs.max(a);
        m.iae += a * dt;
        m.ise += a * a * dt;
        m.itae += time[j] * a * dt;
    }
    m.rms = if count > 0 {
        (m.ise / dt / count as f64).sqrt()
    } else {
        f64::NAN
    };
    if count == 0 {
        m.max_abs = f64::NAN;
    }
    let band = (config.settling_fraction * e.first().map_or(0.0, |e0| e0.abs()))
        .max(config.settling_floor);
    let end = window(time, 0.0, config.window_end).end;
    m.settling_time = settling_time(&time[..end], &e[..end], band, config.settling_hold);
    m
}

/// Settling time of `e` sampled at `time` into `|e| <= band`, held for at least `hold` [s]
/// up to the last sample: the first sample time `t_s` after which every sample is inside the
/// band, if `t_last - t_s >= hold`; `None` otherwise (also when the last sample is outside,
/// or there are no samples).
#[must_use]
pub fn settling_time(time: &[f64], e: &[f64], band: f64, hold: f64) -> Option<f64> {
    let n = time.len().min(e.len());
    let (time, e) = (&time[..n], &e[..n]);
    let first_in = e.iter().rposition(|x| x.abs() > band).map_or(0, |j| j + 1);
    let t_s = *time.get(first_in)?;
    let t_last = *time.last()?;
    // The same tolerance as the window's for rounding of accumulated sample times.
    (t_last - t_s >= hold - 1e-9).then_some(t_s)
}

/// Command measures over the configured window: `requested` is the controller output,
/// `applied` the held DAC output, `limit` the DAC limit (if any).
#[must_use]
pub fn command_metrics(
    time: &[f64],
    requested: &[f64],
    applied: &[f64],
    limit: Option<f64>,
    config: &MetricsConfig,
) -> CommandMetrics {
    let w = window(time, config.window_start, config.window_end);
    let mut m = CommandMetrics::default();
    let count = w.len();
    let mut saturated = 0usize;
    let mut sum_sq = 0.0;
    let mut prev: Option<f64> = None;
    for j in w {
        let u = applied[j];
        sum_sq += u * u;
        m.peak = m.peak.max(u.abs());
        m.peak_requested = m.peak_requested.max(requested[j].abs());
        if limit.is_some_and(|l| requested[j].abs() >= l) {
            saturated += 1;
        }
        if let Some(p) = prev {
            m.total_variation += (u - p).abs();
        }
        prev = Some(u);
    }
    if count > 0 {
        m.rms = (sum_sq / count as f64).sqrt();
        m.saturated_fraction = saturated as f64 / count as f64;
    }
    m
}

/// Every joint's measures from a run's log. `limits[i]` is joint `i`'s DAC limit.
#[must_use]
pub fn from_log(
    log: &Log,
    dt: f64,
    limits: &[Option<f64>],
    config: &MetricsConfig,
) -> Vec<JointMetrics> {
    let time = log.time();
    (0..log.dof())
        .map(|i| {
            let measured: Vec<f64> = log
                .series(Channel::QRef, i)
                .iter()
                .zip(log.series(Channel::QMeas, i))
                .map(|(r, m)| r - m)
                .collect();
            JointMetrics {
                error: error_metrics(time, log.series(Channel::E, i), dt, config),
                measured_error: error_metrics(time, &measured, dt, config),
                command: command_metrics(
                    time,
                    log.series(Channel::Command, i),
                    log.series(Channel::Dac, i),
                    limits[i],
                    config,
                ),
            }
        })
        .collect()
}

/// The measures of [`from_log`], computed as the run goes: a [`LogSink`] that keeps no
/// samples, so that a run's memory does not depend on its length. The same operations in the
/// same order as [`error_metrics`] and [`command_metrics`], hence the same bits
/// (`tests/metrics_online.rs`).
#[derive(Debug, Clone)]
pub struct OnlineMetrics {
    dt: f64,
    config: MetricsConfig,
    limits: Vec<Option<f64>>,
    rows: usize,
    joints: Vec<OnlineJoint>,
}

/// Running sums of one joint.
#[derive(Debug, Clone, Default)]
struct OnlineJoint {
    error: OnlineError,
    measured: OnlineError,
    command: CommandMetrics,
    command_count: usize,
    saturated: usize,
    sum_sq: f64,
    prev: Option<f64>,
}

/// Running sums of one error signal.
#[derive(Debug, Clone, Default)]
struct OnlineError {
    sums: ErrorMetrics,
    count: usize,
    /// The settling band, from the first sample.
    band: f64,
    /// Up to the end of the window: the first sample time after the last sample outside the
    /// band, and the last sample time.
    inside_since: Option<f64>,
    last: Option<f64>,
}

impl OnlineError {
    /// Adds the sample `e` at `t`; `in_window` for the sums, `to_end` (not after the window's
    /// end) for the settling time.
    #[allow(clippy::too_many_arguments)] // one sample and where it falls
    fn add(
        &mut self,
        first: bool,
        t: f64,
        e: f64,
        in_window: bool,
        to_end: bool,
        dt: f64,
        c: &MetricsConfig,
    ) {
        if first {
            self.band = (c.settling_fraction * e.abs()).max(c.settling_floor);
        }
        if to_end {
            if e.abs() > self.band {
                self.inside_since = None;
            } else if self.inside_since.is_none() {
                self.inside_since = Some(t);
            }
            self.last = Some(t);
        }
        if in_window {
            let m = &mut self.sums;
            let a = e.abs();
            m.max_abs = m.max_abs.max(a);
            m.iae += a * dt;
            m.ise += a * a * dt;
            m.itae += t * a * dt;
            self.count += 1;
        }
    }

    fn finish(&self, dt: f64, hold: f64) -> ErrorMetrics {
        let mut m = self.sums;
        m.rms = if self.count > 0 {
            (m.ise / dt / self.count as f64).sqrt()
        } else {
            f64::NAN
        };
        if self.count == 0 {
            m.max_abs = f64::NAN;
        }
        // As `settling_time`.
        m.settling_time = match (self.inside_since, self.last) {
            (Some(t_s), Some(t_last)) => (t_last - t_s >= hold - 1e-9).then_some(t_s),
            _ => None,
        };
        m
    }
}

impl OnlineMetrics {
    /// Measures of a run with control period `dt` [s], `limits[i]` joint `i`'s DAC limit.
    #[must_use]
    pub fn new(dt: f64, limits: &[Option<f64>], config: &MetricsConfig) -> Self {
        Self {
            dt,
            config: *config,
            limits: limits.to_vec(),
            rows: 0,
            joints: vec![OnlineJoint::default(); limits.len()],
        }
    }

    /// Rows seen in this run.
    #[must_use]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Every joint's measures so far: what [`from_log`] gives on the log of the same rows.
    #[must_use]
    pub fn finish(&self) -> Vec<JointMetrics> {
        self.joints
            .iter()
            .map(|j| {
                let mut command = j.command;
                if j.command_count > 0 {
                    command.rms = (j.sum_sq / j.command_count as f64).sqrt();
                    command.saturated_fraction = j.saturated as f64 / j.command_count as f64;
                }
                JointMetrics {
                    error: j.error.finish(self.dt, self.config.settling_hold),
                    measured_error: j.measured.finish(self.dt, self.config.settling_hold),
                    command,
                }
            })
            .collect()
    }
}

impl LogSink for OnlineMetrics {
    /// Starts the sums again.
    fn begin(&mut self, dof: usize, _internal_names: &'static [&'static str]) {
        debug_assert_eq!(dof, self.limits.len(), "one DAC limit per joint");
        self.rows = 0;
        self.joints.fill(OnlineJoint::default());
    }

    /// The true errors, not the controller's internal signals.
    fn reads(&self) -> crate::sim::Reads {
        crate::sim::Reads {
            errors: true,
            internals: false,
        }
    }

    fn record(&mut self, row: &Row<'_>) {
        // The window of `window`: the log's times are increasing.
        let eps = 1e-9;
        let c = &self.config;
        let t = row.t;
        let to_end = c.window_end.is_none_or(|end| t <= end + eps);
        let in_window = t >= c.window_start - eps && to_end;
        let first = self.rows == 0;
        self.rows += 1;
        let (q_ref, q_meas, e) = (
            row.channel(Channel::QRef),
            row.channel(Channel::QMeas),
            row.channel(Channel::E),
        );
        let (requested, applied) = (row.channel(Channel::Command), row.channel(Channel::Dac));
        for (i, j) in self.joints.iter_mut().enumerate() {
            j.error.add(first, t, e[i], in_window, to_end, self.dt, c);
            let measured = q_ref[i] - q_meas[i];
            j.measured
                .add(first, t, measured, in_window, to_end, self.dt, c);
            if in_window {
                let m = &mut j.command;
                let u = applied[i];
                j.sum_sq += u * u;
                m.peak = m.peak.max(u.abs());
                m.peak_requested = m.peak_requested.max(requested[i].abs());
                if self.limits[i].is_some_and(|l| requested[i].abs() >= l) {
                    j.saturated += 1;
                }
                if let Some(p) = j.prev {
                    m.total_variation += (u - p).abs();
                }
                j.prev = Some(u);
                j.command_count += 1;
            }
        }
    }
}
