//! Digital-to-analogue converter: the controller's command becomes a held output voltage.
//!
//! ```text
//! u_clip = clamp(u, -limit, +limit)                                  [V]
//! u_dac  = lsb * round(u_clip / lsb),  lsb = 2 range / 2^bits        (bits > 0)
//! ```
//!
//! The paper's card (PCI-DAS6014) outputs ±10 V with 16 bits: `lsb = 0.305 mV`. The output is
//! held for one control period (zero-order hold) by the simulation loop.

use crate::error::{Broken, ParamError, check, first};

/// DAC parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DacParams {
    /// Output limit [command unit]; the command is clipped to `±limit`. `None`: no limit.
    pub limit: Option<f64>,
    /// Resolution in bits over `±range`; 0 for an ideal (unquantised) output.
    pub bits: u32,
    /// Half span of the quantiser [command unit] (10 V for the paper's card).
    pub range: f64,
}

impl DacParams {
    /// The paper's card: ±10 V, 16 bits.
    pub const PAPER: Self = Self {
        limit: Some(10.0),
        bits: 16,
        range: 10.0,
    };

    /// An ideal DAC with the same ±10 V limit: no quantisation.
    pub const IDEAL_10V: Self = Self {
        limit: Some(10.0),
        bits: 0,
        range: 10.0,
    };

    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming `limit`, `bits` or `range`: the first of
    /// [`DacParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        if let Some(l) = self.limit {
            out.check(check::positive("limit", l));
        }
        if self.bits > 32 {
            out.push(ParamError::new("bits", self.bits, "must be at most 32"));
        }
        if self.bits > 0 {
            out.check(check::positive("range", self.range));
        }
        out.into_vec()
    }

    /// Quantisation step [command unit], 0 when ideal.
    #[must_use]
    pub fn lsb(&self) -> f64 {
        if self.bits == 0 {
            0.0
        } else {
            2.0 * self.range / (1u64 << self.bits) as f64
        }
    }

    /// The held output for a command `u`. A non-finite command gives 0 V (a real card cannot
    /// output NaN; the run is still flagged by the loop's divergence check).
    #[inline]
    #[must_use]
    pub fn output(&self, u: f64) -> f64 {
        if u.is_nan() {
            return 0.0;
        }
        let mut v = match self.limit {
            Some(l) => u.clamp(-l, l),
            None => u,
        };
        if self.bits > 0 {
            let lsb = self.lsb();
            let top = ((1u64 << (self.bits - 1)) as f64 - 1.0) * lsb;
            v = (v / lsb).round() * lsb;
            v = v.clamp(-self.range, top);
        }
        v
    }

    /// Whether the command `u` is at or beyond the limit.
    #[inline]
    #[must_use]
    pub fn saturates(&self, u: f64) -> bool {
        self.limit.is_some_and(|l| u.abs() >= l)
    }

    /// The largest magnitude the output can reach [command unit]: the limit, and for a
    /// quantising converter its range as well; `None` when neither bounds it.
    #[must_use]
    pub fn max_output(&self) -> Option<f64> {
        let range = (self.bits > 0).then_some(self.range);
        match (self.limit, range) {
            (Some(l), Some(r)) => Some(l.min(r)),
            (l, r) => l.or(r),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_and_quantises() {
        let d = DacParams::PAPER;
        assert_eq!(d.output(12.0), 10.0 - d.lsb());
        assert_eq!(d.output(-12.0), -10.0);
        let lsb: f64 = 20.0 / 65536.0;
        assert!((d.output(1.0) - (1.0 / lsb).round() * lsb).abs() < 1e-15);
        assert!((d.output(1.0) - 1.0).abs() <= lsb / 2.0);
        assert_eq!(DacParams::IDEAL_10V.output(3.3), 3.3);
        assert_eq!(d.output(f64::NAN), 0.0);
        assert!(d.saturates(10.0) && !d.saturates(9.99));
    }

    #[test]
    fn the_largest_output_is_the_limit_or_the_range() {
        assert_eq!(DacParams::PAPER.max_output(), Some(10.0));
        let narrow = DacParams {
            limit: Some(12.0),
            bits: 12,
            range: 5.0,
        };
        assert_eq!(narrow.max_output(), Some(5.0));
        assert_eq!(narrow.output(12.0), 5.0 - narrow.lsb());
        assert_eq!(narrow.output(-12.0), -5.0);
        let ideal = DacParams {
            limit: None,
            bits: 0,
            range: 10.0,
        };
        assert_eq!(ideal.max_output(), None);
        assert_eq!(DacParams::IDEAL_10V.max_output(), Some(10.0));
    }
}
