//! fuzzytrack: robust trajectory-tracking control of robot manipulators.
//!
//! The library is organised as the system it simulates:
//!
//! - [`model`]: rigid-body dynamics (`trait Dynamics`), the paper's planar two-link arm in
//!   closed form;
//! - [`rig`]: the digital twin of the test rig's hardware, joint by joint (DAC, drive, DC motor,
//!   gear, friction, potentiometer, ADC, differentiator);
//! - [`control`]: the controllers (`trait Controller`): PD, the paper's fuzzy controller,
//!   computed torque, sliding mode;
//! - [`trajectory`]: reference trajectories;
//! - [`sim`]: the sampled-data loop that ties them together and records every sample: the
//!   controller side ([`sim::ControlLoop`]) against a [`hardware::Hardware`];
//! - [`hardware`]: the plant side: a hardware interface with a lifecycle, the digital twin;
//! - [`safety`]: the safety supervisor (limits, sensor plausibility, watchdog);
//! - [`runtime`]: the same loop in real time (deadlines, real-time scheduling, a lock-free log);
//! - [`metrics`]: the paper's performance measures and more;
//! - [`study`] and [`tune`]: robustness studies and equal-budget gain tuning over scenarios;
//! - [`identify`]: the twin's parameters and the arm's base inertial parameters from logged
//!   runs.

pub mod control;
pub mod error;
pub mod hardware;
#[cfg(feature = "identify")]
pub mod identify;
pub mod metrics;
pub mod model;
pub mod numeric;
pub mod rig;
pub mod runtime;
pub mod safety;
#[cfg(feature = "scenario")]
pub mod scenario;
pub mod sim;
#[cfg(feature = "scenario")]
pub mod study;
pub mod trajectory;
#[cfg(feature = "tune")]
pub mod tune;

pub use error::ParamError;
