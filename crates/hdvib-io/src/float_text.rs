//! Floats as text, byte for byte as Rust's `{}` and `{:e}` write them, about twice as fast.
//!
//! Both `ryu` and `core::fmt` write the shortest digits that read back as the same number and,
//! of several such, the closest to it. They differ only where two are equally close (ryu keeps
//! the even last digit, `core::fmt` rounds up: `667082108456853.25` is `…853.2` to one and
//! `…853.3` to the other). Such a tie needs a number whose exact decimal expansion ends within
//! 18 significant digits, which [`may_tie`] recognises from the bits; those few numbers are
//! written by `core::fmt` itself, the rest from ryu's digits in `core::fmt`'s layout.

use std::io::Write;

/// How a float is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloatStyle {
    /// As `format!("{v}")`: the shortest digits that read back as `v`, positional
    /// (`0.0495`, `25600`, `1e-7` as `0.0000001`).
    Decimal,
    /// As `format!("{v:e}")`: the same digits with an exponent (`4.95e-2`, `2.56e4`, `0e0`).
    Exponential,
}

/// Whether the exact value of the finite, nonzero `v` has at most 18 significant decimal
/// digits (or may have: integers with a factor 5 are not examined further), the only numbers
/// whose shortest digits can tie.
fn may_tie(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (mantissa, exponent) = match biased {
        0 => (fraction, -1074),
        _ => (fraction | 1 << 52, biased - 1075),
    };
    let zeros = mantissa.trailing_zeros();
    let (odd, exponent) = (mantissa >> zeros, exponent + zeros as i32);
    const LIMIT: u128 = 1_000_000_000_000_000_000; // 10^18
    if exponent >= 0 {
        // An integer: without a factor 5 it has no trailing decimal zeros, so at least 19
        // significant digits once it is 10^18 or more.
        odd % 5 == 0 || (exponent < 64 && (u128::from(odd) << exponent) < LIMIT)
    } else if exponent >= -25 {
        // odd / 2^k = odd 5^k / 10^k: the digits of odd 5^k, whose last is odd (not a zero).
        u128::from(odd) * 5u128.pow(exponent.unsigned_abs()) < LIMIT
    } else {
        // odd 5^k has at least 0.69 k + 1 > 18 digits.
        false
    }
}

/// Appends `v` written in `style` to `out`; `buffer` is ryu's scratch, reused across calls.
pub(crate) fn push_float(out: &mut Vec<u8>, v: f64, style: FloatStyle, buffer: &mut ryu::Buffer) {
    if !v.is_finite() || v == 0.0 || may_tie(v) {
        return core_fmt(out, v, style);
    }
    let text = buffer.format_finite(v).as_bytes();
    // ryu writes `1.5`, `15.0`, `0.00015` (positional, from 1e-5 to 1e16) or `1.5e-7`, `1e21`
    // (with an exponent, as `{:e}` does): positional for `{}` it is but for the `.0` of a
    // whole number, and with an exponent it is `{:e}`'s layout already.
    let exponent_at = text.iter().position(|&c| c == b'e');
    match (style, exponent_at) {
        (FloatStyle::Decimal, None) => {
            out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
        }
        (FloatStyle::Exponential, Some(_)) => out.extend_from_slice(text),
        (_, exponent_at) => relaid(out, v, text, exponent_at, style),
    }
}

/// `v` as `core::fmt` writes it (for the numbers whose digits may tie, and the rest of the
/// special cases).
fn core_fmt(out: &mut Vec<u8>, v: f64, style: FloatStyle) {
    // Writing to a Vec cannot fail.
    let _ = match style {
        FloatStyle::Decimal => write!(out, "{v}"),
        FloatStyle::Exponential => write!(out, "{v:e}"),
    };
}

/// ryu's `text` of `v` (its exponent at `exponent_at`) laid out the other way: a positional
/// one with an exponent, or one with an exponent positionally.
fn relaid(out: &mut Vec<u8>, v: f64, text: &[u8], exponent_at: Option<usize>, style: FloatStyle) {
    let (negative, text, exponent_at) = match text.split_first() {
        Some((b'-', rest)) => (true, rest, exponent_at.map(|e| e - 1)),
        _ => (false, text, exponent_at),
    };
    let (mantissa, exponent) = match exponent_at {
        Some(e) => (&text[..e], parse_exponent(&text[e + 1..])),
        None => (text, 0),
    };
    // The significant digits, and `point` such that the value is 0.DIGITS × 10^point.
    let mut digits = [0u8; 32];
    let mut count = 0;
    let mut point = exponent;
    let mut before_point = true;
    for &c in mantissa {
        if c == b'.' {
            before_point = false;
        } else if count == 0 && c == b'0' {
            // A leading zero: before the point it is no digit, after it a place.
            if !before_point {
                point -= 1;
            }
        } else {
            digits[count] = c;
            count += 1;
            if before_point {
                point += 1;
            }
        }
    }
    while digits[count - 1] == b'0' {
        count -= 1;
    }
    let digits = &digits[..count];
    if style == FloatStyle::Decimal && point.unsigned_abs() > 40 {
        // Hundreds of zeros (1e300): rare enough for `core::fmt`.
        return core_fmt(out, v, style);
    }
    if negative {
        out.push(b'-');
    }
    match style {
        FloatStyle::Decimal => {
            if point <= 0 {
                out.extend_from_slice(b"0.");
                out.resize(out.len() + point.unsigned_abs() as usize, b'0');
                out.extend_from_slice(digits);
            } else if point as usize >= count {
                out.extend_from_slice(digits);
                out.resize(out.len() + (point as usize - count), b'0');
            } else {
                let (whole, fraction) = digits.split_at(point as usize);
                out.extend_from_slice(whole);
                out.push(b'.');
                out.extend_from_slice(fraction);
            }
        }
        FloatStyle::Exponential => {
            out.push(digits[0]);
            if count > 1 {
                out.push(b'.');
                out.extend_from_slice(&digits[1..]);
            }
            // ryu is positional only from 1e-5 to 1e16: a one- or two-digit exponent.
            let e = point - 1;
            out.push(b'e');
            if e < 0 {
                out.push(b'-');
            }
            let magnitude = e.unsigned_abs() as u8;
            if magnitude >= 10 {
                out.push(b'0' + magnitude / 10);
            }
            out.push(b'0' + magnitude % 10);
        }
    }
}

/// The exponent ryu writes after its `e` (`-7`, `21`).
fn parse_exponent(text: &[u8]) -> i32 {
    let (negative, digits) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let magnitude = digits
        .iter()
        .fold(0i32, |acc, &c| acc * 10 + i32::from(c - b'0'));
    if negative {
        -magnitude
    } else {
        magnitude
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(v: f64) {
        let mut buffer = ryu::Buffer::new();
        for (style, want) in [
            (FloatStyle::Decimal, format!("{v}")),
            (FloatStyle::Exponential, format!("{v:e}")),
        ] {
            let mut out = Vec::new();
            push_float(&mut out, v, style, &mut buffer);
            assert_eq!(String::from_utf8(out).unwrap(), want, "{v:?} {style:?}");
        }
    }

    #[test]
    fn special_boundary_and_tied_values_as_core_fmt() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            10.0,
            100.0,
            0.5,
            0.25,
            1.375,
            1e15,
            1e16,
            1e18,
            1e21,
            1e22,
            1.5e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1e-7,
            1.2345e-5,
            0.1,
            0.3,
            0.0495049504950495,
            25600.0,
            123456789.125,
            // A tie of shortest digits: 667082108456853.25, to which …853.2 and …853.3 are equally close.
            2668328433827413.0 / 4.0,
            (1u64 << 53) as f64 + 2.0,
            (1u64 << 54) as f64 + 4.0,
            5.0 * (1u64 << 62) as f64,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::EPSILON,
        ] {
            check(v);
            check(-v);
        }
    }

    #[test]
    fn a_tie_is_written_by_core_fmt() {
        let tie = 2668328433827413.0 / 4.0;
        assert_eq!(ryu::Buffer::new().format(tie), "667082108456853.2");
        assert_eq!(format!("{tie}"), "667082108456853.3");
        assert!(may_tie(tie));
        // Neither a frequency of the grid nor a spectrum's amplitude is examined by core::fmt.
        assert!(!may_tie(1234.0 * (51200.0 / 1_034_240.0)));
        assert!(!may_tie(3.7e-9));
    }

    #[test]
    fn random_bit_patterns_and_grids_as_core_fmt() {
        // Raw bit patterns (every exponent, subnormals, both signs), values in [0, 1), dyadic
        // fractions with short decimals (where ties live), and the grids the tables hold.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            state
        };
        for _ in 0..100_000 {
            let bits = next();
            check(f64::from_bits(bits));
            check(f64::from_bits(bits >> 12 | 0x3ff0_0000_0000_0000) - 1.0);
            check((bits >> 40) as f64 / (1u64 << (bits % 40)) as f64);
            check((bits >> 11) as f64 / 4.0);
        }
        for k in 0..20_000 {
            let f = k as f64 * (51200.0 / 1_034_240.0);
            check(f);
            check(f * 1e-9);
            check(k as f64);
            check(1.0 / (k as f64 + 1.0));
        }
    }
}
