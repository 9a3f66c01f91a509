//! Small numerical kernels of the hot path, each with a stated and tested error bound.
//!
//! - [`exp`]: `e^x` within 1.5 ulp of the exact value (the C library's is within 0.52 ulp),
//!   at about a third of its cost, because it can be inlined: a 64-entry table and a degree-5
//!   polynomial (Tang's method).
//! - [`tanh`]: from one [`exp`], absolute error below 4e-16.
//! - [`sin_cos`], [`sin`], [`cos`]: fdlibm's argument reduction and kernels, within 1 ulp of
//!   the exact value ([`trig`]).
//!
//! Each is written once over [`Real`] ([`lanes`]): for one `f64`, or for four lanes at a time
//! in AVX2 (the study's four-trial lockstep), each lane the scalar result to the bit.
//!
//! The controllers' `tanh`, the rig's friction (Stribeck and `tanh`) and the two-link arm's
//! trigonometry go through these. They are plain `f64` arithmetic without fused
//! multiply-adds, so they give the same bits on every x86-64 machine, whatever its C library.

pub mod lanes;
mod trig;

pub use lanes::{Mask, Real};
pub use trig::{cos, sin, sin_cos, sin_cos_lanes};

/// `e^x`, within 1.5 ulp of the exact value for every `x` (tested against the C library over
/// 10^7 arguments), with `e^0 = 1` exactly.
///
/// Method (Tang 1989): `x = (64 e + j) ln2/64 + r` with `|r| <= ln2/128`, so that
///
/// ```text
/// e^x = 2^e · 2^(j/64) · e^r,   e^r = 1 + r + r²/2 + r³/6 + r⁴/24 + r⁵/120 + O(r⁶)
/// ```
///
/// `2^(j/64)` comes from a table of correctly rounded values (error 0.5 ulp), the Taylor
/// polynomial is accurate to `r⁶/720 < 3.5e-17` relative, and `ln2/64` is split in two parts so
/// that the reduction is exact up to 2^-66. Outside `|x| < 708`, where the result would
/// overflow, underflow to a subnormal or be NaN, it returns the C library's `exp` (the
/// controllers and the rig hardly ever get there).
#[inline]
#[must_use]
pub fn exp(x: f64) -> f64 {
    exp_lanes(x)
}

/// [`exp`] of each lane of `x`, the same bits per lane (see [`lanes`]).
#[inline(always)]
#[must_use]
pub fn exp_lanes<T: Real>(x: T) -> T {
    /// `64 / ln 2`.
    const INV_STEP: f64 = 92.332_482_616_893_66;
    /// `ln2 / 64`, the high part with 17 zero low bits (so that `k · STEP_HI` is exact for
    /// `|k| < 2^17`), and the rest.
    const STEP_HI: f64 = 0.010_830_424_696_223_417;
    const STEP_LO: f64 = 2.572_804_622_327_669e-14;
    /// `1.5 · 2^52`: adding it rounds to an integer, which then sits in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let c = T::splat;
    let outside = x.is_nan() | x.abs().ge(c(708.0));
    let kd = x * c(INV_STEP) + c(ROUND); // round(x 64 / ln2) = k, |k| < 2^17
    // 2^e 2^(j/64) with k = 64 e + j: add e to the table entry's exponent (normal: |e| < 1022).
    let scale = kd.exp_scale(&EXP2_J64);
    let kd = kd - c(ROUND);
    let r = (x - kd * c(STEP_HI)) - kd * c(STEP_LO);
    let p = r + r * r * (c(0.5) + r * (c(1.0 / 6.0) + r * (c(1.0 / 24.0) + r * c(1.0 / 120.0))));
    let y = scale + scale * p;
    if outside.any() {
        T::map_where(outside, x, f64::exp, y)
    } else {
        y
    }
}

/// `2^(j/64)` for `j = 0..64`, correctly rounded (from 80-digit decimal arithmetic).
#[allow(clippy::unreadable_literal, clippy::excessive_precision)]
const EXP2_J64: [f64; 64] = [
    1.0,
    1.0108892860517005,
    1.0218971486541166,
    1.0330248790212284,
    1.0442737824274138,
    1.0556451783605572,
    1.0671404006768237,
    1.0787607977571199,
    1.0905077326652577,
    1.102382583307841,
    1.1143867425958924,
    1.1265216186082418,
    1.1387886347566916,
    1.1511892299529827,
    1.1637248587775775,
    1.1763969916502812,
    1.189207115002721,
    1.202156731452703,
    1.215247359980469,
    1.22848053610687,
    1.241857812073484,
    1.255380757024691,
    1.2690509571917332,
    1.2828700160787783,
    1.2968395546510096,
    1.3109612115247644,
    1.3252366431597413,
    1.339667524053303,
    1.3542555469368927,
    1.3690024229745905,
    1.383909881963832,
    1.3989796725383112,
    std::f64::consts::SQRT_2,
    1.42961333839197,
    1.4451808069770467,
    1.460917794180647,
    1.4768261459394993,
    1.4929077282912648,
    1.5091644275934228,
    1.5255981507445384,
    1.5422108254079407,
    1.559004400237837,
    1.5759808451078865,
    1.593142151342267,
    1.6104903319492543,
    1.6280274218573478,
    1.645755478153965,
    1.6636765803267364,
    1.681792830507429,
    1.7001063537185235,
    1.718619298122478,
    1.7373338352737062,
    1.7562521603732995,
    1.7753764925265212,
    1.7947090750031072,
    1.8142521755003989,
    1.8340080864093424,
    1.8539791250833855,
    1.8741676341103,
    1.8945759815869656,
    1.9152065613971474,
    1.9360617934922943,
    1.9571441241754002,
    1.978456026387951,
];

/// Hyperbolic tangent from one exponential:
///
/// ```text
/// tanh(x) = sgn(x) (1 - t) / (1 + t),   t = exp(-2 |x|)
/// ```
///
/// Exact at 0, saturates to ±1 without overflow, absolute error below 4e-16 (3.3e-16 seen
/// against the C library's `tanh` on a sweep of ±40; relative error grows like 1e-16 / |x| near
/// 0, where `1 - t` cancels); NaN stays NaN. About a third of the cost of the C library's
/// `tanh`, which goes through `expm1` and cannot be inlined.
#[inline]
#[must_use]
pub fn tanh(x: f64) -> f64 {
    tanh_lanes(x)
}

/// [`tanh`] of each lane of `x`, the same bits per lane.
#[inline(always)]
#[must_use]
pub fn tanh_lanes<T: Real>(x: T) -> T {
    let one = T::splat(1.0);
    let t = exp_lanes(T::splat(-2.0) * x.abs());
    ((one - t) / (one + t)).copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place, for finite positive values.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn the_table_holds_2_to_the_j_over_64() {
        for (j, &t) in EXP2_J64.iter().enumerate() {
            // exp2 of the C library is within 0.51 ulp: a correctly rounded entry is within 1.
            assert!(ulps(t, (j as f64 / 64.0).exp2()) <= 1, "entry {j}");
            if j < 32 {
                // 2^(j/64)² = 2^(2j/64): independent of exp2.
                let square = t * t;
                assert!(ulps(square, EXP2_J64[2 * j]) <= 2, "entry {j} squared");
            }
        }
        assert_eq!(EXP2_J64[0], 1.0);
    }

    #[test]
    fn exp_within_1_5_ulp_of_the_c_library() {
        // The C library is within 0.52 ulp of exact, so 2 ulp between the two bounds ours at
        // 1.5; the sweep reports the worst case seen.
        let mut worst = 0;
        let steps = 10_000_000;
        for i in 0..=steps {
            let x = -708.0 + 1416.0 * f64::from(i) / f64::from(steps);
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        // Dense near zero, where the controllers and friction live.
        for i in -1_000_000..=1_000_000 {
            let x = f64::from(i) * 4e-5;
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
    }

    #[test]
    fn exp_special_values() {
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
        assert_eq!(exp(1.0), std::f64::consts::E);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(800.0), f64::INFINITY);
        assert_eq!(exp(-800.0), 0.0);
        assert!(exp(f64::NAN).is_nan());
        // Each side of the switch to the C library.
        for x in [
            -708.0,
            -707.999_999_999,
            707.999_999_999,
            708.0,
            -745.0,
            709.7,
        ] {
            assert!(ulps(exp(x), x.exp()) <= 2, "{x}");
        }
        assert!(exp(-745.0) > 0.0 && exp(-745.0) < 1e-323);
    }

    /// The worst absolute difference from the C library's `tanh` on a sweep of ±40, and the
    /// values a tanh must get exactly.
    fn check_tanh(tanh: fn(f64) -> f64, bound: f64) {
        let mut worst: f64 = 0.0;
        let mut x = -40.0;
        while x <= 40.0 {
            worst = worst.max((tanh(x) - x.tanh()).abs());
            x += 0.000_731;
        }
        assert!(worst < bound, "worst absolute error {worst:e}");
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(1e300), 1.0);
        assert_eq!(tanh(-1e300), -1.0);
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert!(tanh(f64::NAN).is_nan());
        assert!((tanh(1e-9) - 1e-9).abs() < 3e-16);
    }

    #[test]
    fn tanh_agrees_with_std_tanh() {
        check_tanh(tanh, 4e-16);
    }
}
