//! Reference trajectories, one per joint, with exact velocity and acceleration.
//!
//! Every profile is defined on `0 <= t <= t_end` and *held* afterwards: for `t > t_end` the
//! position stays at its end value and the velocity and acceleration are zero (for a sinusoid
//! this makes the velocity jump at `t_end`; choose `t_end` at a zero crossing of the velocity,
//! or beyond the run, to avoid it). Before `t = 0` the start value is held likewise.
//!
//! Units: radians (metres for prismatic joints), seconds.

pub mod cubic;
pub mod fourier;
pub mod lspb;
pub mod quintic;
pub mod sinusoid;

pub use cubic::Cubic;
pub use fourier::Fourier;
pub use lspb::Lspb;
pub use quintic::Quintic;
pub use sinusoid::Sinusoid;

use crate::error::ParamError;

/// Position, velocity and acceleration of one joint at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Position [rad].
    pub q: f64,
    /// Velocity [rad/s].
    pub qd: f64,
    /// Acceleration [rad/s²].
    pub qdd: f64,
}

/// The reference of one joint.
#[derive(Debug, Clone, PartialEq)]
pub enum JointTrajectory {
    /// Cubic polynomial from boundary conditions, eqs. (26)-(27).
    Cubic(Cubic),
    /// Quintic polynomial from boundary conditions (position, velocity, acceleration).
    Quintic(Quintic),
    /// Linear segment with parabolic blends.
    Lspb(Lspb),
    /// Sinusoid.
    Sinusoid(Sinusoid),
    /// Finite Fourier series (exciting trajectories for identification).
    Fourier(Fourier),
    /// A constant position.
    Constant(f64),
}

impl JointTrajectory {
    /// The reference at time `t` [s].
    #[inline]
    #[must_use]
    pub fn sample(&self, t: f64) -> Sample {
        match self {
            Self::Cubic(c) => c.sample(t),
            Self::Quintic(c) => c.sample(t),
            Self::Lspb(c) => c.sample(t),
            Self::Sinusoid(c) => c.sample(t),
            Self::Fourier(c) => c.sample(t),
            Self::Constant(q) => Sample {
                q: *q,
                qd: 0.0,
                qdd: 0.0,
            },
        }
    }
}

/// The reference of every joint of a manipulator.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    joints: Vec<JointTrajectory>,
}

impl Trajectory {
    /// One trajectory per joint.
    ///
    /// # Errors
    /// When the list is empty.
    pub fn new(joints: Vec<JointTrajectory>) -> Result<Self, ParamError> {
        if joints.is_empty() {
            return Err(ParamError::new(
                "trajectory",
                "0 joints",
                "needs one trajectory per joint",
            ));
        }
        Ok(Self { joints })
    }

    /// The paper's reference (Section 4.2): both joints follow the cubic
    /// `q_ref(t) = 1.35 t² - 0.09 t³` degrees, 0 -> 45° in 10 s, at rest at both ends.
    #[must_use]
    pub fn paper() -> Self {
        let c = Cubic::paper();
        Self {
            joints: vec![JointTrajectory::Cubic(c), JointTrajectory::Cubic(c)],
        }
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The per-joint trajectories.
    #[must_use]
    pub fn joints(&self) -> &[JointTrajectory] {
        &self.joints
    }

    /// Writes the reference at `t` into `q`, `qd`, `qdd`. Does not allocate.
    #[inline]
    pub fn sample_into(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let n = self.joints.len();
        debug_assert!(
            q.len() >= n && qd.len() >= n && qdd.len() >= n,
            "one entry per joint"
        );
        let out = q.iter_mut().zip(qd.iter_mut().zip(qdd));
        for (j, (q, (qd, qdd))) in self.joints.iter().zip(out) {
            let s = j.sample(t);
            (*q, *qd, *qdd) = (s.q, s.qd, s.qdd);
        }
    }
}

/// Checks a profile's duration.
pub(crate) fn check_duration(t_end: f64) -> Result<f64, ParamError> {
    crate::error::check::positive("duration", t_end)
}

/// Evaluates `sum c_k t^k` and its first two derivatives (Horner).
#[inline]
pub(crate) fn polynomial(c: &[f64], t: f64) -> Sample {
    let (mut q, mut qd, mut qdd) = (0.0, 0.0, 0.0);
    for &ck in c.iter().rev() {
        qdd = qdd * t + 2.0 * qd;
        qd = qd * t + q;
        q = q * t + ck;
    }
    Sample { q, qd, qdd }
}

/// The held value at the start or the end of a polynomial profile, if `t` is outside
/// `[0, t_end]`.
#[inline]
pub(crate) fn hold(c: &[f64], t: f64, t_end: f64) -> Option<Sample> {
    let at = if t <= 0.0 {
        0.0
    } else if t >= t_end {
        t_end
    } else {
        return None;
    };
    Some(Sample {
        q: polynomial(c, at).q,
        qd: 0.0,
        qdd: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horner_gives_value_and_derivatives() {
        // p = 1 + 2t + 3t² + 4t³ at t = 2: 49; p' = 2 + 6t + 12t² = 62; p'' = 6 + 24t = 54.
        let s = polynomial(&[1.0, 2.0, 3.0, 4.0], 2.0);
        assert_eq!((s.q, s.qd, s.qdd), (49.0, 62.0, 54.0));
    }
}
