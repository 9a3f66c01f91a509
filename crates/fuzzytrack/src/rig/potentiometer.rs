//! Angular potentiometer on the joint: a voltage proportional to the angle over its span.
//!
//! ```text
//! v = clamp(S q, -S span/2, +S span/2)        [V]
//! ```
//!
//! The paper's pots are one-turn (300°), 1 kΩ, supplied by ±5 V: `S = 0.033 V/°` (as the paper
//! states; 10 V / 300° would be 0.0333), centred so that `q = 0` reads 0 V. Beyond the span the
//! wiper leaves the track and the reading saturates.

use crate::error::{Broken, ParamError, check, first};

/// Potentiometer parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PotentiometerParams {
    /// Sensitivity `S` [V/rad] (the scenario gives it in V/°).
    pub sensitivity: f64,
    /// Electrical span [rad] (the scenario gives it in °).
    pub span: f64,
}

impl PotentiometerParams {
    /// The paper's potentiometer: 0.033 V/°, 300°.
    #[must_use]
    pub fn paper() -> Self {
        Self {
            sensitivity: 0.033 / 1f64.to_radians(),
            span: 300f64.to_radians(),
        }
    }

    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming `volts_per_deg` or `span_deg`: the first of
    /// [`PotentiometerParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        out.check(check::positive("volts_per_deg", self.sensitivity));
        out.check(check::positive("span_deg", self.span));
        out.into_vec()
    }

    /// Output voltage [V] at joint angle `q` [rad].
    #[inline]
    #[must_use]
    pub fn voltage(&self, q: f64) -> f64 {
        let v_max = 0.5 * self.sensitivity * self.span;
        (self.sensitivity * q).clamp(-v_max, v_max)
    }

    /// The angle [rad] the software reads from a voltage `v` [V]: `v / S`, with the nominal
    /// sensitivity (the inverse of [`voltage`](Self::voltage) inside the span).
    #[inline]
    #[must_use]
    pub fn angle(&self, v: f64) -> f64 {
        v / self.sensitivity
    }
}
