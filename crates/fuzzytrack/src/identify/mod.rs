//! Identification of the twin from logged runs: replace assumed values by measured ones.
//!
//! A logged run (`fuzzytrack run` on the twin, `control` on a real rig, or any rig's plain
//! CSV, [`log`]) holds the commands sent and the angles measured. Two estimates come out of
//! it:
//!
//! - **The rig's parameters by output error** ([`output_error`]): any number of the scenario
//!   named by key path (motor, drive gain, friction, sensor offsets, backlash, the arm's
//!   masses) is fitted so that the twin, driven open loop by the logged commands
//!   ([`playback`], [`twin`]), reproduces the logged angles. Levenberg-Marquardt; standard
//!   errors, correlations and the combinations the logs cannot determine from the Jacobian at
//!   the optimum ([`stats`]).
//! - **The arm's base inertial parameters by linear least squares** ([`inertial`]) on the
//!   joint-torque regressor ([`crate::model::regressor`]) extended by the rig's armature and
//!   friction, with velocities and accelerations from zero-phase filtering of the measured
//!   angles ([`filter`]) and the joint torques from the logged current or the motor model.
//!
//! A fit whose residual stays well above the sensors' noise and quantisation is reported:
//! the model lacks something the rig has ([`floor`]).
//!
//! An exciting trajectory for such logs is a finite Fourier series per joint optimised for
//! the condition number of the identification regressor within the rig's limits
//! ([`excite`]).
//!
//! The identified values are written back into the scenario's own text with their standard
//! errors ([`scenario_out`]).

pub mod excite;
pub mod filter;
pub mod floor;
pub mod inertial;
pub mod log;
pub mod output_error;
pub mod playback;
pub mod scenario_out;
pub mod stats;
pub mod twin;

pub use excite::{Excitation, ExciteSettings, excitation_scenario, excite};
pub use inertial::{
    IdentificationRegressor, InertialFit, InertialSettings, TorqueSource, fit_inertial,
};
pub use log::{LogError, LogFormat, RunLog};
pub use output_error::{FitSettings, OutputErrorFit, fit};
pub use playback::Playback;
pub use twin::{InitialMode, ParamSpec, Twin};

use crate::scenario::ScenarioError;

/// Why an identification cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// The scenario does not load.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A log cannot be used.
    #[error(transparent)]
    Log(#[from] LogError),
    /// A parameter or an option cannot be used as given.
    #[error("{key}: {message}")]
    Param {
        /// What on the command line: `--params KEY`, `--cutoff-hz`, ...
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The twin cannot be simulated at the start values.
    #[error("the twin cannot be simulated at the start values: {message}")]
    Start {
        /// Why.
        message: String,
    },
    /// The fit could not go on.
    #[error("the fit failed: {message}")]
    Fit {
        /// Why.
        message: String,
    },
}
