//! Finite Fourier series, the exciting trajectory of identification (Swevers, Ganseman,
//! Tükel, De Schutter & Van Brussel 1997):
//!
//! ```text
//! q(t)   = q0 + Σ_{l=1..L} ( a_l sin(l ω t) + b_l cos(l ω t) ),   ω = 2 π f,  0 <= t <= T
//! qd(t)  =      Σ_l l ω   ( a_l cos(l ω t) - b_l sin(l ω t) )
//! qdd(t) =     -Σ_l (l ω)² ( a_l sin(l ω t) + b_l cos(l ω t) )
//! ```
//!
//! with `a_l`, `b_l` position amplitudes [rad]. The series is periodic with period `1 / f`,
//! so a run of whole periods can be averaged period by period. It starts at rest when
//! `Σ l a_l = 0` and `Σ l² b_l = 0` (`fuzzytrack excite` writes such series); held at `q(T)`
//! with zero velocity after `T` (choose `T` a whole number of periods for a series that
//! starts at rest, so that it also ends at rest), and at `q(0)` before 0.

use std::f64::consts::TAU;

use super::Sample;
use crate::error::{ParamError, check};

/// A finite Fourier series joint trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Fourier {
    offset: f64,
    sin: Vec<f64>,
    cos: Vec<f64>,
    omega: f64,
    duration: f64,
}

impl Fourier {
    /// `offset + Σ_l (sin[l-1] sin(l ω t) + cos[l-1] cos(l ω t))` [rad], `ω = 2 π frequency`
    /// [Hz], up to `duration` [s] (`f64::INFINITY` for no end).
    ///
    /// # Errors
    /// Non-finite values; a non-positive frequency; `sin` and `cos` of different lengths or
    /// empty; a non-positive duration.
    pub fn new(
        offset: f64,
        sin: Vec<f64>,
        cos: Vec<f64>,
        frequency: f64,
        duration: f64,
    ) -> Result<Self, ParamError> {
        check::finite("offset", offset)?;
        check::positive("frequency", frequency)?;
        if sin.is_empty() || sin.len() != cos.len() {
            return Err(ParamError::new(
                "cos",
                format!("{} and {} coefficients", sin.len(), cos.len()),
                "sin and cos need the same number of coefficients, at least one",
            ));
        }
        for (name, v) in [("sin", &sin), ("cos", &cos)] {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(ParamError::new(name, x, "must be finite"));
            }
        }
        if duration.is_nan() || duration <= 0.0 {
            return Err(ParamError::new("duration", duration, "must be positive"));
        }
        Ok(Self {
            offset,
            sin,
            cos,
            omega: TAU * frequency,
            duration,
        })
    }

    /// Number of harmonics `L`.
    #[must_use]
    pub fn harmonics(&self) -> usize {
        self.sin.len()
    }

    /// The reference at `t` [s].
    #[must_use]
    pub fn sample(&self, t: f64) -> Sample {
        let (at, moving) = if t <= 0.0 {
            (0.0, false)
        } else if t >= self.duration {
            (self.duration, false)
        } else {
            (t, true)
        };
        let mut s = Sample {
            q: self.offset,
            qd: 0.0,
            qdd: 0.0,
        };
        for (l, (a, b)) in self.sin.iter().zip(&self.cos).enumerate() {
            let w = (l + 1) as f64 * self.omega;
            let (sn, cs) = (w * at).sin_cos();
            let pos = a * sn + b * cs;
            s.q += pos;
            if moving {
                s.qd += w * (a * cs - b * sn);
                s.qdd -= w * w * pos;
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_central_differences() {
        let f = Fourier::new(0.1, vec![0.3, -0.2, 0.05], vec![0.1, 0.0, -0.07], 0.2, 20.0).unwrap();
        let h = 1e-5;
        for t in [0.3, 1.7, 4.2, 9.9] {
            let (a, b, c) = (f.sample(t - h), f.sample(t), f.sample(t + h));
            assert!(((c.q - a.q) / (2.0 * h) - b.qd).abs() < 1e-8);
            assert!(((c.qd - a.qd) / (2.0 * h) - b.qdd).abs() < 1e-7);
        }
        // Periodic with period 1/f.
        let (x, y) = (f.sample(1.3), f.sample(6.3));
        assert!((x.q - y.q).abs() < 1e-12 && (x.qd - y.qd).abs() < 1e-12);
        // Held after the end.
        assert_eq!(f.sample(25.0).qd, 0.0);
        assert!((f.sample(25.0).q - f.sample(20.0).q).abs() < 1e-15);
    }
}
