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

/// `(sin x, cos x)`, each within 1 ulp of the exact value (see the module doc). Does not
/// allocate; inlines into the caller.
#[inline]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let Some((n, y0, y1)) = reduce(x) else {
        return x.sin_cos();
    };
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `sin x`: the first half of [`sin_cos`], the same bits.
#[inline]
#[must_use]
pub fn sin(x: f64) -> f64 {
    let Some((n, y0, y1)) = reduce(x) else {
        return x.sin();
    };
    match n & 3 {
        0 => kernel_sin(y0, y1),
        1 => kernel_cos(y0, y1),
        2 => -kernel_sin(y0, y1),
        _ => -kernel_cos(y0, y1),
    }
}

/// `cos x`: the second half of [`sin_cos`], the same bits.
#[inline]
#[must_use]
pub fn cos(x: f64) -> f64 {
    let Some((n, y0, y1)) = reduce(x) else {
        return x.cos();
    };
    match n & 3 {
        0 => kernel_cos(y0, y1),
        1 => -kernel_sin(y0, y1),
        2 => -kernel_cos(y0, y1),
        _ => kernel_sin(y0, y1),
    }
}

/// Biased exponent of `x`.
#[inline]
fn exponent(x: f64) -> i32 {
    ((x.to_bits() >> 52) & 0x7ff) as i32
}

/// `x = n π/2 + y0 + y1` with `|y0 + y1| <= π/4` (fdlibm's `__ieee754_rem_pio2`, medium
/// range), or `None` outside `|x| < 2^19 π` (and for NaN).
#[inline]
fn reduce(x: f64) -> Option<(i32, f64, f64)> {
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
    let ax = x.abs();
    if ax <= std::f64::consts::FRAC_PI_4 {
        return Some((0, x, 0.0));
    }
    if ax.is_nan() || ax >= 1_647_099.0 {
        // 2^19 π ≈ 1 647 099.3.
        return None;
    }
    let n = (x * INV_PIO2 + ROUND) - ROUND;
    let mut r = x - n * PIO2_1; // exact
    let mut w = n * PIO2_1T;
    let mut y0 = r - w;
    // When x is close to a multiple of π/2, r - w cancels: subtract the next pieces.
    let e = exponent(x);
    if e - exponent(y0) > 16 {
        let t = r;
        w = n * PIO2_2;
        r = t - w;
        w = n * PIO2_2T - ((t - r) - w);
        y0 = r - w;
        if e - exponent(y0) > 49 {
            let t = r;
            w = n * PIO2_3;
            r = t - w;
            w = n * PIO2_3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    Some((n as i32, y0, y1))
}

/// `sin(y0 + y1)` for `|y0 + y1| <= π/4`, `y1` the tail (fdlibm's `__kernel_sin`).
#[inline]
fn kernel_sin(x: f64, y: f64) -> f64 {
    const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
    const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
    const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
    const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
    const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
    const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
    if y == 0.0 && x.abs() < 7.450_580_596_923_828e-9 {
        // |x| < 2^-27: sin x = x to the bit (and -0 stays -0).
        return x;
    }
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    if y == 0.0 {
        x + v * (S1 + z * r)
    } else {
        x - ((z * (0.5 * y - v * r) - y) - v * S1)
    }
}

/// `cos(y0 + y1)` for `|y0 + y1| <= π/4`, `y1` the tail (fdlibm's `__kernel_cos`).
#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
    const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
    const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
    const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
    const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
    const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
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
