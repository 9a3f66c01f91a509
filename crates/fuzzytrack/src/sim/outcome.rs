//! How a run ends: completed, or stopped early with its time and cause.

use crate::hardware::Fault;
use crate::safety::TripCause;

/// Why a run stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DivergenceCause {
    /// A state variable became NaN or infinite.
    NonFiniteState,
    /// The controller returned NaN or an infinite command.
    NonFiniteCommand,
    /// `|q|` exceeded the runaway limit [rad].
    PositionRunaway {
        /// The position reached [rad].
        q: f64,
        /// The limit [rad].
        limit: f64,
    },
    /// `|qd|` exceeded the runaway limit [rad/s].
    VelocityRunaway {
        /// The velocity reached [rad/s].
        qd: f64,
        /// The limit [rad/s].
        limit: f64,
    },
    /// The mass matrix could not be factorised.
    SingularMassMatrix,
}

impl std::fmt::Display for DivergenceCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFiniteState => write!(f, "non-finite state"),
            Self::NonFiniteCommand => write!(f, "non-finite command from the controller"),
            Self::PositionRunaway { q, limit } => {
                write!(f, "runaway: |q| = {:.3} rad exceeds {limit} rad", q.abs())
            }
            Self::VelocityRunaway { qd, limit } => {
                write!(
                    f,
                    "runaway: |qd| = {:.3} rad/s exceeds {limit} rad/s",
                    qd.abs()
                )
            }
            Self::SingularMassMatrix => write!(f, "the mass matrix became singular"),
        }
    }
}

/// Why a run was stopped from outside.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// A signal (SIGINT from Ctrl-C, SIGTERM).
    Signal {
        /// The signal number.
        signal: i32,
    },
    /// The caller's cancellation flag ([`Simulation::run_until`](super::Simulation::run_until)).
    Cancelled,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Signal { signal: 2 } => write!(f, "interrupted (SIGINT)"),
            Self::Signal { signal: 15 } => write!(f, "terminated (SIGTERM)"),
            Self::Signal { signal } => write!(f, "stopped by signal {signal}"),
            Self::Cancelled => write!(f, "cancelled"),
        }
    }
}

/// How a run ended. Every ending but [`Outcome::Completed`] keeps the log up to it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Outcome {
    /// Every sample was run.
    Completed,
    /// The run stopped at `time` [s] because of `cause` on `joint` (numerical trouble in the
    /// simulated plant, or a non-finite command); the log holds every sample before.
    Diverged {
        /// Time at which the trouble was found [s].
        time: f64,
        /// Joint on which it was found (0-based).
        joint: usize,
        /// What happened.
        cause: DivergenceCause,
    },
    /// The safety supervisor tripped at `time` [s] on `joint`: the safe command was sent and
    /// the run ended (see [`crate::safety`]).
    Tripped {
        /// Time of the sample at which it tripped [s].
        time: f64,
        /// Joint (0-based; 0 for the watchdog).
        joint: usize,
        /// Why.
        cause: TripCause,
    },
    /// The hardware failed at `time` [s] (lost link, plant fault, I/O).
    Fault {
        /// Time of the period in which it failed [s].
        time: f64,
        /// What failed.
        fault: Fault,
    },
    /// The run was stopped from outside at `time` [s].
    Stopped {
        /// Time of the period at which it stopped [s].
        time: f64,
        /// Why.
        reason: StopReason,
    },
}

impl Outcome {
    /// Whether the run completed.
    #[must_use]
    pub fn is_completed(&self) -> bool {
        matches!(self, Self::Completed)
    }

    /// One word for tables and files: `completed`, `diverged`, `tripped`, `fault`, `stopped`.
    #[must_use]
    pub fn status(&self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Diverged { .. } => "diverged",
            Self::Tripped { .. } => "tripped",
            Self::Fault { .. } => "fault",
            Self::Stopped { .. } => "stopped",
        }
    }

    /// When the run ended early [s].
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        match self {
            Self::Completed => None,
            Self::Diverged { time, .. }
            | Self::Tripped { time, .. }
            | Self::Fault { time, .. }
            | Self::Stopped { time, .. } => Some(*time),
        }
    }

    /// The joint concerned (0-based), where there is one.
    #[must_use]
    pub fn joint(&self) -> Option<usize> {
        match self {
            Self::Diverged { joint, .. } | Self::Tripped { joint, .. } => Some(*joint),
            _ => None,
        }
    }

    /// The cause, in words, without time or joint.
    #[must_use]
    pub fn cause(&self) -> Option<String> {
        match self {
            Self::Completed => None,
            Self::Diverged { cause, .. } => Some(cause.to_string()),
            Self::Tripped { cause, .. } => Some(cause.to_string()),
            Self::Fault { fault, .. } => Some(fault.to_string()),
            Self::Stopped { reason, .. } => Some(reason.to_string()),
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Completed => write!(f, "completed"),
            Self::Diverged { time, joint, cause } => {
                write!(
                    f,
                    "diverged at t = {time:.4} s on joint {}: {cause}",
                    joint + 1
                )
            }
            Self::Tripped { time, joint, cause } => {
                write!(
                    f,
                    "tripped at t = {time:.4} s on joint {}: {cause}",
                    joint + 1
                )
            }
            Self::Fault { time, fault } => write!(f, "hardware fault at t = {time:.4} s: {fault}"),
            Self::Stopped { time, reason } => write!(f, "stopped at t = {time:.4} s: {reason}"),
        }
    }
}
