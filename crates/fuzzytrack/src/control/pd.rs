//! Proportional-derivative control, the paper's eq. (31) (garbled in the text, restored in the
//! reading notes):
//!
//! ```text
//! u_i = K_P,i e_i + K_D,i ed_i
//! ```
//!
//! Inputs: the position error `e` [rad] and velocity error `ed` [rad/s] of
//! [`ControlInput`]. Output: the command `u` in the drive's units (volts on the paper's rig).
//! No state. The paper's gains are `K_P = (40, 30)` V/rad and `K_D = (0.01, 0.005)` V s/rad.

use super::{ControlInput, Controller, check_gains};
use crate::error::ParamError;

/// Gains of the PD law.
#[derive(Debug, Clone, PartialEq)]
pub struct PdGains {
    /// Proportional gains `K_P` [command unit / rad]; the paper's are 40, 30 V/rad.
    pub kp: Vec<f64>,
    /// Derivative gains `K_D` [command unit s / rad]; the paper's are 0.01, 0.005 V s/rad.
    pub kd: Vec<f64>,
}

impl PdGains {
    /// The paper's gains (Section 5).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            kp: vec![40.0, 30.0],
            kd: vec![0.01, 0.005],
        }
    }
}

/// The PD controller.
#[derive(Debug, Clone)]
pub struct Pd {
    gains: PdGains,
}

impl Pd {
    /// Validates the gains (one finite value per joint).
    ///
    /// # Errors
    /// A [`ParamError`] naming `kp` or `kd`.
    pub fn new(gains: PdGains) -> Result<Self, ParamError> {
        check_gains(gains.kp.len(), &[("kp", &gains.kp), ("kd", &gains.kd)])?;
        Ok(Self { gains })
    }

    /// The gains.
    #[must_use]
    pub fn gains(&self) -> &PdGains {
        &self.gains
    }
}

impl Controller for Pd {
    fn name(&self) -> &str {
        "PD"
    }

    fn dof(&self) -> usize {
        self.gains.kp.len()
    }

    fn reset(&mut self) {}

    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]) {
        let gains = self.gains.kp.iter().zip(&self.gains.kd);
        for ((u, (kp, kd)), (e, ed)) in command.iter_mut().zip(gains).zip(input.errors()) {
            *u = kp * e + kd * ed;
        }
    }
}
