//! The plant side of the control loop: a hardware interface with a lifecycle, and its
//! implementations.
//!
//! The split is ros2_control's (`read()` the hardware, `update()` the controller, `write()`
//! the hardware) with its lifecycle around it:
//!
//! ```text
//! configure   open the device, bind the socket, allocate; may fail with a message
//! activate    start from the initial state (the twin), wait for the plant (UDP), arm the DAQ
//! read        the sample of period k: measured q and estimated qd, and whatever the hardware
//!             knows of the true state and of what it applied over period k-1
//! write       the command of period k, held by the hardware over [t_k, t_(k+1))
//! deactivate  leave the plant at the safe command and stop; infallible (best effort)
//! ```
//!
//! An error from `read` or `write` ends the run: the control loop deactivates the hardware
//! with the safe command and latches the error as the run's outcome, keeping the log so far.
//! `read`, `write` and `last_applied` do not allocate.
//!
//! Implementations:
//!
//! - [`twin::Twin`]: the digital twin (plant, rig hardware, sensors), stepped one control
//!   period per `write`. It is what `fuzzytrack compare`, `run` and `sweep` run.
//! - [`udp::UdpRig`]: a plant across UDP (`docs/protocol.md`), such as the twin served by
//!   `fuzzytrack rig serve` ([`udp::server`]) or a simulator of your own.
//! - [`daq::DaqRig`]: the arm behind a data-acquisition card (the paper's PCI-DAS6014 through
//!   comedilib, [`daq::comedilib`] with the feature `comedi`).

pub mod daq;
pub mod twin;
pub mod twin_lanes;
pub mod udp;

pub use twin::Twin;
pub use udp::UdpRig;

use crate::sim::DivergenceCause;

/// What the hardware reports at one sampling instant. The control loop owns one, allocated
/// once; [`Hardware::read`] overwrites it. Every vector has one entry per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Period index of the sample on the plant's clock: the sample was taken at `t_k = k T`.
    pub k: u64,
    /// Measured position, as the sensor chain reports it [rad].
    pub q_meas: Vec<f64>,
    /// Estimated velocity [rad/s].
    pub qd_est: Vec<f64>,
    /// The position sensor's raw reading in its counts (an integer: the ADC's signed code or
    /// the encoder's count, see [`JointRigParams::measure_with_counts`]), where the hardware
    /// has it; NaN otherwise.
    ///
    /// [`JointRigParams::measure_with_counts`]: crate::rig::JointRigParams::measure_with_counts
    pub counts: Vec<f64>,
    /// True position [rad] where the hardware knows it (a simulated plant); otherwise the
    /// measured position (see [`Hardware::has_truth`]).
    pub q: Vec<f64>,
    /// True velocity [rad/s] where the hardware knows it; otherwise the estimated velocity.
    pub qd: Vec<f64>,
    /// What the hardware applied over the previous period `[t_(k-1), t_k)`.
    pub applied: Applied,
}

impl Sample {
    /// A sample for `dof` joints, every value 0 and `applied` unknown.
    #[must_use]
    pub fn new(dof: usize) -> Self {
        Self {
            k: 0,
            q_meas: vec![0.0; dof],
            qd_est: vec![0.0; dof],
            counts: vec![f64::NAN; dof],
            q: vec![0.0; dof],
            qd: vec![0.0; dof],
            applied: Applied::new(dof),
        }
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.q_meas.len()
    }
}

/// What the hardware did with one period's command, in the order of the signal chain. A value
/// the hardware cannot know (no current sensor, say) is NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct Applied {
    /// DAC output held over the period (after any computation delay, clipping and
    /// quantisation) [drive unit: V or N m].
    pub dac: Vec<f64>,
    /// Drive output over the period: motor terminal voltage [V] or joint torque [N m].
    pub drive: Vec<f64>,
    /// Motor current at the start of the period [A]; 0 for a torque drive.
    pub current: Vec<f64>,
}

impl Applied {
    /// Every value unknown (NaN), for `dof` joints.
    #[must_use]
    pub fn new(dof: usize) -> Self {
        Self {
            dac: vec![f64::NAN; dof],
            drive: vec![f64::NAN; dof],
            current: vec![f64::NAN; dof],
        }
    }

    /// Marks every value unknown.
    pub fn clear(&mut self) {
        self.dac.fill(f64::NAN);
        self.drive.fill(f64::NAN);
        self.current.fill(f64::NAN);
    }

    /// Copies `other` into `self` (same joint count). Does not allocate.
    pub fn copy_from(&mut self, other: &Self) {
        self.dac.copy_from_slice(&other.dac);
        self.drive.copy_from_slice(&other.drive);
        self.current.copy_from_slice(&other.current);
    }
}

/// Whether [`Hardware::read`] brought a new sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// A new sample; the loop computes and writes a command for it.
    Fresh,
    /// Nothing new arrived this period (a lost packet, say); the sample is unchanged and the
    /// loop writes nothing. The safety supervisor's watchdog counts these.
    Stale,
}

/// When the hardware tells what it applied for a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Report {
    /// Now: [`Hardware::write`] filled its `applied` argument.
    Now,
    /// Later: with the next sample ([`Sample::applied`]), or from [`Hardware::last_applied`]
    /// at the end of the run (a plant across a network).
    Later,
}

/// A fault of the hardware during a run. Small and `Copy`, so that it can be latched in an
/// [`Outcome`](crate::sim::Outcome) without allocating.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Fault {
    /// Nothing answered when the run started.
    NoPlant {
        /// How long the hardware waited [ms].
        waited_ms: u32,
    },
    /// No sample arrived for this many periods in a row.
    LinkLost {
        /// Periods without a sample.
        periods: u32,
    },
    /// A lockstep plant did not answer the command, resent the whole time. No period passed
    /// (in lockstep a period is a command answered), so none is counted.
    NoAnswer {
        /// How long the controller waited [ms].
        waited_ms: u32,
        /// How many times it resent the command meanwhile.
        resends: u32,
    },
    /// The plant reported a fault (its status bits).
    Plant {
        /// The plant's fault bits (see `docs/protocol.md`).
        bits: u32,
    },
    /// An I/O operation on the device or socket failed.
    Io {
        /// The kind of error.
        kind: std::io::ErrorKind,
    },
    /// The device driver returned an error code.
    Device {
        /// The driver's error number.
        code: i32,
    },
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoPlant { waited_ms } => {
                write!(f, "no plant answered within {waited_ms} ms")
            }
            Self::LinkLost { periods } => {
                write!(f, "link lost: no sample for {periods} periods")
            }
            Self::NoAnswer { waited_ms, resends } => write!(
                f,
                "link lost: the lockstep plant did not answer within {waited_ms} ms \
                 ({resends} resends of the command)"
            ),
            Self::Plant { bits } => write!(f, "the plant reported a fault (bits {bits:#010x})"),
            Self::Io { kind } => write!(f, "I/O error: {kind}"),
            Self::Device { code } => {
                write!(f, "device error {code}")?;
                // Below 0x1000 a driver's error number is the system's errno.
                if (1..0x1000).contains(code) {
                    write!(f, " ({})", std::io::Error::from_raw_os_error(*code))?;
                }
                Ok(())
            }
        }
    }
}

/// Why a hardware operation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HardwareError {
    /// The simulated plant diverged numerically (the digital twin only).
    #[error("diverged at t = {time:.4} s on joint {}: {cause}", joint + 1)]
    Diverged {
        /// Simulated time at which the trouble was found [s].
        time: f64,
        /// Joint (0-based).
        joint: usize,
        /// What happened.
        cause: DivergenceCause,
    },
    /// A fault during the run.
    #[error("{0}")]
    Fault(Fault),
    /// The hardware could not be configured or activated (before the run; never from `read`
    /// or `write`).
    #[error("{0}")]
    Setup(String),
}

impl From<Fault> for HardwareError {
    fn from(f: Fault) -> Self {
        Self::Fault(f)
    }
}

/// A plant the control loop can run against: the digital twin, a rig served over UDP, a DAQ
/// card. See the module doc for the lifecycle.
pub trait Hardware {
    /// What it is, for messages (`twin`, `udp://127.0.0.1:7000`, ...).
    fn name(&self) -> &str;

    /// Number of joints.
    fn dof(&self) -> usize;

    /// Whether [`Sample::q`] and [`Sample::qd`] are the true state (a simulated plant) rather
    /// than copies of the measurement.
    fn has_truth(&self) -> bool {
        false
    }

    /// Opens and allocates what the hardware needs. Called once, before the first
    /// [`Hardware::activate`].
    ///
    /// # Errors
    /// [`HardwareError::Setup`] with a message naming the device and the problem.
    fn configure(&mut self) -> Result<(), HardwareError> {
        Ok(())
    }

    /// Starts a run: from the initial state, at period 0.
    ///
    /// # Errors
    /// A [`HardwareError`]; the run does not start.
    fn activate(&mut self) -> Result<(), HardwareError>;

    /// Reads the sample of the current period into `sample`. Does not allocate.
    ///
    /// # Errors
    /// A [`HardwareError`] that ends the run.
    fn read(&mut self, sample: &mut Sample) -> Result<Reading, HardwareError>;

    /// Writes the command of the period just read (one value per joint, in the drive's
    /// units); the hardware holds it until the next write. Fills `applied` with what it
    /// applied when it knows at once ([`Report::Now`]). Does not allocate.
    ///
    /// # Errors
    /// A [`HardwareError`] that ends the run; `applied` then holds what was applied as far as
    /// the hardware got (NaN where it cannot tell).
    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError>;

    /// What the hardware applied over the period of the last write, where it can tell without
    /// another read (NaN otherwise). Called once at the end of a run whose last write reported
    /// [`Report::Later`], for the last row of the log. Does not allocate.
    fn last_applied(&mut self, applied: &mut Applied) {
        applied.clear();
    }

    /// Whether [`Hardware::read`] waits for the plant's next sample (a plant that owns the
    /// clock, as over UDP): a real-time runner then does not sleep to deadlines of its own.
    fn paces(&self) -> bool {
        false
    }

    /// The controller missed `periods` periods (an overrun in real time): a plant in real time
    /// went on under the last command meanwhile. The twin integrates them; a device needs
    /// nothing (its DAC held the command). Does not allocate.
    ///
    /// # Errors
    /// A [`HardwareError`] that ends the run.
    fn skip(&mut self, periods: u64) -> Result<(), HardwareError> {
        let _ = periods;
        Ok(())
    }

    /// The last round trip to the plant the hardware measured [ns], if it measures one.
    fn round_trip_ns(&self) -> Option<i64> {
        None
    }

    /// Counters of the link to the plant for the run's report, by name (packets dropped by
    /// reason, for a plant across a network). Called after the run; may allocate.
    fn counters(&self) -> Vec<(&'static str, u64)> {
        Vec::new()
    }

    /// Leaves the plant at `safe` (one value per joint) and stops. Best effort: it cannot
    /// fail, and it is called however the run ended.
    fn deactivate(&mut self, safe: &[f64]);
}
