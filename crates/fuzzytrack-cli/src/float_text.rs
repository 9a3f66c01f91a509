//! Numbers for the CSV files, fast: the exact text of Rust's `{}` (`Display`) and `{:e}`
//! (`LowerExp`) for `f64`, built from the shortest round-trip digits of `zmij` (Schubfach).
//!
//! Both formats print the shortest digit string that reads back to the same `f64` (so a CSV
//! loses nothing), they differ only in layout:
//!
//! ```text
//! value            {}                         {:e}
//! 0.0009135        0.0009135                  9.135e-4
//! 1.0              1                          1e0
//! 1.5e20           150000000000000000000      1.5e20
//! -0.0             -0                         -0e0
//! ```
//!
//! `zmij` finds the digits about five times faster than `core::fmt`; this module only moves
//! the decimal point. The two differ in one case: when `x` lies exactly halfway between the
//! two closest shortest candidates (`2^-25 = 2.98023223876953125e-8` between `...312e-8` and
//! `...313e-8`), zmij rounds to even and the standard library up. Such an `x` has exactly one
//! significant digit more than its shortest form; [`is_halfway`] finds it from the bits, and it
//! goes through `core::fmt`. The tests check every layout against the standard library's own
//! text on millions of values.

use std::io::Write;

/// The shortest round-trip digits of a finite `x`: `x = ±0.d1 d2 ... dn × 10^point`.
struct Shortest {
    negative: bool,
    /// ASCII digits, no leading or trailing zeros; empty for zero.
    digits: [u8; 17],
    len: usize,
    /// Position of the decimal point relative to the first digit.
    point: i32,
}

impl Shortest {
    fn new(x: f64) -> Self {
        let mut buffer = zmij::Buffer::new();
        let text = buffer.format_finite(x).as_bytes();
        let mut s = Self {
            negative: x.is_sign_negative(),
            digits: [0; 17],
            len: 0,
            point: 0,
        };
        // zmij writes `-`?, digits with an optional `.`, and an optional `e±NN`.
        let mut integer_digits = 0;
        let mut leading_fraction_zeros = 0;
        let mut in_fraction = false;
        let mut exponent = 0;
        let mut i = usize::from(s.negative);
        while i < text.len() {
            match text[i] {
                b'.' => in_fraction = true,
                b'e' => {
                    exponent = parse_exponent(&text[i + 1..]);
                    break;
                }
                b'0' if s.len == 0 => {
                    if in_fraction {
                        leading_fraction_zeros += 1;
                    }
                }
                d => {
                    s.digits[s.len] = d;
                    s.len += 1;
                    if !in_fraction {
                        integer_digits += 1;
                    }
                }
            }
            i += 1;
        }
        while s.len > 0 && s.digits[s.len - 1] == b'0' {
            s.len -= 1;
        }
        s.point = exponent
            + if integer_digits > 0 {
                integer_digits
            } else {
                -leading_fraction_zeros
            };
        s
    }

    fn digits(&self) -> &[u8] {
        &self.digits[..self.len]
    }
}

/// `x = m 2^e` with `m` odd (or zero), for a finite `x`.
fn odd_mantissa(x: f64) -> (u64, i32) {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros().min(63);
    (m >> zeros, e + zeros as i32)
}

/// A quick test that the finite `x` cannot lie halfway between two shortest candidates (see
/// [`is_halfway`]): false for most values. Halfway values have few fraction bits (`m 2^-k`,
/// `k <= 25`) or are integers beyond `2^53`, where the shortest form has fewer digits than the
/// exact value.
fn may_be_halfway(x: f64) -> bool {
    let (_, e) = odd_mantissa(x);
    if e >= 0 {
        x.abs() >= 9_007_199_254_740_992.0
    } else {
        e >= -25
    }
}

/// Whether the exact value of the finite, non-zero `x` has exactly `len + 1` significant
/// decimal digits (the last one a 5), so that it lies halfway between two `len`-digit
/// candidates. Conservative for large integers (it may say yes when the answer is no).
fn is_halfway(x: f64, len: usize) -> bool {
    let (m, e) = odd_mantissa(x);
    if e >= 0 {
        // x = m 2^e with m odd: a halfway x = s 10^j (s odd, len + 1 digits) needs
        // m = s 5^j >= 10^len.
        return len >= 19 || m >= 10u64.pow(len as u32);
    }
    // x = m 5^k / 10^k exactly, and m 5^k ends in 5: its digits are x's significant digits.
    let k = (-e) as u32;
    if k > 25 {
        return false; // m 5^k >= 5^26 has 19 digits or more, len + 1 at most 18
    }
    let exact = u128::from(m) * 5u128.pow(k);
    exact.ilog10() as usize + 1 == len + 1
}

/// Whether zmij's text of a number has an exponent (`e-7`, `e+16`, `e-308`: in its last five
/// bytes; four byte compares, cheaper than a search).
#[inline]
fn has_exponent(text: &[u8]) -> bool {
    let n = text.len();
    (2..=5).any(|back| n >= back && text[n - back] == b'e')
}

/// The significant digits of a number written without an exponent (`-0.00120` has 2, `1200`
/// has 2, `0` none): its digits without the leading and the trailing zeros.
fn significant_digits(text: &[u8]) -> usize {
    let digits = || text.iter().filter(|b| b.is_ascii_digit());
    let total = digits().count();
    let leading = digits().take_while(|&&b| b == b'0').count();
    if leading == total {
        return 0;
    }
    let trailing = text
        .iter()
        .rev()
        .filter(|b| b.is_ascii_digit())
        .take_while(|&&b| b == b'0')
        .count();
    total - leading - trailing
}

fn parse_exponent(text: &[u8]) -> i32 {
    let (negative, digits) = match text.first() {
        Some(b'-') => (true, &text[1..]),
        Some(b'+') => (false, &text[1..]),
        _ => (false, text),
    };
    let value = digits
        .iter()
        .fold(0i32, |v, &d| v * 10 + i32::from(d - b'0'));
    if negative { -value } else { value }
}

/// The shortest digits of `x`, or `None` where `core::fmt` must format it (not finite, or
/// halfway between two candidates).
fn shortest(x: f64) -> Option<Shortest> {
    if !x.is_finite() {
        return None;
    }
    let s = Shortest::new(x);
    (s.len == 0 || !is_halfway(x, s.len)).then_some(s)
}

/// Appends `x` as `format!("{x}")` would.
pub fn push_display(out: &mut Vec<u8>, x: f64) {
    // zmij writes the digits in place for decimal exponents -5 to 15 (`0.001234`, `12.34`,
    // `1234.0`): the same text, but for the `.0` of integers, unless `x` is halfway between
    // two shortest candidates (checked from the digits, only for the few `x` that may be).
    if x.is_finite() {
        let mut buffer = zmij::Buffer::new();
        let text = buffer.format_finite(x).as_bytes();
        if !has_exponent(text) {
            let text = text.strip_suffix(b".0").unwrap_or(text);
            if !may_be_halfway(x) || !is_halfway(x, significant_digits(text)) {
                out.extend_from_slice(text);
                return;
            }
        }
    }
    let Some(s) = shortest(x) else {
        let _ = write!(out, "{x}");
        return;
    };
    if s.negative {
        out.push(b'-');
    }
    let digits = s.digits();
    if digits.is_empty() {
        out.push(b'0');
        return;
    }
    let n = digits.len() as i32;
    if s.point <= 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-s.point) as usize));
        out.extend_from_slice(digits);
    } else if s.point < n {
        let (int, frac) = digits.split_at(s.point as usize);
        out.extend_from_slice(int);
        out.push(b'.');
        out.extend_from_slice(frac);
    } else {
        out.extend_from_slice(digits);
        out.extend(std::iter::repeat_n(b'0', (s.point - n) as usize));
    }
}

/// Appends `x` as `format!("{x:e}")` would.
pub fn push_exp(out: &mut Vec<u8>, x: f64) {
    let Some(s) = shortest(x) else {
        let _ = write!(out, "{x:e}");
        return;
    };
    if s.negative {
        out.push(b'-');
    }
    let digits = s.digits();
    let Some((first, rest)) = digits.split_first() else {
        out.extend_from_slice(b"0e0");
        return;
    };
    out.push(*first);
    if !rest.is_empty() {
        out.push(b'.');
        out.extend_from_slice(rest);
    }
    out.push(b'e');
    let mut itoa = itoa::Buffer::new();
    out.extend_from_slice(itoa.format(s.point - 1).as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn display(x: f64) -> String {
        let mut v = Vec::new();
        push_display(&mut v, x);
        String::from_utf8(v).unwrap()
    }

    fn exp(x: f64) -> String {
        let mut v = Vec::new();
        push_exp(&mut v, x);
        String::from_utf8(v).unwrap()
    }

    fn check(x: f64) {
        assert_eq!(
            display(x),
            format!("{x}"),
            "Display of {x:?} ({:#x})",
            x.to_bits()
        );
        assert_eq!(
            exp(x),
            format!("{x:e}"),
            "LowerExp of {x:?} ({:#x})",
            x.to_bits()
        );
    }

    #[test]
    fn special_values() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            10.0,
            1e15,
            1e16,
            1e17,
            1e21,
            1e22,
            1e23,
            1.5e20,
            123_456_789.0,
            9.135e-2,
            1e-5,
            1e-6,
            1e-7,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            std::f64::consts::PI,
            2f64.powi(52),
            2f64.powi(53) + 2.0,
            0.3 - 0.1,
            2f64.powi(-25),
            1_658_206_780_088_562.2,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            check(x);
        }
    }

    #[test]
    fn every_power_of_two_and_ten() {
        for e in -1074..=1023 {
            check(2f64.powi(e));
        }
        for e in -323..=308 {
            let x: f64 = format!("1e{e}").parse().unwrap();
            check(x);
            check(-3.0 * x);
        }
    }

    /// Random bit patterns (every exponent, subnormals included) and random values of the
    /// magnitudes a time series holds, from a fixed-seed xorshift.
    #[test]
    fn millions_of_random_values() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..1_000_000 {
            let x = f64::from_bits(next());
            if x.is_finite() {
                check(x);
            }
        }
        for _ in 0..1_000_000 {
            let mantissa = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let scale = 10f64.powi((next() % 12) as i32 - 8);
            check((mantissa - 0.5) * scale);
        }
        // Values with few fraction bits, where halfway cases live: m 2^-k, k <= 30.
        for _ in 0..300_000 {
            let m = (next() >> 11) | 1;
            let k = (next() % 31) as i32;
            check(m as f64 * 2f64.powi(-k));
            check((m >> (next() % 40)) as f64 * 2f64.powi(-k));
        }
        // Sample times of a 1 ms loop.
        for k in 0..200_000 {
            check(f64::from(k) * 1e-3);
        }
    }
}
