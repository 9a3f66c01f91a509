//! Zero-phase low-pass filtering and differentiation of sampled signals, for the velocities
//! and accelerations of the inertial least squares.
//!
//! A Butterworth low-pass of order `N` and cut-off `f_c` [Hz] at sampling rate `f_s` [Hz] is
//! designed by the bilinear transform with pre-warping, `w = tan(π f_c / f_s)`, as second-order
//! sections (one first-order section for odd `N`): for `k = 0 .. N/2 - 1`, with
//! `θ_k = π (2k + 1) / (2N)`,
//!
//! ```text
//! H_k(z) = w² (1 + z⁻¹)² / ((1 + 2 w sin θ_k + w²) + (2 w² - 2) z⁻¹ + (1 - 2 w sin θ_k + w²) z⁻²)
//! ```
//!
//! [`filtfilt`] runs it forwards and then backwards (Gustafsson's forward-backward filter, as
//! MATLAB's and SciPy's `filtfilt`): no phase lag, magnitude `|H|² = 1 / (1 + (f / f_c)^2N)`,
//! half power at the cut-off. The signal is extended at both ends by odd reflection over three
//! time constants of the filter (`3 f_s / f_c` samples, at most the signal's length) and each
//! section starts in the steady state of the first extended sample, so the ends carry no
//! start-up transient. [`derivatives`] then takes central differences of the filtered
//! signal (second-order accurate; one-sided at the two end samples).
//!
//! The cut-off should sit well above the bandwidth of the excitation (5 to 10 times its
//! highest harmonic, Gautier 1997) and below the noise: differentiating twice multiplies noise
//! at frequency `f` by `(2π f)²`.

use nalgebra::Complex;

use crate::error::{ParamError, check};

/// A cascade of second-order sections `(b0, b1, b2, a1, a2)` (with `a0 = 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    sections: Vec<[f64; 5]>,
    /// Cut-off [Hz].
    pub cutoff: f64,
    /// Sampling rate [Hz].
    pub rate: f64,
    /// Order.
    pub order: usize,
}

impl Butterworth {
    /// A low-pass of `order` (1 to 12) with cut-off `cutoff` [Hz] for signals sampled at
    /// `rate` [Hz].
    ///
    /// # Errors
    /// A [`ParamError`] (`cutoff_hz`, `order`) for a cut-off that is not positive or not below
    /// the Nyquist frequency, or an order outside 1 to 12.
    pub fn low_pass(order: usize, cutoff: f64, rate: f64) -> Result<Self, ParamError> {
        check::positive("sampling_rate", rate)?;
        check::positive("cutoff_hz", cutoff)?;
        if cutoff >= 0.5 * rate {
            return Err(ParamError::new(
                "cutoff_hz",
                cutoff,
                format!("must be below the Nyquist frequency {} Hz", 0.5 * rate),
            ));
        }
        if !(1..=12).contains(&order) {
            return Err(ParamError::new("order", order, "must be 1 to 12"));
        }
        let w = (std::f64::consts::PI * cutoff / rate).tan();
        let w2 = w * w;
        let mut sections = Vec::new();
        for k in 0..order / 2 {
            let theta = std::f64::consts::PI * (2 * k + 1) as f64 / (2 * order) as f64;
            let s = 2.0 * w * theta.sin();
            let a0 = 1.0 + s + w2;
            sections.push([
                w2 / a0,
                2.0 * w2 / a0,
                w2 / a0,
                (2.0 * w2 - 2.0) / a0,
                (1.0 - s + w2) / a0,
            ]);
        }
        if order % 2 == 1 {
            // (1 + z⁻¹) w / ((1 + w) + (w - 1) z⁻¹)
            let a0 = 1.0 + w;
            sections.push([w / a0, w / a0, 0.0, (w - 1.0) / a0, 0.0]);
        }
        Ok(Self {
            sections,
            cutoff,
            rate,
            order,
        })
    }

    /// The magnitude of one pass at frequency `f` [Hz], from the sections.
    #[must_use]
    pub fn gain(&self, f: f64) -> f64 {
        // z⁻¹ on the unit circle.
        let z1 = Complex::from_polar(1.0, -2.0 * std::f64::consts::PI * f / self.rate);
        let z2 = z1 * z1;
        self.sections
            .iter()
            .map(|&[b0, b1, b2, a1, a2]| {
                ((z1 * b1 + z2 * b2 + b0) / (z1 * a1 + z2 * a2 + 1.0)).norm()
            })
            .product()
    }

    /// Filters `x` in place, forwards, each section starting in the steady state of `x[0]`.
    fn pass(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        for &[b0, b1, b2, a1, a2] in &self.sections {
            // Transposed direct form II in steady state for a constant input x0 (DC gain 1).
            let mut z2 = (b2 - a2) * x0;
            let mut z1 = (b1 - a1) * x0 + z2;
            for v in x.iter_mut() {
                let input = *v;
                let y = b0 * input + z1;
                z1 = b1 * input - a1 * y + z2;
                z2 = b2 * input - a2 * y;
                *v = y;
            }
        }
    }
}

/// `x` filtered forwards and backwards by `filter`: zero phase, magnitude `|H|²`.
#[must_use]
pub fn filtfilt(filter: &Butterworth, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let pad = ((3.0 * filter.rate / filter.cutoff).ceil() as usize).clamp(1, n - 1);
    // Odd reflection about the end points: 2 x[0] - x[pad..1], x, 2 x[n-1] - x[n-2..n-1-pad].
    let mut y = Vec::with_capacity(n + 2 * pad);
    y.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    y.extend_from_slice(x);
    y.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    filter.pass(&mut y);
    y.reverse();
    filter.pass(&mut y);
    y.reverse();
    y[pad..pad + n].to_vec()
}

/// First and second derivatives of a signal sampled every `dt` [s], by central differences
/// (one-sided at the ends).
#[must_use]
pub fn derivatives(x: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    if n < 3 {
        return (d1, d2);
    }
    for k in 1..n - 1 {
        d1[k] = (x[k + 1] - x[k - 1]) / (2.0 * dt);
        d2[k] = (x[k + 1] - 2.0 * x[k] + x[k - 1]) / (dt * dt);
    }
    d1[0] = (x[1] - x[0]) / dt;
    d1[n - 1] = (x[n - 1] - x[n - 2]) / dt;
    d2[0] = d2[1];
    d2[n - 1] = d2[n - 2];
    (d1, d2)
}
