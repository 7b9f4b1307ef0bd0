//! Envelope analysis: a zero-phase band-pass in the DFT domain, the Hilbert envelope of the band,
//! and the envelope spectrum.

use std::f64::consts::PI;

use super::error::{check_band, check_signal};
use super::hilbert::band_analytic;
use super::{amplitude_spectrum, Detrend, SignalError, Spectrum, Window};

/// The default transition width of a [`BandPass`], as a fraction of its band: 0.1.
pub const DEFAULT_TAPER: f64 = 0.1;

/// A band-pass filter applied to the DFT of the whole record (zero phase, no delay).
///
/// The gain at `f` Hz is `e((f − low_hz) / taper_hz) · e((high_hz − f) / taper_hz)` with the
/// raised-cosine edge `e(u) = 0` for `u <= −1/2`, `(1 + sin(π u)) / 2` for `|u| < 1/2` and `1`
/// for `u >= 1/2`: the band edges `low_hz` and `high_hz` are the −6 dB points (gain 1/2), the gain
/// is 1 over `[low_hz + taper_hz/2, high_hz − taper_hz/2]` and 0 outside
/// `[low_hz − taper_hz/2, high_hz + taper_hz/2]`. Two bands that share an edge and a taper add up
/// to a gain of exactly 1 there (the edges are complementary), so the bands of a partition lose
/// nothing between them. `taper_hz = 0` is the ideal (brick-wall) band, gain 1 on
/// `[low_hz, high_hz]` inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandPass {
    /// Lower band edge (−6 dB), Hz, `0 <= low_hz < high_hz`.
    pub low_hz: f64,
    /// Upper band edge (−6 dB), Hz, at most half the sample rate.
    pub high_hz: f64,
    /// Width of each raised-cosine transition, centred on its edge, Hz; `0 <= taper_hz <=
    /// high_hz − low_hz`. [`BandPass::new`] takes [`DEFAULT_TAPER`] of the band.
    pub taper_hz: f64,
}

impl BandPass {
    /// The band `[low_hz, high_hz]` Hz with transitions of [`DEFAULT_TAPER`] (10 %) of its width.
    pub fn new(low_hz: f64, high_hz: f64) -> Self {
        BandPass {
            low_hz,
            high_hz,
            taper_hz: DEFAULT_TAPER * (high_hz - low_hz),
        }
    }

    /// The band with transitions of `fraction` of its width (`0 <= fraction <= 1`).
    pub fn with_taper(low_hz: f64, high_hz: f64, fraction: f64) -> Self {
        BandPass {
            low_hz,
            high_hz,
            taper_hz: fraction * (high_hz - low_hz),
        }
    }

    /// The gain at `f` Hz (dimensionless, in [0, 1]).
    pub fn gain(&self, f: f64) -> f64 {
        let edge = |distance: f64| {
            if self.taper_hz <= 0.0 {
                return if distance >= 0.0 { 1.0 } else { 0.0 };
            }
            let u = distance / self.taper_hz;
            if u <= -0.5 {
                0.0
            } else if u >= 0.5 {
                1.0
            } else {
                0.5 * (1.0 + (PI * u).sin())
            }
        };
        edge(f - self.low_hz) * edge(self.high_hz - f)
    }

    /// Refuses a band outside `[0, sample_rate / 2]`, an empty one, or a taper that is negative,
    /// not finite or wider than the band.
    pub fn validate(&self, sample_rate: f64) -> Result<(), SignalError> {
        check_band(self.low_hz, self.high_hz, sample_rate)?;
        let width = self.high_hz - self.low_hz;
        if !(self.taper_hz.is_finite() && self.taper_hz >= 0.0 && self.taper_hz <= width) {
            return Err(SignalError::Parameter {
                name: "taper",
                value: format!("{} Hz", self.taper_hz),
                expected: format!(
                    "the transition width must be a finite number of Hz from 0 to the band's \
                     width ({width} Hz)"
                ),
            });
        }
        Ok(())
    }
}

/// The Hilbert envelope of `x` (sampled at `sample_rate` Hz) in `band`: the record's mean is
/// removed, its DFT multiplied by the band's gain ([`BandPass::gain`] at each bin), and the
/// envelope is the magnitude of the band's analytic signal ([`crate::signal::analytic_signal`]),
/// one value per sample, in the unit of `x`. For `x = a(t) cos(2π fc t)` with the spectrum of
/// `a(t) e^{2πi fc t}` inside the band's flat part, the envelope is `|a(t)|`. The filter works on
/// the record as one period: samples within a few `1 / (band width)` of the ends carry the
/// wrap-around of the other end unless the record is periodic.
///
/// Errors: as [`crate::signal::analytic_signal`], [`SignalError::SampleRate`], and those of
/// [`BandPass::validate`].
pub fn band_envelope(
    x: &[f64],
    sample_rate: f64,
    band: &BandPass,
) -> Result<Vec<f64>, SignalError> {
    check_signal(x, sample_rate)?;
    band.validate(sample_rate)?;
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let centred: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let step = sample_rate / x.len() as f64;
    let z = band_analytic(&centred, |k| band.gain(k as f64 * step))?;
    Ok(z.iter().map(|v| v.norm()).collect())
}

/// The envelope spectrum of `x` in `band`: the one-sided amplitude spectrum
/// ([`amplitude_spectrum`], with `window`) of [`band_envelope`] with its mean removed. In the
/// spectrum's convention a modulation `a(t) = 1 + m cos(2π fm t)` reads `m` at `fm` (on a bin;
/// [`crate::signal::find_peaks`] refines it between bins), in the unit of `x`.
///
/// Errors: those of [`band_envelope`].
pub fn envelope_spectrum(
    x: &[f64],
    sample_rate: f64,
    band: &BandPass,
    window: Window,
) -> Result<Spectrum, SignalError> {
    let envelope = band_envelope(x, sample_rate, band)?;
    amplitude_spectrum(&envelope, sample_rate, window, Detrend::Mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gain_is_half_at_the_edges_and_complementary() {
        let a = BandPass::new(100.0, 200.0);
        let b = BandPass {
            low_hz: 200.0,
            high_hz: 400.0,
            taper_hz: 10.0,
        };
        assert_eq!(a.gain(100.0), 0.5);
        assert_eq!(a.gain(200.0), 0.5);
        assert_eq!(a.gain(150.0), 1.0);
        assert_eq!(a.gain(94.999), 0.0);
        assert_eq!(a.gain(205.0), 0.0);
        for f in [195.0, 197.3, 200.0, 203.9, 205.0] {
            assert!((a.gain(f) + b.gain(f) - 1.0).abs() < 1e-15, "{f}");
        }
        let ideal = BandPass::with_taper(1.0, 2.0, 0.0);
        assert_eq!(
            (ideal.gain(1.0), ideal.gain(2.0), ideal.gain(2.1)),
            (1.0, 1.0, 0.0)
        );
    }

    #[test]
    fn bad_bands_and_tapers_are_refused() {
        let e = BandPass::new(300.0, 200.0).validate(1000.0).unwrap_err();
        assert!(e.to_string().contains("0 <= low < high <= 500 Hz"), "{e}");
        assert!(BandPass::new(100.0, 600.0).validate(1000.0).is_err());
        let e = BandPass::with_taper(100.0, 200.0, 1.5)
            .validate(1000.0)
            .unwrap_err();
        assert!(e.to_string().starts_with("taper = 150 Hz"), "{e}");
    }
}
