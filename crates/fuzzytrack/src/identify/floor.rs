//! What a right model leaves of the output-error residual: the sensor's noise and
//! quantisation floor, and the warning when a fit stays well above it.
//!
//! The twin is simulated with its sensors quiet (no noise, no quantisation, [`super::twin`]),
//! so at the right parameters the residual of a joint's measured against simulated angle is
//! the sensor's own error: for a potentiometer read by an ADC with input noise `σ_n` [V] and
//! step `lsb` [V] (noise at least half a step, so the rounding error is uniform and
//! independent of the signal), at sensitivity `k` [V/rad],
//!
//! ```text
//! floor = sqrt(σ_n² + lsb² / 12) / k      [rad]
//! ```
//!
//! An encoder's floor is `d / sqrt(12)` with `d` the count [rad]; an exact sensor has none.
//! A residual RMS more than [`RESIDUAL_FACTOR`] times the floor means the model lacks
//! something the rig has: a structure (backlash, a dead zone, a friction shape, the drive's
//! own dynamics) or a parameter that was not fitted.

use crate::rig::{JointRigParams, PositionSensor};

/// A joint's residual RMS above this many times its floor is reported.
pub const RESIDUAL_FACTOR: f64 = 1.5;

/// The residual floor of one joint's sensor [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "scenario", derive(serde::Serialize))]
pub struct NoiseFloor {
    /// The floor, `sqrt(noise² + quantisation²)` [rad].
    pub rms: f64,
    /// Of it, the input noise [rad].
    pub noise: f64,
    /// Of it, the quantisation, `step / sqrt(12)` [rad].
    pub quantisation: f64,
}

/// The residual floor of `joint`'s position sensor; `None` for an exact sensor, or a
/// potentiometer without noise or quantisation (nothing to compare with).
#[must_use]
pub fn noise_floor(joint: &JointRigParams) -> Option<NoiseFloor> {
    let (noise, quantisation) = match &joint.sensor {
        PositionSensor::Potentiometer { pot, adc } => {
            let k = pot.sensitivity * (1.0 + adc.gain_error);
            (adc.noise_rms / k, adc.lsb() / 12f64.sqrt() / k)
        }
        PositionSensor::Encoder { counts_per_rev } => {
            (0.0, std::f64::consts::TAU / counts_per_rev / 12f64.sqrt())
        }
        PositionSensor::Exact => (0.0, 0.0),
    };
    let rms = noise.hypot(quantisation);
    (rms > 0.0 && rms.is_finite()).then_some(NoiseFloor {
        rms,
        noise,
        quantisation,
    })
}

/// A joint whose residual stays well above its sensor's floor.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "scenario", derive(serde::Serialize))]
pub struct ResidualWarning {
    /// The log (its file name or origin).
    pub log: String,
    /// Fit or validation log.
    pub kind: String,
    /// The joint, from 0.
    pub joint: usize,
    /// Residual RMS at the estimate [rad].
    pub rms: f64,
    /// The sensor's floor.
    pub floor: NoiseFloor,
}

impl ResidualWarning {
    /// `rms / floor`.
    #[must_use]
    pub fn ratio(&self) -> f64 {
        self.rms / self.floor.rms
    }

    /// The warning in words, with the numbers.
    #[must_use]
    pub fn describe(&self) -> String {
        let deg = |x: f64| crate::model::base_params::significant(x.to_degrees(), 3);
        format!(
            "joint {} of {} log {}: residual RMS {} deg is {} times the {} deg that the \
             sensor's noise ({} deg) and quantisation ({} deg) leave; the model lacks something \
             the rig has (backlash, a dead zone, another friction shape, the drive's dynamics) \
             or a parameter that was not fitted",
            self.joint + 1,
            self.kind,
            self.log,
            deg(self.rms),
            crate::model::base_params::significant(self.ratio(), 3),
            deg(self.floor.rms),
            deg(self.floor.noise),
            deg(self.floor.quantisation),
        )
    }
}

/// The joints of one log whose residual RMS `rms` [rad, per joint] is more than
/// [`RESIDUAL_FACTOR`] times their sensor's floor on `joints`.
#[must_use]
pub fn residual_warnings(
    joints: &[JointRigParams],
    log: &str,
    kind: &str,
    rms: &[f64],
) -> Vec<ResidualWarning> {
    joints
        .iter()
        .zip(rms)
        .enumerate()
        .filter_map(|(i, (j, &r))| {
            let floor = noise_floor(j)?;
            (r > RESIDUAL_FACTOR * floor.rms).then(|| ResidualWarning {
                log: log.to_owned(),
                kind: kind.to_owned(),
                joint: i,
                rms: r,
                floor,
            })
        })
        .collect()
}
