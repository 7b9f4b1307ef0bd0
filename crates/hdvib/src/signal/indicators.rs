//! Condition indicators of a record: RMS, peak, crest factor, kurtosis and skewness.

use serde::{Deserialize, Serialize};

use super::error::check_samples;
use super::scale::{scale_exponent, times_pow2};
use super::SignalError;

/// The statistical condition indicators of a record, in the JSON shape of
/// `hdvib indicators --json` (which adds the sideband ratios).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Indicators {
    /// Samples of the record.
    pub samples: usize,
    /// Mean `μ = Σ x / N`, in the signal's unit.
    pub mean: f64,
    /// Root mean square of the samples as given, `√(Σ x² / N)` (the mean is not removed: remove a
    /// sensor's offset first), in the signal's unit. `A / √2` for a sinusoid of amplitude `A`.
    pub rms: f64,
    /// Peak, `max |x|`, in the signal's unit.
    pub peak: f64,
    /// Crest factor, `peak / rms` (dimensionless; `√2` for a sinusoid, about 4 to 5 for Gaussian
    /// noise records of 10^4 to 10^6 samples, larger for impulses).
    pub crest_factor: f64,
    /// Kurtosis (Pearson's, not the excess), `m4 / m2²` with the central moments
    /// `m_j = Σ (x − μ)^j / N` (the biased estimator, scipy's `kurtosis(fisher=False)`):
    /// 3 for Gaussian noise, 1.5 for a sinusoid, large for impulses.
    pub kurtosis: f64,
    /// Skewness `m3 / m2^1.5` (biased, as scipy's `skew`): 0 for a symmetric distribution.
    pub skewness: f64,
}

/// The [`Indicators`] of the record `x`.
///
/// Errors: [`SignalError::Empty`], [`SignalError::NonFinite`], and [`SignalError::Constant`] for
/// a record without variance (its kurtosis and skewness are undefined).
///
/// A record whose largest magnitude is far from 1 (outside 2^-200 to 2^200) is scaled by a
/// power of two first, exactly, so that its sums of squares and fourth powers neither overflow
/// nor underflow; the mean, RMS and peak are scaled back. A record is constant when its largest
/// and smallest samples are equal, whatever their magnitude.
pub fn indicators(x: &[f64]) -> Result<Indicators, SignalError> {
    check_samples(x)?;
    let (lo, hi) = x
        .iter()
        .fold((x[0], x[0]), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if lo == hi {
        return Err(SignalError::Constant { value: x[0] });
    }
    let Some(k) = scale_exponent(lo.abs().max(hi.abs())) else {
        return moments(x);
    };
    let scaled: Vec<f64> = x.iter().map(|&v| times_pow2(v, k)).collect();
    let i = moments(&scaled)?;
    Ok(Indicators {
        mean: times_pow2(i.mean, -k),
        rms: times_pow2(i.rms, -k),
        peak: times_pow2(i.peak, -k),
        ..i
    })
}

/// The indicators of a record of ordinary magnitude (see [`indicators`]).
fn moments(x: &[f64]) -> Result<Indicators, SignalError> {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let (mut m2, mut m3, mut m4, mut squares, mut peak) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
    for &v in x {
        let d = v - mean;
        let d2 = d * d;
        m2 += d2;
        m3 += d2 * d;
        m4 += d2 * d2;
        squares += v * v;
        peak = peak.max(v.abs());
    }
    let (m2, m3, m4) = (m2 / n, m3 / n, m4 / n);
    if m2 <= 0.0 {
        return Err(SignalError::Constant { value: x[0] });
    }
    let rms = (squares / n).sqrt();
    Ok(Indicators {
        samples: x.len(),
        mean,
        rms,
        peak,
        crest_factor: peak / rms,
        kurtosis: m4 / (m2 * m2),
        skewness: m3 / m2.powf(1.5),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_level_record_has_its_moments() {
        // ±1: mean 0, RMS 1, kurtosis 1, skewness 0; 0, 0, 0, 4: skewed.
        let i = indicators(&[1.0, -1.0, 1.0, -1.0]).unwrap();
        assert_eq!(
            (i.rms, i.peak, i.crest_factor, i.kurtosis, i.skewness),
            (1.0, 1.0, 1.0, 1.0, 0.0)
        );
        let i = indicators(&[0.0, 0.0, 0.0, 4.0]).unwrap();
        // m2 = 3, m3 = 18 · ... : mean 1, deviations (−1, −1, −1, 3).
        assert!((i.skewness - (24.0 / 4.0) / 3f64.powf(1.5)).abs() < 1e-12);
        assert!((i.kurtosis - (84.0 / 4.0) / 9.0).abs() < 1e-12);
        assert_eq!(i.crest_factor, 4.0 / 2.0);
    }

    /// A record 2^±700 times another, and one of 1e200 or 1e-310 (a subnormal) times it: the
    /// same kurtosis and crest factor, the RMS scaled (they gave an infinite RMS and a crest
    /// factor of 0, or "a constant record").
    #[test]
    fn huge_and_tiny_records_have_the_indicators_of_ordinary_ones() {
        let x: Vec<f64> = (0..4096)
            .map(|k| (0.3 * k as f64).sin() + 0.2 * (1.7 * k as f64).cos().powi(3) + 0.05)
            .collect();
        let base = indicators(&x).unwrap();
        for k in [700, -700, 1000, -1000] {
            let y: Vec<f64> = x.iter().map(|&v| times_pow2(v, k)).collect();
            // 2^-1000 · x is partly subnormal: compare with the record it is, scaled back up.
            let w: Vec<f64> = y.iter().map(|&v| times_pow2(v, -k)).collect();
            let want = indicators(&w).unwrap();
            let got = indicators(&y).unwrap();
            assert_eq!(got.kurtosis, want.kurtosis, "2^{k}");
            assert_eq!(got.crest_factor, want.crest_factor, "2^{k}");
            assert!((got.skewness - want.skewness).abs() <= 1e-15 * want.skewness.abs());
            assert_eq!(got.rms, times_pow2(want.rms, k), "2^{k}");
            assert_eq!(got.peak, times_pow2(want.peak, k), "2^{k}");
            assert_eq!(got.mean, times_pow2(want.mean, k), "2^{k}");
            if k.abs() == 700 {
                assert_eq!(
                    (want.kurtosis, want.crest_factor),
                    (base.kurtosis, base.crest_factor)
                );
            }
        }
        for scale in [1e200, 1e-310] {
            let y: Vec<f64> = x.iter().map(|&v| v * scale).collect();
            let got = indicators(&y).unwrap();
            let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs();
            // 1e-310 · x keeps some 34 bits of each sample.
            let tol = if scale < 1.0 { 1e-8 } else { 1e-14 };
            assert!(close(got.kurtosis, base.kurtosis, tol), "{scale}");
            assert!(close(got.crest_factor, base.crest_factor, tol), "{scale}");
            assert!(close(got.rms, base.rms * scale, tol), "{scale}");
        }
    }

    #[test]
    fn constant_and_empty_records_are_refused() {
        assert_eq!(
            indicators(&[2.5, 2.5]).unwrap_err().to_string(),
            "every sample equals 2.5: a constant record has no kurtosis or skewness"
        );
        assert_eq!(indicators(&[]), Err(SignalError::Empty));
        // Constant at any magnitude; a tiny step is not constant.
        for v in [1e-310, 1e300, -5e-324] {
            assert_eq!(indicators(&[v; 8]), Err(SignalError::Constant { value: v }));
        }
        assert!(indicators(&[1e-310, 2e-310, 1e-310, 2e-310]).is_ok());
    }
}
