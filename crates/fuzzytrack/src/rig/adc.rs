//! Analogue-to-digital converter reading a sensor voltage.
//!
//! ```text
//! v_in   = (1 + g_err) v + v_off + n,     n ~ N(0, sigma²) seeded         [V]
//! code   = clamp(round(v_in / lsb), -2^(bits-1), 2^(bits-1) - 1),  lsb = 2 range / 2^bits
//! v_read = lsb code
//! ```
//!
//! `code` is the converter's raw reading (signed: two's complement, or an offset-binary
//! card's sample minus `2^(bits-1)`); [`AdcParams::code`] and [`AdcParams::volts`] are the
//! two halves of [`AdcParams::read`], for a plant that reports raw counts
//! (`docs/protocol.md`).
//!
//! The paper's card (PCI-DAS6014) has 16 bits on ±10 V (`lsb = 0.305 mV`, about 0.0093° with
//! the 0.033 V/° potentiometer) and an absolute accuracy of 8.984 mV at that range: the
//! scenario's offset and gain error place the simulated card inside that bound.

use crate::error::{Broken, ParamError, check, first};

/// ADC parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdcParams {
    /// Resolution [bits] over `±range`; 0 for an ideal (unquantised) converter.
    pub bits: u32,
    /// Half span [V].
    pub range: f64,
    /// Offset error `v_off` [V].
    pub offset: f64,
    /// Gain error `g_err` [-] (0.001 is 0.1 %).
    pub gain_error: f64,
    /// Standard deviation of the input noise `sigma` [V]; 0 for none.
    pub noise_rms: f64,
}

impl AdcParams {
    /// An ideal converter: no quantisation, offset, gain error or noise.
    pub const IDEAL: Self = Self {
        bits: 0,
        range: 10.0,
        offset: 0.0,
        gain_error: 0.0,
        noise_rms: 0.0,
    };

    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming the parameter: the first of [`AdcParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        if self.bits > 32 {
            out.push(ParamError::new("bits", self.bits, "must be at most 32"));
        }
        let range = out.check(check::positive("range_volts", self.range));
        let offset = out.check(check::finite("offset_volts", self.offset));
        out.check(check::in_range("gain_error", self.gain_error, -0.5, 0.5));
        out.check(check::non_negative("noise_rms_volts", self.noise_rms));
        if let (Some(range), Some(offset)) = (range, offset)
            && offset.abs() >= range
        {
            out.push(ParamError::new(
                "offset_volts",
                offset,
                format!("must be smaller than the range ({range} V)"),
            ));
        }
        out.into_vec()
    }

    /// Quantisation step [V], 0 when ideal.
    #[must_use]
    pub fn lsb(&self) -> f64 {
        if self.bits == 0 {
            0.0
        } else {
            2.0 * self.range / (1u64 << self.bits) as f64
        }
    }

    /// The raw reading of input voltage `v` with the noise sample `noise` [V] (already
    /// scaled by `noise_rms`): an integer in `[-2^(bits-1), 2^(bits-1) - 1]`, held in an
    /// `f64` (exact for any resolution up to 32 bits); `None` for an ideal converter.
    #[inline]
    #[must_use]
    pub fn code(&self, v: f64, noise: f64) -> Option<f64> {
        if self.bits == 0 {
            return None;
        }
        let half = (1u64 << (self.bits - 1)) as f64;
        Some(
            (self.input(v, noise) / self.lsb())
                .round()
                .clamp(-half, half - 1.0),
        )
    }

    /// The voltage [V] the software reads from the raw reading `code`.
    #[inline]
    #[must_use]
    pub fn volts(&self, code: f64) -> f64 {
        code * self.lsb()
    }

    /// The reading [V] of input voltage `v` with the noise sample `noise` [V] (already scaled
    /// by `noise_rms`): [`volts`](Self::volts) of [`code`](Self::code), or for an ideal
    /// converter the input clipped to the range.
    #[inline]
    #[must_use]
    pub fn read(&self, v: f64, noise: f64) -> f64 {
        match self.code(v, noise) {
            Some(code) => self.volts(code),
            None => self.input(v, noise).clamp(-self.range, self.range),
        }
    }

    /// The voltage at the converter's input: `(1 + g_err) v + v_off + n` [V].
    #[inline]
    fn input(&self, v: f64, noise: f64) -> f64 {
        (1.0 + self.gain_error) * v + self.offset + noise
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_bit_reading() {
        let a = AdcParams {
            bits: 16,
            ..AdcParams::IDEAL
        };
        let lsb = 20.0 / 65536.0;
        assert_eq!(a.lsb(), lsb);
        assert_eq!(a.read(0.0, 0.0), 0.0);
        assert_eq!(a.read(0.6 * lsb, 0.0), lsb);
        assert_eq!(a.read(0.4 * lsb, 0.0), 0.0);
        assert_eq!(a.read(11.0, 0.0), 10.0 - lsb);
        assert_eq!(a.read(-11.0, 0.0), -10.0);
        let off = AdcParams {
            offset: 3.0 * lsb,
            ..a
        };
        assert_eq!(off.read(0.0, 0.0), 3.0 * lsb);
        // The raw codes: signed, one per lsb, at the ends -32768 and 32767.
        assert_eq!(a.code(0.6 * lsb, 0.0), Some(1.0));
        assert_eq!(a.code(-2.6 * lsb, 0.0), Some(-3.0));
        assert_eq!(a.code(11.0, 0.0), Some(32767.0));
        assert_eq!(a.code(-11.0, 0.0), Some(-32768.0));
        assert_eq!(a.volts(-3.0), -3.0 * lsb);
        assert_eq!(AdcParams::IDEAL.code(1.0, 0.0), None);
    }
}
