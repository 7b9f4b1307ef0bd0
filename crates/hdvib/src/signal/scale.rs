//! Exact power-of-two scaling of a record whose magnitude is far from 1, so that its sums of
//! squares and fourth powers neither overflow (samples near 1e200) nor underflow (near 1e-310).
//!
//! A record whose largest magnitude is within [`ORDINARY`] is left alone (its results stay
//! bit-identical); another is multiplied by 2^k, which changes no bit of a sample (short of
//! the underflow of samples some 300 orders below the largest, which cannot move a sum of
//! squares), and the results that carry the signal's unit are multiplied back by 2^-k.

/// The powers of two, 2^-200 to 2^200 (about 6e-61 to 1.6e60), within which the largest
/// magnitude of a record needs no scaling: its fourth power, summed over 2^30 samples, stays
/// finite and normal.
pub(crate) const ORDINARY: (i32, i32) = (-200, 200);

/// The exponent k such that 2^k · `max_abs` is about 1 (in [0.25, 2)), if `max_abs` (positive, finite) is
/// outside the [`ORDINARY`] range; `None` within it (or for 0, which scaling cannot help).
pub(crate) fn scale_exponent(max_abs: f64) -> Option<i32> {
    if !(max_abs > 0.0 && max_abs.is_finite()) {
        return None;
    }
    let e = max_abs.log2().floor() as i32;
    if (ORDINARY.0..ORDINARY.1).contains(&e) {
        return None;
    }
    // log2 of a value just below a power of two may round up to it: [0.5, 1) or just below.
    Some(-e - 1)
}

/// 2^a for a in -1022..=1023, exactly.
fn pow2(a: i32) -> f64 {
    debug_assert!((-1022..=1023).contains(&a));
    f64::from_bits(((a + 1023) as u64) << 52)
}

/// `v` · 2^k, rounded once (exact unless the result is subnormal or overflows), for k in
/// -2100..=2100.
pub(crate) fn times_pow2(v: f64, k: i32) -> f64 {
    let half = k / 2;
    v * pow2(half) * pow2(k - half)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordinary_magnitudes_are_left_alone_and_others_brought_to_one() {
        for v in [1.0, 3e-60, 1e60, 0.5, 1e-3] {
            assert_eq!(scale_exponent(v), None, "{v}");
        }
        assert_eq!(scale_exponent(0.0), None);
        for v in [1e200, 1e-310, f64::MAX, 5e-324, 1e-61, 2e60] {
            let k = scale_exponent(v).unwrap();
            let s = times_pow2(v, k);
            assert!((0.25..2.0).contains(&s), "{v}: {s}");
            assert_eq!(times_pow2(s, -k), v, "{v}: the scaling is exact");
        }
    }
}
