//! Condition indicators of a record: RMS, peak, crest factor, kurtosis and skewness.

use serde::{Deserialize, Serialize};

use super::error::check_samples;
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
pub fn indicators(x: &[f64]) -> Result<Indicators, SignalError> {
    check_samples(x)?;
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

    #[test]
    fn constant_and_empty_records_are_refused() {
        assert_eq!(
            indicators(&[2.5, 2.5]).unwrap_err().to_string(),
            "every sample equals 2.5: a constant record has no kurtosis or skewness"
        );
        assert_eq!(indicators(&[]), Err(SignalError::Empty));
    }
}
