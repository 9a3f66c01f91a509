//! Arithmetic written once for one value or for four at a time.
//!
//! The twin's hot kernels (`exp`, `tanh`, `sin_cos`, friction, the gear, the motor, the
//! two-link arm, the 2x2 solve, RK4) are generic over [`Real`]: a number type with IEEE
//! addition, subtraction, multiplication and division, comparisons that give a mask, and a
//! per-lane `select`. [`f64`] is one value; [`F64x4`] is four, in one AVX2 register. A lane
//! of `F64x4` goes through exactly the operations of the `f64` instance, in the same order
//! (a branch of the scalar code is a `select` between both sides, each computed as the scalar
//! code would), so each lane gives the scalar result to the bit. No fused multiply-add is
//! used anywhere: the results are the same on every x86-64.
//!
//! A few steps are not arithmetic and are written per type: the table lookup of `exp`
//! ([`Real::exp_scale`]), the quadrant of a reduced angle ([`Real::low_bits`]), the power of
//! two of a number ([`Real::exponent_part`]), and the fall-back to the C library for
//! arguments outside the kernels' range ([`Real::map_where`]).

use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// A per-lane truth value: `bool` for one lane.
pub trait Mask:
    Copy + BitAnd<Output = Self> + BitOr<Output = Self> + BitXor<Output = Self> + Not<Output = Self>
{
    /// Whether any lane is true.
    fn any(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

/// A number type for one or several lanes (see the module doc).
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The lanes' truth values.
    type Mask: Mask;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// `|x|` (clears the sign bit).
    fn abs(self) -> Self;
    /// `|self|` with the sign bit of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// `self > o` (false for NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `self < o` (false for NaN).
    fn lt(self, o: Self) -> Self::Mask;
    /// `self >= o` (false for NaN).
    fn ge(self, o: Self) -> Self::Mask;
    /// `self <= o` (false for NaN).
    fn le(self, o: Self) -> Self::Mask;
    /// `self == o` (false for NaN; `-0 == 0`).
    fn eq(self, o: Self) -> Self::Mask;
    /// Whether `self` is NaN.
    fn is_nan(self) -> Self::Mask;
    /// Per lane, `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Per lane, `f(x)` where `m`, else `other` (the kernels' fall-backs).
    fn map_where(m: Self::Mask, x: Self, f: fn(f64) -> f64, other: Self) -> Self;
    /// The power of two of `x`: its bits with the mantissa and the sign cleared (`2^e` for a
    /// normal `x` of exponent `e`).
    fn exponent_part(self) -> Self;
    /// The two lowest bits of the integer `n` that `self = n + 1.5 · 2^52` holds in its
    /// mantissa, as masks: `(n & 1 != 0, n & 2 != 0)`.
    fn low_bits(self) -> (Self::Mask, Self::Mask);
    /// `2^(k/64)` for the integer `k` that `self = k + 1.5 · 2^52` holds (`|k| < 2^31`), from
    /// `table[k & 63] = 2^((k & 63)/64)` with `k >> 6` added to its exponent (the caller keeps
    /// the result normal).
    fn exp_scale(self, table: &[f64; 64]) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    #[allow(clippy::float_cmp)] // the IEEE comparison is the point
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn map_where(m: bool, x: Self, f: fn(f64) -> f64, other: Self) -> Self {
        if m { fall_back(f, x) } else { other }
    }
    #[inline(always)]
    fn exponent_part(self) -> Self {
        f64::from_bits(self.to_bits() & 0x7FF0_0000_0000_0000)
    }
    #[inline(always)]
    fn low_bits(self) -> (bool, bool) {
        let n = self.to_bits();
        (n & 1 != 0, n & 2 != 0)
    }
    #[inline(always)]
    fn exp_scale(self, table: &[f64; 64]) -> Self {
        let k = self.to_bits() as i32;
        let entry = table[(k & 63) as usize].to_bits();
        f64::from_bits(entry.wrapping_add((i64::from(k >> 6) as u64) << 52))
    }
}

/// `f(x)` out of line. The C library's functions are LLVM intrinsics that it may compute
/// before the branch that needs them (they have no side effects), which would make every
/// scalar `exp` pay for the C library's too; a call to a function that is never inlined is
/// not moved.
#[cold]
#[inline(never)]
fn fall_back(f: fn(f64) -> f64, x: f64) -> f64 {
    f(x)
}

#[cfg(target_arch = "x86_64")]
pub use avx2::{F64x4, M64x4};

/// Four lanes in an AVX2 register.
///
/// Every method is `#[inline(always)]` and calls AVX/AVX2 instructions: values of these types
/// exist only inside functions compiled with `#[target_feature(enable = "avx2")]` and called
/// after checking that the processor has AVX2 ([`has_avx2`]), where the methods inline into
/// single instructions. The types cannot be built any other way than through their methods,
/// which are only called from such functions in this crate.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::{
        __m256d, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_UNORD_Q,
        _mm256_add_epi64, _mm256_add_pd, _mm256_and_pd, _mm256_and_si256, _mm256_andnot_pd,
        _mm256_blendv_pd, _mm256_castpd_si256, _mm256_castsi256_pd, _mm256_cmp_pd,
        _mm256_cmpeq_epi64, _mm256_div_pd, _mm256_i64gather_pd, _mm256_loadu_pd,
        _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd, _mm256_set1_epi64x, _mm256_set1_pd,
        _mm256_slli_epi64, _mm256_storeu_pd, _mm256_sub_epi64, _mm256_sub_pd, _mm256_xor_pd,
    };
    use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

    use super::{Mask, Real};

    /// Four `f64` lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(__m256d);

    /// Four lane masks (all bits set or clear).
    #[derive(Clone, Copy, Debug)]
    pub struct M64x4(__m256d);

    impl F64x4 {
        /// The lanes of `v`.
        #[inline(always)]
        pub fn from_array(v: [f64; 4]) -> Self {
            // SAFETY: called only where AVX2 is available (see the module doc); reads 4 f64.
            Self(unsafe { _mm256_loadu_pd(v.as_ptr()) })
        }

        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            // SAFETY: as above; writes 4 f64.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }

    impl M64x4 {
        /// Bit `i` set when lane `i` is true.
        #[inline(always)]
        pub fn bits(self) -> u32 {
            // SAFETY: as above.
            (unsafe { _mm256_movemask_pd(self.0) }) as u32
        }

        /// Lane `i` true where `lanes[i]`.
        #[inline(always)]
        pub fn from_lanes(lanes: [bool; 4]) -> Self {
            let f = |b: bool| f64::from_bits(if b { u64::MAX } else { 0 });
            Self(F64x4::from_array(lanes.map(f)).0)
        }
    }

    macro_rules! binary {
        ($t:ty, $trait:ident, $method:ident, $intrinsic:ident) => {
            impl $trait for $t {
                type Output = Self;
                #[inline(always)]
                fn $method(self, o: Self) -> Self {
                    // SAFETY: as above.
                    Self(unsafe { $intrinsic(self.0, o.0) })
                }
            }
        };
    }
    binary!(F64x4, Add, add, _mm256_add_pd);
    binary!(F64x4, Sub, sub, _mm256_sub_pd);
    binary!(F64x4, Mul, mul, _mm256_mul_pd);
    binary!(F64x4, Div, div, _mm256_div_pd);
    binary!(M64x4, BitAnd, bitand, _mm256_and_pd);
    binary!(M64x4, BitOr, bitor, _mm256_or_pd);
    binary!(M64x4, BitXor, bitxor, _mm256_xor_pd);

    impl Neg for F64x4 {
        type Output = Self;
        /// Flips the sign bit, as the scalar negation does.
        #[inline(always)]
        fn neg(self) -> Self {
            // SAFETY: as above.
            Self(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl Not for M64x4 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            // SAFETY: as above.
            Self(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
        }
    }

    impl Mask for M64x4 {
        #[inline(always)]
        fn any(self) -> bool {
            self.bits() != 0
        }
    }

    macro_rules! compare {
        ($method:ident, $predicate:ident) => {
            #[inline(always)]
            fn $method(self, o: Self) -> M64x4 {
                // SAFETY: as above.
                M64x4(unsafe { _mm256_cmp_pd::<$predicate>(self.0, o.0) })
            }
        };
    }

    impl Real for F64x4 {
        type Mask = M64x4;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            // SAFETY: as above.
            Self(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: as above.
            Self(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn copysign(self, sign: Self) -> Self {
            // SAFETY: as above.
            unsafe {
                let s = _mm256_set1_pd(-0.0);
                Self(_mm256_or_pd(
                    _mm256_andnot_pd(s, self.0),
                    _mm256_and_pd(s, sign.0),
                ))
            }
        }
        compare!(gt, _CMP_GT_OQ);
        compare!(lt, _CMP_LT_OQ);
        compare!(ge, _CMP_GE_OQ);
        compare!(le, _CMP_LE_OQ);
        compare!(eq, _CMP_EQ_OQ);
        #[inline(always)]
        fn is_nan(self) -> M64x4 {
            // SAFETY: as above.
            M64x4(unsafe { _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0) })
        }
        #[inline(always)]
        fn select(m: M64x4, a: Self, b: Self) -> Self {
            // SAFETY: as above.
            Self(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
        }
        #[inline(always)]
        fn map_where(m: M64x4, x: Self, f: fn(f64) -> f64, other: Self) -> Self {
            let (bits, x, mut out) = (m.bits(), x.to_array(), other.to_array());
            for i in 0..4 {
                if bits & (1 << i) != 0 {
                    out[i] = f(x[i]);
                }
            }
            Self::from_array(out)
        }
        #[inline(always)]
        fn exponent_part(self) -> Self {
            // SAFETY: as above.
            Self(unsafe {
                _mm256_and_pd(
                    self.0,
                    _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FF0_0000_0000_0000)),
                )
            })
        }
        #[inline(always)]
        fn low_bits(self) -> (M64x4, M64x4) {
            // SAFETY: as above.
            unsafe {
                let n = _mm256_castpd_si256(self.0);
                let bit = |b: i64| {
                    let one = _mm256_set1_epi64x(b);
                    M64x4(_mm256_castsi256_pd(_mm256_cmpeq_epi64(
                        _mm256_and_si256(n, one),
                        one,
                    )))
                };
                (bit(1), bit(2))
            }
        }
        #[inline(always)]
        fn exp_scale(self, table: &[f64; 64]) -> Self {
            // k = bits(self) - bits(1.5 · 2^52) exactly; j = k & 63; the scalar version adds
            // (k >> 6) << 52 to the entry's bits, which is (k - j) << 46 modulo 2^64.
            // SAFETY: as above; the gather reads table[j] with 0 <= j < 64.
            unsafe {
                let k = _mm256_sub_epi64(
                    _mm256_castpd_si256(self.0),
                    _mm256_set1_epi64x(0x4338_0000_0000_0000),
                );
                let j = _mm256_and_si256(k, _mm256_set1_epi64x(63));
                let entry = _mm256_castpd_si256(_mm256_i64gather_pd::<8>(table.as_ptr(), j));
                let e = _mm256_slli_epi64::<46>(_mm256_sub_epi64(k, j));
                Self(_mm256_castsi256_pd(_mm256_add_epi64(entry, e)))
            }
        }
    }

    /// The lanes of a mask as `bool`s.
    impl From<M64x4> for [bool; 4] {
        #[inline(always)]
        fn from(m: M64x4) -> Self {
            let b = m.bits();
            [b & 1 != 0, b & 2 != 0, b & 4 != 0, b & 8 != 0]
        }
    }
}

/// Whether this processor runs the [`F64x4`] code (AVX2), checked once.
#[must_use]
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::{F64x4, has_avx2};
    use crate::numeric::{exp, exp_lanes, sin_cos, sin_cos_lanes, tanh, tanh_lanes};

    /// Arguments for every branch of the kernels: joint angles and speeds, the cancelling
    /// neighbourhoods of multiples of π/2, tiny values, signed zeros, and the fall-backs.
    fn arguments() -> Vec<f64> {
        let mut xs: Vec<f64> = (0..200_001).map(|i| -30.0 + 3e-4 * f64::from(i)).collect();
        for k in 1..2_000 {
            let m = f64::from(k) * std::f64::consts::FRAC_PI_2;
            xs.extend([m, -m, m.next_up(), m.next_down(), m * 64.0, m * 1e3]);
        }
        xs.extend([0.0, -0.0, 1e-300, -1e-300, 7.4e-9, 7.5e-9, 0.785, 0.786]);
        xs.extend([
            707.9,
            708.0,
            -708.0,
            -745.0,
            800.0,
            -800.0,
            1_647_098.9,
            1_647_099.0,
        ]);
        xs.extend([1e7, -1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN]);
        while !xs.len().is_multiple_of(4) {
            xs.push(1.0);
        }
        xs
    }

    /// Lane `i` of each kernel on `F64x4` against the scalar kernel on lane `i`'s argument.
    ///
    /// # Safety
    /// The processor must have AVX2.
    #[target_feature(enable = "avx2")]
    unsafe fn compare(xs: &[f64]) -> usize {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        let mut differ = 0;
        for x in xs.chunks_exact(4) {
            let v = F64x4::from_array([x[0], x[1], x[2], x[3]]);
            let (e, t, (s, c)) = (exp_lanes(v), tanh_lanes(v), sin_cos_lanes(v));
            let (e, t, s, c) = (e.to_array(), t.to_array(), s.to_array(), c.to_array());
            for i in 0..4 {
                let (s1, c1) = sin_cos(x[i]);
                if !(same(e[i], exp(x[i]))
                    && same(t[i], tanh(x[i]))
                    && same(s[i], s1)
                    && same(c[i], c1))
                {
                    differ += 1;
                }
            }
        }
        differ
    }

    #[test]
    fn every_lane_is_the_scalar_kernel_to_the_bit() {
        if !has_avx2() {
            eprintln!("this processor has no AVX2: the lanes are not used, nothing to compare");
            return;
        }
        let xs = arguments();
        // SAFETY: checked above.
        assert_eq!(unsafe { compare(&xs) }, 0);
    }
}
