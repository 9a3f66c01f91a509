//! The safety supervisor: limits on what the controller sees and sends, checked every period,
//! in simulation and in real time alike.
//!
//! It sits on the controller's side of the loop and sees what the controller sees (the
//! measured position, the estimated velocity, the reference) plus the command. Each period,
//! in this order:
//!
//! ```text
//! watchdog   a period without a fresh sample:   stale periods in a row > watchdog_periods
//! sensor     out of range:                      q_meas outside [sensor_min, sensor_max]
//!            impossible jump:                   |q_meas,k - q_meas,k-1| > sensor_jump_max
//!            stuck:                             q_meas unchanged for stuck_periods samples
//!                                               while |u| >= stuck_command on every one
//! position   q_meas outside [position_min, position_max]
//! velocity   |qd_est| > velocity_max
//! tracking   |q_ref - q_meas| > tracking_error_max
//!   -- the controller computes u --
//! slew       |u_k - u_(k-1)| / T > command_slew_max        (u_(-1) = 0: the drive starts at 0)
//! limit      |u_k| > command_max
//! ```
//!
//! A slew or limit violation is clamped (the default, counted) or trips; every other check
//! trips. A trip sends the safe command (zero, or hold: the last command sent), latches the
//! cause with its time and joint, and ends the run cleanly: the run's outcome is
//! [`Outcome::Tripped`](crate::sim::Outcome::Tripped).
//!
//! Every check is off unless configured ([`SafetyConfig::default`] checks nothing), so a
//! scenario without a `[safety]` section runs exactly as before. Checks cost a few comparisons
//! per joint and allocate nothing.

use crate::error::{ParamError, check};

/// What the hardware is left at when the supervisor trips or a run ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SafeCommand {
    /// Zero command: no drive (the default).
    #[default]
    Zero,
    /// Hold the last command sent before the trip: for an arm that zero drive would let fall
    /// under gravity, until its brakes engage.
    Hold,
}

/// What a command outside its limit or slew rate does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CommandViolation {
    /// Clamp it to the limit and count it (the default).
    #[default]
    Clamp,
    /// Trip.
    Trip,
}

/// The supervisor's settings. Per-joint limits are `None` when not checked.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SafetyConfig {
    /// What the hardware is left at after a trip and at the end of a run.
    pub safe_command: SafeCommand,
    /// Lowest allowed measured position per joint [rad].
    pub position_min: Option<Vec<f64>>,
    /// Highest allowed measured position per joint [rad].
    pub position_max: Option<Vec<f64>>,
    /// Largest allowed `|qd_est|` per joint [rad/s].
    pub velocity_max: Option<Vec<f64>>,
    /// Largest allowed `|q_ref - q_meas|` per joint [rad].
    pub tracking_error_max: Option<Vec<f64>>,
    /// Largest allowed `|u|` per joint [drive unit].
    pub command_max: Option<Vec<f64>>,
    /// Largest allowed `|du/dt|` per joint [drive unit/s].
    pub command_slew_max: Option<Vec<f64>>,
    /// What a command limit or slew violation does.
    pub command_violation: CommandViolation,
    /// Lowest plausible sensor reading per joint [rad] (below it: open wire, short).
    pub sensor_min: Option<Vec<f64>>,
    /// Highest plausible sensor reading per joint [rad].
    pub sensor_max: Option<Vec<f64>>,
    /// Largest plausible change of the reading in one period per joint [rad] (a jump no
    /// motor can make).
    pub sensor_jump_max: Option<Vec<f64>>,
    /// Stuck-sensor check: the reading unchanged for this many samples in a row ...
    pub stuck_periods: Option<u32>,
    /// ... while the command was at least this large on each of them [drive unit], per joint.
    pub stuck_command: Option<Vec<f64>>,
    /// Communication watchdog: periods in a row without a fresh sample before it trips.
    pub watchdog_periods: Option<u32>,
}

impl SafetyConfig {
    /// Whether any check is configured.
    #[must_use]
    pub fn is_active(&self) -> bool {
        *self
            != Self {
                safe_command: self.safe_command,
                command_violation: self.command_violation,
                ..Self::default()
            }
    }

    /// Validates the settings for `dof` joints.
    ///
    /// # Errors
    /// A [`ParamError`] naming the key (`position_max`, ...).
    pub fn validate(&self, dof: usize) -> Result<(), ParamError> {
        let lists: [(&str, &Option<Vec<f64>>, bool); 10] = [
            ("position_min", &self.position_min, false),
            ("position_max", &self.position_max, false),
            ("velocity_max", &self.velocity_max, true),
            ("tracking_error_max", &self.tracking_error_max, true),
            ("command_max", &self.command_max, true),
            ("command_slew_max", &self.command_slew_max, true),
            ("sensor.min", &self.sensor_min, false),
            ("sensor.max", &self.sensor_max, false),
            ("sensor.jump_max", &self.sensor_jump_max, true),
            ("sensor.stuck_command", &self.stuck_command, false),
        ];
        for (key, v, positive) in lists {
            let Some(v) = v else { continue };
            check::len(key, v.len(), dof)?;
            for (i, &x) in v.iter().enumerate() {
                let k = format!("{key}[{i}]");
                if positive {
                    check::positive(&k, x)?;
                } else {
                    check::finite(&k, x)?;
                }
            }
        }
        let pairs = [
            (
                "position_min",
                "position_max",
                &self.position_min,
                &self.position_max,
            ),
            (
                "sensor.min",
                "sensor.max",
                &self.sensor_min,
                &self.sensor_max,
            ),
        ];
        for (lo_key, hi_key, lo, hi) in pairs {
            if let (Some(lo), Some(hi)) = (lo, hi) {
                for i in 0..dof {
                    if lo[i] >= hi[i] {
                        return Err(ParamError::new(
                            format!("{hi_key}[{i}]"),
                            hi[i],
                            format!("must be above {lo_key}[{i}] = {}", lo[i]),
                        ));
                    }
                }
            }
        }
        if let Some(c) = &self.stuck_command {
            for (i, &x) in c.iter().enumerate() {
                check::non_negative(&format!("sensor.stuck_command[{i}]"), x)?;
            }
        }
        match (self.stuck_periods, &self.stuck_command) {
            (Some(0), _) => {
                return Err(ParamError::new(
                    "sensor.stuck_periods",
                    0,
                    "must be at least 1",
                ));
            }
            (Some(_), None) => {
                return Err(ParamError::new(
                    "sensor.stuck_periods",
                    self.stuck_periods.unwrap_or(0),
                    "needs sensor.stuck_command (the command above which a motor must move)",
                ));
            }
            (None, Some(_)) => {
                return Err(ParamError::new(
                    "sensor.stuck_command",
                    "set",
                    "needs sensor.stuck_periods",
                ));
            }
            _ => {}
        }
        if self.watchdog_periods == Some(0) {
            return Err(ParamError::new("watchdog_periods", 0, "must be at least 1"));
        }
        Ok(())
    }
}

/// Why the supervisor tripped. Values in SI units and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum TripCause {
    /// No fresh sample for too many periods.
    Watchdog {
        /// Stale periods in a row.
        periods: u32,
    },
    /// The sensor read outside its plausible range [rad].
    SensorRange {
        /// The reading.
        q: f64,
        /// Lowest plausible.
        min: f64,
        /// Highest plausible.
        max: f64,
    },
    /// The reading changed by more than any motor can move in one period [rad].
    SensorJump {
        /// The change.
        jump: f64,
        /// The limit.
        limit: f64,
    },
    /// The reading did not change while the motor was driven.
    SensorStuck {
        /// Samples without change.
        periods: u32,
    },
    /// The measured position left its limits [rad].
    PositionLimit {
        /// The measured position.
        q: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// The estimated velocity exceeded its limit [rad/s].
    VelocityLimit {
        /// The estimated velocity.
        qd: f64,
        /// The limit.
        limit: f64,
    },
    /// The tracking error `q_ref - q_meas` exceeded its limit [rad].
    TrackingError {
        /// The error.
        e: f64,
        /// The limit.
        limit: f64,
    },
    /// The command exceeded its limit [drive unit].
    CommandLimit {
        /// The command.
        u: f64,
        /// The limit.
        limit: f64,
    },
    /// The command changed faster than its slew limit [drive unit/s].
    CommandSlew {
        /// The rate.
        rate: f64,
        /// The limit.
        limit: f64,
    },
}

impl std::fmt::Display for TripCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let deg = f64::to_degrees;
        match *self {
            Self::Watchdog { periods } => {
                write!(f, "communication watchdog: no sample for {periods} periods")
            }
            Self::SensorRange { q, min, max } => {
                write!(f, "sensor out of range: ")?;
                beyond(f, q, min, max)
            }
            Self::SensorJump { jump, limit } => write!(
                f,
                "sensor jump of {:.3}° in one period exceeds {:.3}°",
                deg(jump),
                deg(limit)
            ),
            Self::SensorStuck { periods } => write!(
                f,
                "sensor stuck: no change in {periods} samples while the motor was driven"
            ),
            Self::PositionLimit { q, min, max } => {
                write!(f, "position limit: ")?;
                beyond(f, q, min, max)
            }
            Self::VelocityLimit { qd, limit } => write!(
                f,
                "velocity limit: |qd| = {:.3}°/s exceeds {:.3}°/s",
                deg(qd.abs()),
                deg(limit)
            ),
            Self::TrackingError { e, limit } => write!(
                f,
                "tracking error: |e| = {:.3}° exceeds {:.3}°",
                deg(e.abs()),
                deg(limit)
            ),
            Self::CommandLimit { u, limit } => {
                write!(f, "command limit: |u| = {:.4} exceeds {limit}", u.abs())
            }
            Self::CommandSlew { rate, limit } => write!(
                f,
                "command slew: |du/dt| = {:.4e}/s exceeds {limit:e}/s",
                rate.abs()
            ),
        }
    }
}

/// `|x| <= limit`, false for NaN (a reading that is not a number is never within a limit).
#[inline]
fn within(x: f64, limit: f64) -> bool {
    x.abs() <= limit
}

/// `q` [rad] against `[min, max]`, in degrees: "21.300° above the maximum 20.000°".
fn beyond(f: &mut std::fmt::Formatter<'_>, q: f64, min: f64, max: f64) -> std::fmt::Result {
    let q_deg = q.to_degrees();
    if q < min {
        write!(f, "{q_deg:.3}° below the minimum {:.3}°", min.to_degrees())
    } else if q > max {
        write!(f, "{q_deg:.3}° above the maximum {:.3}°", max.to_degrees())
    } else {
        // Not a number: neither below nor above.
        write!(
            f,
            "{q_deg}° outside [{:.3}°, {:.3}°]",
            min.to_degrees(),
            max.to_degrees()
        )
    }
}

/// A latched trip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trip {
    /// Time of the sample at which it tripped [s].
    pub time: f64,
    /// Joint (0-based; 0 for the watchdog).
    pub joint: usize,
    /// Why.
    pub cause: TripCause,
}

/// The supervisor's run-time state. Made once per loop; [`Supervisor::reset`] before a run.
#[derive(Debug, Clone)]
pub struct Supervisor {
    config: SafetyConfig,
    /// Whether any sensor, position or velocity check is configured.
    checks_sample: bool,
    /// Whether a slew or limit check is configured.
    checks_command: bool,
    /// Whether the last command is needed (slew, stuck, hold).
    tracks_command: bool,
    dt: f64,
    stale: u32,
    has_previous: bool,
    previous_q: Vec<f64>,
    last_command: Vec<f64>,
    unchanged: Vec<u32>,
    clamped: u64,
}

impl Supervisor {
    /// A supervisor for `dof` joints at control period `dt` [s].
    ///
    /// # Errors
    /// A [`ParamError`] when the settings are invalid (see [`SafetyConfig::validate`]).
    pub fn new(config: SafetyConfig, dof: usize, dt: f64) -> Result<Self, ParamError> {
        config.validate(dof)?;
        let c = &config;
        let checks_sample = c.sensor_min.is_some()
            || c.sensor_max.is_some()
            || c.sensor_jump_max.is_some()
            || c.stuck_periods.is_some()
            || c.position_min.is_some()
            || c.position_max.is_some()
            || c.velocity_max.is_some();
        let checks_command = c.command_slew_max.is_some() || c.command_max.is_some();
        let tracks_command = c.command_slew_max.is_some()
            || c.stuck_periods.is_some()
            || c.safe_command == SafeCommand::Hold;
        Ok(Self {
            checks_sample,
            checks_command,
            tracks_command,
            config,
            dt,
            stale: 0,
            has_previous: false,
            previous_q: vec![0.0; dof],
            last_command: vec![0.0; dof],
            unchanged: vec![0; dof],
            clamped: 0,
        })
    }

    /// The settings.
    #[must_use]
    pub fn config(&self) -> &SafetyConfig {
        &self.config
    }

    /// Forgets the history before a new run.
    pub fn reset(&mut self) {
        self.stale = 0;
        self.has_previous = false;
        self.last_command.fill(0.0);
        self.unchanged.fill(0);
        self.clamped = 0;
    }

    /// Commands clamped to their limit or slew rate so far (one per joint and period).
    #[must_use]
    pub fn clamped(&self) -> u64 {
        self.clamped
    }

    /// The safe command into `out`: zero, or the last command sent.
    pub fn safe_command(&self, out: &mut [f64]) {
        match self.config.safe_command {
            SafeCommand::Zero => out.fill(0.0),
            SafeCommand::Hold => out.copy_from_slice(&self.last_command),
        }
    }

    /// A period without a fresh sample at time `t` [s].
    ///
    /// # Errors
    /// The trip, when the watchdog runs out.
    pub fn stale(&mut self, t: f64) -> Result<(), Trip> {
        self.stale = self.stale.saturating_add(1);
        match self.config.watchdog_periods {
            Some(limit) if self.stale > limit => Err(Trip {
                time: t,
                joint: 0,
                cause: TripCause::Watchdog {
                    periods: self.stale,
                },
            }),
            _ => Ok(()),
        }
    }

    /// Checks a fresh sample at time `t` [s]: sensor plausibility, position and velocity.
    ///
    /// # Errors
    /// The first trip, in the order of the module doc.
    pub fn check_sample(&mut self, t: f64, q_meas: &[f64], qd_est: &[f64]) -> Result<(), Trip> {
        self.stale = 0;
        if !self.checks_sample {
            return Ok(());
        }
        let c = &self.config;
        let trip = |joint, cause| {
            Err(Trip {
                time: t,
                joint,
                cause,
            })
        };
        for (i, &q) in q_meas.iter().enumerate() {
            let (min, max) = (
                c.sensor_min.as_ref().map_or(f64::NEG_INFINITY, |v| v[i]),
                c.sensor_max.as_ref().map_or(f64::INFINITY, |v| v[i]),
            );
            let ranged = c.sensor_min.is_some() || c.sensor_max.is_some();
            if ranged && !(q >= min && q <= max) {
                return trip(i, TripCause::SensorRange { q, min, max });
            }
            if self.has_previous {
                let jump = q - self.previous_q[i];
                if let Some(limit) = c.sensor_jump_max.as_ref().map(|v| v[i])
                    && !within(jump, limit)
                {
                    return trip(i, TripCause::SensorJump { jump, limit });
                }
                if let (Some(periods), Some(u_min)) = (c.stuck_periods, &c.stuck_command) {
                    let driven = self.last_command[i].abs() >= u_min[i];
                    self.unchanged[i] = if jump == 0.0 && driven {
                        self.unchanged[i] + 1
                    } else {
                        0
                    };
                    if self.unchanged[i] >= periods {
                        return trip(
                            i,
                            TripCause::SensorStuck {
                                periods: self.unchanged[i],
                            },
                        );
                    }
                }
            }
        }
        self.previous_q.copy_from_slice(q_meas);
        self.has_previous = true;
        for (i, (&q, &qd)) in q_meas.iter().zip(qd_est).enumerate() {
            let (min, max) = (
                c.position_min.as_ref().map_or(f64::NEG_INFINITY, |v| v[i]),
                c.position_max.as_ref().map_or(f64::INFINITY, |v| v[i]),
            );
            if q < min || q > max {
                return trip(i, TripCause::PositionLimit { q, min, max });
            }
            if let Some(limit) = c.velocity_max.as_ref().map(|v| v[i])
                && !within(qd, limit)
            {
                return trip(i, TripCause::VelocityLimit { qd, limit });
            }
        }
        Ok(())
    }

    /// Checks the tracking error at time `t` [s].
    ///
    /// # Errors
    /// The trip.
    pub fn check_tracking(&self, t: f64, q_ref: &[f64], q_meas: &[f64]) -> Result<(), Trip> {
        let Some(limits) = &self.config.tracking_error_max else {
            return Ok(());
        };
        for (i, ((&r, &q), &limit)) in q_ref.iter().zip(q_meas).zip(limits).enumerate() {
            let e = r - q;
            if !within(e, limit) {
                return Err(Trip {
                    time: t,
                    joint: i,
                    cause: TripCause::TrackingError { e, limit },
                });
            }
        }
        Ok(())
    }

    /// Applies the slew and limit checks to the controller's `command` at time `t` [s],
    /// clamping it in place or tripping.
    ///
    /// # Errors
    /// The trip (with [`CommandViolation::Trip`]).
    pub fn limit_command(&mut self, t: f64, command: &mut [f64]) -> Result<(), Trip> {
        if !self.checks_command {
            return Ok(());
        }
        let c = &self.config;
        let trip_on_violation = c.command_violation == CommandViolation::Trip;
        for (i, u) in command.iter_mut().enumerate() {
            if let Some(limit) = c.command_slew_max.as_ref().map(|v| v[i]) {
                let previous = self.last_command[i];
                let rate = (*u - previous) / self.dt;
                if rate.abs() > limit {
                    if trip_on_violation {
                        return Err(Trip {
                            time: t,
                            joint: i,
                            cause: TripCause::CommandSlew { rate, limit },
                        });
                    }
                    *u = previous + (limit * self.dt).copysign(rate);
                    self.clamped += 1;
                }
            }
            if let Some(limit) = c.command_max.as_ref().map(|v| v[i])
                && u.abs() > limit
            {
                if trip_on_violation {
                    return Err(Trip {
                        time: t,
                        joint: i,
                        cause: TripCause::CommandLimit { u: *u, limit },
                    });
                }
                *u = limit.copysign(*u);
                self.clamped += 1;
            }
        }
        Ok(())
    }

    /// Records the command actually sent this period (for the slew check, the stuck check
    /// and the hold command).
    #[inline]
    pub fn sent(&mut self, command: &[f64]) {
        if self.tracks_command {
            self.last_command.copy_from_slice(command);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_configured_is_inactive_and_never_trips() {
        let c = SafetyConfig::default();
        assert!(!c.is_active());
        let mut s = Supervisor::new(c, 2, 1e-3).unwrap();
        for k in 0..1000 {
            s.check_sample(k as f64, &[1e9, -1e9], &[1e9, 1e9]).unwrap();
            s.stale(k as f64).unwrap();
            let mut u = [1e9, -1e9];
            s.limit_command(k as f64, &mut u).unwrap();
            assert_eq!(u, [1e9, -1e9]);
        }
    }
}
