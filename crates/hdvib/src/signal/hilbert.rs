//! The analytic signal of a real record by the DFT (the discrete Hilbert transform), as
//! `scipy.signal.hilbert` computes it, and its band-limited form that the envelope uses.

use realfft::num_complex::Complex64;

use super::error::check_samples;
use super::fft::{complex_fft, RealForward};
use super::spectrum::one_sided_factor;
use super::SignalError;

/// The most samples [`analytic_signal`] and the envelope functions take: 2^26 = 67 108 864
/// (22 minutes at 51.2 kHz). The transform holds about 50 bytes per sample (3.4 GB at the
/// limit), checked before anything is allocated.
pub const ANALYTIC_MAX_SAMPLES: usize = 1 << 26;

/// The analytic signal `z = x + i H{x}` of the real record `x`, one complex value per sample.
///
/// Computed as `scipy.signal.hilbert` does, over the whole record (circularly: the record is
/// taken as one period): `Z[k] = h[k] X[k]` with `X` the DFT of `x`, `h[0] = 1`, `h[k] = 2` for
/// `0 < k < N/2`, `h[N/2] = 1` for even `N` and `h[k] = 0` above, then `z` the inverse DFT of
/// `Z`. So `Re z = x` exactly (to rounding), and for `x = a(t) cos φ(t)` with `a` slower than
/// the carrier, `|z| = a` (the envelope) and `arg z = φ` (the instantaneous phase). Unitless:
/// `z` is in the unit of `x`.
///
/// Errors: [`SignalError::Empty`], [`SignalError::NonFinite`], [`SignalError::TooLarge`] beyond
/// [`ANALYTIC_MAX_SAMPLES`].
pub fn analytic_signal(x: &[f64]) -> Result<Vec<Complex64>, SignalError> {
    band_analytic(x, |_| 1.0)
}

/// The analytic signal of `x` with each positive-frequency bin `k` of its DFT (`k = 0 ..= N/2`,
/// at `k · sample_rate / N` Hz) multiplied by `gain(k)` (a zero-phase filter applied over the
/// whole record): [`analytic_signal`] for `gain = 1`.
pub(crate) fn band_analytic(
    x: &[f64],
    gain: impl Fn(usize) -> f64,
) -> Result<Vec<Complex64>, SignalError> {
    check_samples(x)?;
    check_length(x.len())?;
    let n = x.len();
    let mut fft = RealForward::new(n);
    fft.input().copy_from_slice(x);
    let mut z = vec![Complex64::new(0.0, 0.0); n];
    let scale = 1.0 / n as f64;
    for (k, (slot, v)) in z.iter_mut().zip(fft.run()).enumerate() {
        *slot = v * (one_sided_factor(k, n) * gain(k) * scale);
    }
    complex_fft(&mut z, &mut fft, true);
    Ok(z)
}

/// Refuses a record longer than [`ANALYTIC_MAX_SAMPLES`].
pub(crate) fn check_length(n: usize) -> Result<(), SignalError> {
    if n > ANALYTIC_MAX_SAMPLES {
        return Err(SignalError::TooLarge {
            what: "the analytic signal (samples)",
            count: n as f64,
            limit: ANALYTIC_MAX_SAMPLES as f64,
            hint: "analyse a shorter part of the record",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn the_analytic_signal_of_a_cosine_is_its_phasor() {
        for n in [64usize, 63] {
            let x: Vec<f64> = (0..n)
                .map(|j| (TAU * 5.0 * j as f64 / n as f64 + 0.4).cos())
                .collect();
            let z = analytic_signal(&x).unwrap();
            for (j, v) in z.iter().enumerate() {
                let expected = Complex64::from_polar(1.0, TAU * 5.0 * j as f64 / n as f64 + 0.4);
                assert!((v - expected).norm() < 1e-12, "n={n} j={j}: {v}");
            }
        }
    }

    #[test]
    fn refuses_empty_and_non_finite_records() {
        assert_eq!(analytic_signal(&[]), Err(SignalError::Empty));
        assert!(matches!(
            analytic_signal(&[0.0, f64::NAN]),
            Err(SignalError::NonFinite { index: 1, .. })
        ));
        assert!(check_length(ANALYTIC_MAX_SAMPLES + 1)
            .unwrap_err()
            .to_string()
            .contains("more than the limit of 67108864"));
    }
}
