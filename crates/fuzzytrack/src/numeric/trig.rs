//! `sin` and `cos` that inline: the argument reduction and the kernels of fdlibm (Sun
//! Microsystems 1993, as kept in FreeBSD's `msun` and musl: `e_rem_pio2.c`, `k_sin.c`,
//! `k_cos.c`), in plain `f64` arithmetic.
//!
//! ```text
//! x = n π/2 + y,  |y| <= π/4 (y carried as a head and a tail, y0 + y1)
//! sin x, cos x = ±sin y, ±cos y by the quadrant n mod 4
//! sin y ≈ y + S1 y³ + ... + S6 y¹³,   cos y ≈ 1 - y²/2 + C1 y⁴ + ... + C6 y¹⁴
//! ```
//!
//! The polynomials are fdlibm's minimax fits, each within 2^-58 of the function on
//! `[-π/4, π/4]`; the reduction subtracts `n π/2` in up to three rounds of 33-bit pieces of π/2
//! (exact products for `|n| < 2^20`) and keeps the rounding error as the tail. fdlibm states
//! an error below 1 ulp for both; the tests here find at most 1 ulp against the C library over
//! 10^7 arguments and match 40-digit values at chosen points. Beyond `|x| = 2^19 π`, and for
//! infinities and NaN, the C library answers (joint angles never get there).

use super::lanes::{Mask, Real};

/// `(sin x, cos x)`, each within 1 ulp of the exact value (see the module doc). Does not
/// allocate; inlines into the caller.
#[inline]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    sin_cos_lanes(x)
}

/// [`sin_cos`] of each lane of `x`, the same bits per lane (see [`super::lanes`]).
#[inline(always)]
#[must_use]
pub fn sin_cos_lanes<T: Real>(x: T) -> (T, T) {
    let (reduced, odd, high) = reduce(x);
    let (s, c) = (
        kernel_sin(reduced.y0, reduced.y1),
        kernel_cos(reduced.y0, reduced.y1),
    );
    // Quadrant n mod 4: 0 (s, c), 1 (c, -s), 2 (-s, -c), 3 (-c, s).
    let (a, b) = (T::select(odd, c, s), T::select(odd, s, c));
    let out = (T::select(high, -a, a), T::select(odd ^ high, -b, b));
    if reduced.outside.any() {
        (
            T::map_where(reduced.outside, x, f64::sin, out.0),
            T::map_where(reduced.outside, x, f64::cos, out.1),
        )
    } else {
        out
    }
}

/// `sin x`: the first half of [`sin_cos`], the same bits.
#[inline]
#[must_use]
pub fn sin(x: f64) -> f64 {
    let (r, odd, high) = reduce(x);
    if r.outside {
        return x.sin();
    }
    match (odd, high) {
        (false, false) => kernel_sin(r.y0, r.y1),
        (true, false) => kernel_cos(r.y0, r.y1),
        (false, true) => -kernel_sin(r.y0, r.y1),
        (true, true) => -kernel_cos(r.y0, r.y1),
    }
}

/// `cos x`: the second half of [`sin_cos`], the same bits.
#[inline]
#[must_use]
pub fn cos(x: f64) -> f64 {
    let (r, odd, high) = reduce(x);
    if r.outside {
        return x.cos();
    }
    match (odd, high) {
        (false, false) => kernel_cos(r.y0, r.y1),
        (true, false) => -kernel_sin(r.y0, r.y1),
        (false, true) => -kernel_cos(r.y0, r.y1),
        (true, true) => kernel_sin(r.y0, r.y1),
    }
}

/// A reduced argument: `x = n π/2 + y0 + y1`, or `outside` the range of [`reduce`].
#[derive(Clone, Copy)]
struct Reduced<T: Real> {
    y0: T,
    y1: T,
    outside: T::Mask,
}

/// `x = n π/2 + y0 + y1` with `|y0 + y1| <= π/4` (fdlibm's `__ieee754_rem_pio2`, medium
/// range), with `n & 1` and `n & 2` as masks; `outside` for `|x| >= 2^19 π` and NaN.
///
/// fdlibm branches on `|x| <= π/4` (then `n = 0`, `y0 = x`, `y1 = 0`) and, when `x` is close
/// to a multiple of π/2, on the cancellation of `r - w`, measured by the exponent of `y0`
/// falling more than 16 (49) below that of `x`: a second (third) round of subtraction. Here
/// each round is computed where some lane needs it and selected per lane, which is the same
/// arithmetic per lane. The exponent test is the equivalent `|y0| < 2^(e(x) - 16)`.
#[inline(always)]
fn reduce<T: Real>(x: T) -> (Reduced<T>, T::Mask, T::Mask) {
    /// `2/π`.
    const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
    /// π/2 in pieces: the first 33 bits, the next 33 and the next 33, each with the rest
    /// (`PIO2_kT = π/2 - (PIO2_1 + ... + PIO2_k)`).
    const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
    const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
    const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
    const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
    const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
    /// `1.5 · 2^52`: adding it rounds to an integer.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let c = T::splat;
    let ax = x.abs();
    let small = ax.le(c(std::f64::consts::FRAC_PI_4));
    // 2^19 π ≈ 1 647 099.3.
    let outside = ax.is_nan() | ax.ge(c(1_647_099.0));
    let nd = x * c(INV_PIO2) + c(ROUND);
    let n = nd - c(ROUND);
    let (odd, high) = nd.low_bits();
    let mut r = x - n * c(PIO2_1); // exact
    let mut w = n * c(PIO2_1T);
    let mut y0 = r - w;
    // When x is close to a multiple of π/2, r - w cancels: subtract the next pieces.
    let power = x.exponent_part();
    let second = y0.abs().lt(power * c(2f64.powi(-16))) & !small;
    if second.any() {
        let t = r;
        let w2 = n * c(PIO2_2);
        let r2 = t - w2;
        let w2 = n * c(PIO2_2T) - ((t - r2) - w2);
        let y2 = r2 - w2;
        let third = y2.abs().lt(power * c(2f64.powi(-49))) & second;
        let (r2, w2, y2) = if third.any() {
            let t = r2;
            let w3 = n * c(PIO2_3);
            let r3 = t - w3;
            let w3 = n * c(PIO2_3T) - ((t - r3) - w3);
            let y3 = r3 - w3;
            (
                T::select(third, r3, r2),
                T::select(third, w3, w2),
                T::select(third, y3, y2),
            )
        } else {
            (r2, w2, y2)
        };
        r = T::select(second, r2, r);
        w = T::select(second, w2, w);
        y0 = T::select(second, y2, y0);
    }
    let y1 = (r - y0) - w;
    let no = !small;
    (
        Reduced {
            y0: T::select(small, x, y0),
            y1: T::select(small, c(0.0), y1),
            outside: outside & no,
        },
        odd & no,
        high & no,
    )
}

/// `sin(y0 + y1)` for `|y0 + y1| <= π/4`, `y1` the tail (fdlibm's `__kernel_sin`).
#[inline(always)]
fn kernel_sin<T: Real>(x: T, y: T) -> T {
    const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
    const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
    const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
    const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
    const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
    const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
    let c = T::splat;
    let z = x * x;
    let w = z * z;
    let r = c(S2) + z * (c(S3) + z * c(S4)) + z * w * (c(S5) + z * c(S6));
    let v = z * x;
    let no_tail = y.eq(c(0.0));
    let s = T::select(
        no_tail,
        x + v * (c(S1) + z * r),
        x - ((z * (c(0.5) * y - v * r) - y) - v * c(S1)),
    );
    // |x| < 2^-27 without a tail: sin x = x to the bit (and -0 stays -0).
    T::select(no_tail & x.abs().lt(c(7.450_580_596_923_828e-9)), x, s)
}

/// `cos(y0 + y1)` for `|y0 + y1| <= π/4`, `y1` the tail (fdlibm's `__kernel_cos`).
#[inline(always)]
fn kernel_cos<T: Real>(x: T, y: T) -> T {
    const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
    const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
    const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
    const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
    const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
    const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);
    let c = T::splat;
    let one = c(1.0);
    let z = x * x;
    let w = z * z;
    let r = z * (c(C1) + z * (c(C2) + z * c(C3))) + w * w * (c(C4) + z * (c(C5) + z * c(C6)));
    let hz = c(0.5) * z;
    let w = one - hz;
    w + (((one - w) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite values, across zero too.
    fn ulps(a: f64, b: f64) -> u64 {
        fn ordered(x: f64) -> i64 {
            let i = x.to_bits() as i64;
            if i < 0 { i64::MIN - i } else { i }
        }
        ordered(a).abs_diff(ordered(b))
    }

    /// The worst distance from the C library's `sin` and `cos` over `xs`, and that
    /// `sin`, `cos` and `sin_cos` give the same bits.
    fn worst_against_libm(xs: impl Iterator<Item = f64>) -> u64 {
        let mut worst = 0;
        for x in xs {
            let (s, c) = sin_cos(x);
            assert_eq!(s.to_bits(), sin(x).to_bits(), "sin({x:e})");
            assert_eq!(c.to_bits(), cos(x).to_bits(), "cos({x:e})");
            worst = worst.max(ulps(s, x.sin())).max(ulps(c, x.cos()));
        }
        worst
    }

    #[test]
    fn within_1_ulp_of_the_c_library_over_joint_angles() {
        // The C library's sin and cos are within about 0.5 ulp (glibc: correctly rounded in
        // almost every case), so 1 ulp of difference here means fdlibm's bound (< 1 ulp).
        let steps = 10_000_000;
        let joint = (0..=steps).map(|i| -20.0 + 40.0 * f64::from(i) / f64::from(steps));
        assert!(worst_against_libm(joint) <= 1);
        // Tiny angles, where sin x = x and cos x = 1 - x²/2 to the bit.
        let tiny = (0..=200_000).map(|i| 1e-12 * f64::from(i - 100_000));
        assert!(worst_against_libm(tiny) <= 1);
    }

    #[test]
    fn within_1_ulp_up_to_the_end_of_the_fast_range() {
        let steps = 2_000_000;
        let wide = (0..=steps).map(|i| -1.6e6 + 3.2e6 * f64::from(i) / f64::from(steps));
        assert!(worst_against_libm(wide) <= 1);
        // Next to multiples of π/2, where the reduction cancels (its second and third round).
        let near = (1..=20_000).flat_map(|k| {
            let m = f64::from(k) * std::f64::consts::FRAC_PI_2;
            [m, -m, m.next_up(), m.next_down(), m * 1e3, m * 64.0]
        });
        assert!(worst_against_libm(near) <= 1);
    }

    #[test]
    fn forty_digit_values() {
        // From `bc -l` (GNU bc, scale=45, cut to 40 digits): s(x) and c(x); every x here is
        // a double exactly.
        let cases: [(f64, &str, &str); 6] = [
            (
                1.0,
                "0.8414709848078965066525023216302989996226",
                "0.5403023058681397174009366074429766037323",
            ),
            (
                0.5,
                "0.4794255386042030002732879352155713880818",
                "0.8775825618903727161162815826038296519916",
            ),
            (
                -2.0,
                "-0.9092974268256816953960198659117448427023",
                "-0.4161468365471423869975682295007621897660",
            ),
            (
                10.0,
                "-0.5440211108893698134047476618513772816836",
                "-0.8390715290764524522588639478240648345199",
            ),
            (
                100.0,
                "-0.5063656411097587936565576104597854320650",
                "0.8623188722876839341019385139508425355101",
            ),
            (
                0.25,
                "0.2474039592545229295968487048493891958934",
                "0.9689124217106447841445954494941891998041",
            ),
        ];
        for (x, s, c) in cases {
            let (s_want, c_want): (f64, f64) = (s.parse().unwrap(), c.parse().unwrap());
            let (s_got, c_got) = sin_cos(x);
            assert!(ulps(s_got, s_want) <= 1, "sin({x}) = {s_got:e}, want {s}");
            assert!(ulps(c_got, c_want) <= 1, "cos({x}) = {c_got:e}, want {c}");
        }
        // sin of the double nearest π, 3.141592653589793115997963468544185161590576171875
        // (bc: 1.22464679914735317722606593227e-16; it is π minus that double).
        let s_pi = sin(std::f64::consts::PI);
        let want: f64 = "1.22464679914735317722606593227e-16".parse().unwrap();
        assert!(ulps(s_pi, want) <= 1, "{s_pi:e}");
    }

    #[test]
    fn special_values() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(sin(1e-300), 1e-300);
        assert_eq!(cos(1e-300), 1.0);
        assert!(sin(f64::NAN).is_nan() && cos(f64::NAN).is_nan());
        assert!(sin(f64::INFINITY).is_nan() && cos(f64::NEG_INFINITY).is_nan());
        // Either side of the switch to the C library.
        for x in [1_647_098.9, 1_647_099.0, 1e7, -1e7, 1e300] {
            let (s, c) = sin_cos(x);
            assert!(ulps(s, x.sin()) <= 1 && ulps(c, x.cos()) <= 1, "{x}");
        }
        // Symmetry: sin is odd, cos even, to the bit.
        for i in 1..10_000 {
            let x = f64::from(i) * 0.001_37;
            assert_eq!(sin(-x), -sin(x));
            assert_eq!(cos(-x), cos(x));
        }
    }
}
