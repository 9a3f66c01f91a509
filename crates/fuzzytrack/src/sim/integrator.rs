//! Fixed-step explicit integrators for the plant between two control samples.
//!
//! The drive output is held constant over a control period (zero-order hold), so the plant is
//! an autonomous ODE `dx/dt = f(x)` on the period, integrated in `substeps` equal steps of
//! `h = T / substeps`:
//!
//! ```text
//! Euler (order 1):  x+ = x + h k1
//! Heun  (order 2):  x+ = x + h/2 (k1 + k2),            k2 = f(x + h k1)
//! RK4   (order 4):  x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//!                   k2 = f(x + h/2 k1), k3 = f(x + h/2 k2), k4 = f(x + h k3)
//! ```

use crate::numeric::Real;

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Explicit Euler, order 1.
    Euler,
    /// Heun's method (explicit trapezoid), order 2.
    Heun,
    /// Classic Runge-Kutta, order 4.
    #[default]
    Rk4,
}

impl Integrator {
    /// Order of accuracy.
    #[must_use]
    pub fn order(self) -> u32 {
        match self {
            Self::Euler => 1,
            Self::Heun => 2,
            Self::Rk4 => 4,
        }
    }
}

/// Stage buffers of the integrators, preallocated for a state of fixed length.
#[derive(Debug, Clone)]
pub struct IntegratorWorkspace {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl IntegratorWorkspace {
    /// Buffers for a state of `len` values.
    #[must_use]
    pub fn new(len: usize) -> Self {
        Self {
            k1: vec![0.0; len],
            k2: vec![0.0; len],
            k3: vec![0.0; len],
            k4: vec![0.0; len],
            tmp: vec![0.0; len],
        }
    }

    /// Advances `x` by one step of length `h` with `f(x, dx)`. Does not allocate.
    ///
    /// # Errors
    /// The first error `f` returns; `x` is then left unchanged.
    #[inline]
    pub fn step<E>(
        &mut self,
        method: Integrator,
        h: f64,
        x: &mut [f64],
        f: &mut impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        let Self {
            k1,
            k2,
            k3,
            k4,
            tmp,
        } = self;
        f(x, k1)?;
        match method {
            Integrator::Euler => {
                for (xi, k) in x.iter_mut().zip(k1.iter()) {
                    *xi += h * k;
                }
            }
            Integrator::Heun => {
                axpy(tmp, x, h, k1);
                f(tmp, k2)?;
                for i in 0..x.len() {
                    x[i] += 0.5 * h * (k1[i] + k2[i]);
                }
            }
            Integrator::Rk4 => {
                axpy(tmp, x, 0.5 * h, k1);
                f(tmp, k2)?;
                axpy(tmp, x, 0.5 * h, k2);
                f(tmp, k3)?;
                axpy(tmp, x, h, k3);
                f(tmp, k4)?;
                let h6 = h / 6.0;
                for i in 0..x.len() {
                    x[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                }
            }
        }
        Ok(())
    }
}

/// One classic RK4 step of length `h` on a fixed-size state: the arithmetic of
/// [`IntegratorWorkspace::step`] with [`Integrator::Rk4`], operation for operation (the same
/// bits), on arrays the compiler keeps in registers; of one plant (`T = f64`) or of several
/// in lanes (see [`crate::numeric::lanes`]). Does not allocate.
///
/// # Errors
/// The first error `f` returns; `x` is then left unchanged.
#[inline(always)]
pub fn rk4_step<T: Real, const N: usize, E>(
    h: T,
    x: &mut [T; N],
    mut f: impl FnMut(&[T; N], &mut [T; N]) -> Result<(), E>,
) -> Result<(), E> {
    let c = T::splat;
    let (mut k1, mut k2, mut k3, mut k4) = ([c(0.0); N], [c(0.0); N], [c(0.0); N], [c(0.0); N]);
    f(x, &mut k1)?;
    f(&axpy_array(x, c(0.5) * h, &k1), &mut k2)?;
    f(&axpy_array(x, c(0.5) * h, &k2), &mut k3)?;
    f(&axpy_array(x, h, &k3), &mut k4)?;
    let h6 = h / c(6.0);
    for i in 0..N {
        x[i] = x[i] + h6 * (k1[i] + c(2.0) * (k2[i] + k3[i]) + k4[i]);
    }
    Ok(())
}

/// `x + a k`. A function that always inlines, with a loop: a closure or `array::from_fn`
/// would not inline into the callers compiled for AVX2 (`hardware::twin_lanes`), and then
/// neither would its lanes' arithmetic.
#[inline(always)]
fn axpy_array<T: Real, const N: usize>(x: &[T; N], a: T, k: &[T; N]) -> [T; N] {
    let mut out = *x;
    for i in 0..N {
        out[i] = x[i] + a * k[i];
    }
    out
}

/// `out = x + a k`.
#[inline]
fn axpy(out: &mut [f64], x: &[f64], a: f64, k: &[f64]) {
    for ((o, xi), ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + a * ki;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Global error at t = 1 of `x' = -x + sin(5 x)`-free test problem `x'' = -x` (harmonic
    /// oscillator), exact solution `cos t`.
    fn error(method: Integrator, steps: usize) -> f64 {
        let mut ws = IntegratorWorkspace::new(2);
        let mut x = [1.0, 0.0];
        let h = 1.0 / steps as f64;
        for _ in 0..steps {
            ws.step::<()>(method, h, &mut x, &mut |x, dx| {
                dx[0] = x[1];
                dx[1] = -x[0];
                Ok(())
            })
            .unwrap();
        }
        ((x[0] - 1f64.cos()).powi(2) + (x[1] + 1f64.sin()).powi(2)).sqrt()
    }

    #[test]
    fn step_halving_shows_each_method_order() {
        for m in [Integrator::Euler, Integrator::Heun, Integrator::Rk4] {
            let ratio = error(m, 40) / error(m, 80);
            let observed = ratio.log2();
            assert!(
                (observed - f64::from(m.order())).abs() < 0.1,
                "{m:?}: observed order {observed}"
            );
        }
    }
}
