//! Velocity estimation from sampled positions.
//!
//! - Backward difference (the paper's): `qd_k = (q_k - q_(k-1)) / T`.
//! - Filtered: a first-order low-pass on the backward difference,
//!   `qd_k = a qd_(k-1) + (1 - a) (q_k - q_(k-1)) / T`, `a = exp(-2 pi f_c T)`, cutoff `f_c`
//!   [Hz].
//! - Exact: the true joint velocity (an ideal tachometer), for textbook plants.
//!
//! At the first sample there is no previous position: the estimate is 0 (the paper's arm
//! starts at rest).

use crate::error::{Broken, ParamError, check, first};

/// How joint velocity is estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocityEstimator {
    /// `(q_k - q_(k-1)) / T`.
    BackwardDifference,
    /// Backward difference through a first-order low-pass of cutoff [Hz].
    Filtered {
        /// Cutoff frequency `f_c` [Hz].
        cutoff_hz: f64,
    },
    /// The true velocity.
    Exact,
}

impl VelocityEstimator {
    /// Validates the parameters against the control period `dt` [s].
    ///
    /// # Errors
    /// A [`ParamError`] naming `cutoff_hz`: the first of [`VelocityEstimator::problems`].
    pub fn validate(&self, dt: f64) -> Result<(), ParamError> {
        first(self.problems(dt))
    }

    /// Every rule the parameters break against the control period `dt` [s] (empty when they
    /// are valid).
    #[must_use]
    pub fn problems(&self, dt: f64) -> Vec<ParamError> {
        let mut out = Broken::default();
        if let Self::Filtered { cutoff_hz } = *self
            && out.check(check::positive("cutoff_hz", cutoff_hz)).is_some()
        {
            let nyquist = 0.5 / dt;
            if cutoff_hz >= nyquist {
                out.push(ParamError::new(
                    "cutoff_hz",
                    cutoff_hz,
                    format!(
                        "must be below the Nyquist frequency {nyquist} Hz of the control period"
                    ),
                ));
            }
        }
        out.into_vec()
    }
}

/// Run-time state of one joint's estimator.
#[derive(Debug, Clone, Copy, Default)]
pub struct DifferentiatorState {
    previous: Option<f64>,
    estimate: f64,
}

impl DifferentiatorState {
    /// Forgets the history.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// The estimate from the new measured position `q_meas` [rad] (and, for
    /// [`VelocityEstimator::Exact`], the true velocity `qd_true`), sampled every `dt` [s].
    #[inline]
    pub fn update(&mut self, kind: &VelocityEstimator, q_meas: f64, qd_true: f64, dt: f64) -> f64 {
        let raw = match self.previous {
            Some(p) => (q_meas - p) / dt,
            None => 0.0,
        };
        self.previous = Some(q_meas);
        self.estimate = match *kind {
            VelocityEstimator::BackwardDifference => raw,
            VelocityEstimator::Filtered { cutoff_hz } => {
                let a = (-std::f64::consts::TAU * cutoff_hz * dt).exp();
                a * self.estimate + (1.0 - a) * raw
            }
            VelocityEstimator::Exact => qd_true,
        };
        self.estimate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backward_difference_of_a_ramp_is_its_slope() {
        let mut s = DifferentiatorState::default();
        let k = VelocityEstimator::BackwardDifference;
        assert_eq!(s.update(&k, 0.0, 9.0, 0.001), 0.0);
        assert!((s.update(&k, 0.002, 9.0, 0.001) - 2.0).abs() < 1e-12);
        assert!((s.update(&k, 0.004, 9.0, 0.001) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn filtered_estimate_converges_to_the_slope() {
        let mut s = DifferentiatorState::default();
        let k = VelocityEstimator::Filtered { cutoff_hz: 50.0 };
        let mut v = 0.0;
        for i in 0..1000 {
            v = s.update(&k, 0.5 * f64::from(i) * 0.001, 0.0, 0.001);
        }
        assert!((v - 0.5).abs() < 1e-9);
        assert!(k.validate(0.001).is_ok());
        assert!(
            VelocityEstimator::Filtered { cutoff_hz: 600.0 }
                .validate(0.001)
                .is_err()
        );
    }
}
