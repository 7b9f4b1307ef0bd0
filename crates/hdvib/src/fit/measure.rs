//! Reading lines from a record of finite length (docs/model.md §16.2): the Hann-windowed
//! discrete-time Fourier transform evaluated at each line's own frequency, the noise beside it
//! from the median of the record's Hann spectrum, and band RMS by Parseval.

use crate::analysis::estimate_input_hz;
use crate::kinematics::Kinematics;
use crate::signal::{amplitude_spectrum, find_peaks, Detrend, PeakOptions, Spectrum, Window};

/// Bins either side of a line over which the median noise amplitude is taken.
pub const NOISE_HALF_WIDTH_BINS: usize = 256;

/// A record ready to read lines from: its samples less their mean, and its Hann spectrum.
#[derive(Debug, Clone)]
pub struct RecordSpectrum {
    samples: Vec<f64>,
    window: Vec<f64>,
    window_sum: f64,
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// The Hann amplitude spectrum on the DFT's bins.
    pub spectrum: Spectrum,
}

impl RecordSpectrum {
    /// The record `x` (finite, at least 16 samples: checked by the caller) at `sample_rate` Hz.
    pub fn new(x: &[f64], sample_rate: f64) -> Result<Self, crate::signal::SignalError> {
        let spectrum = amplitude_spectrum(x, sample_rate, Window::Hann, Detrend::Mean)?;
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let window = Window::Hann.coefficients(x.len());
        let window_sum = window.iter().sum();
        Ok(RecordSpectrum {
            samples: x.iter().map(|v| v - mean).collect(),
            window,
            window_sum,
            sample_rate,
            spectrum,
        })
    }

    /// Samples in the record.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the record is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Length of the record, s.
    pub fn duration(&self) -> f64 {
        self.samples.len() as f64 / self.sample_rate
    }

    /// The amplitude that a sinusoid `A cos(2π f t + φ)` at exactly `f` Hz reads as `A`: the
    /// Hann-windowed DTFT at `f`, `2 |Σ x[n] w[n] e^{−2πi f n/fs}| / Σ w` (no scalloping,
    /// since it is evaluated at the line itself).
    pub fn amplitude_at(&self, f: f64) -> f64 {
        let w = std::f64::consts::TAU * f / self.sample_rate;
        let (step_s, step_c) = w.sin_cos();
        let (mut re, mut im) = (0.0, 0.0);
        // The phasor e^{−iωn} by rotation, set exactly every RESEED samples (its error grows
        // by about one ulp per step in between).
        const RESEED: usize = 1024;
        let (mut c, mut s) = (1.0f64, 0.0f64);
        for (n, (x, h)) in self.samples.iter().zip(&self.window).enumerate() {
            if n % RESEED == 0 {
                (s, c) = (w * n as f64).sin_cos();
            }
            let v = x * h;
            re += v * c;
            im -= v * s;
            (c, s) = (c * step_c - s * step_s, s * step_c + c * step_s);
        }
        2.0 * re.hypot(im) / self.window_sum
    }

    /// The standard deviation, in amplitude units, that the noise beside `f` adds to a line's
    /// amplitude read there: for noise of any colour that is locally flat, the Hann amplitudes
    /// of noise bins are Rayleigh with parameter σ (the per-component standard deviation),
    /// whose median is `σ √(2 ln 2)`; σ is what an amplitude `A ≫ σ` scatters by.
    pub fn noise_sigma_at(&self, f: f64) -> f64 {
        let s = &self.spectrum;
        let Some(centre) = s.nearest_index(f) else {
            return 0.0;
        };
        let lo = centre.saturating_sub(NOISE_HALF_WIDTH_BINS);
        let hi = (centre + NOISE_HALF_WIDTH_BINS + 1).min(s.len());
        let mut around: Vec<f64> = s.amplitude[lo..hi].to_vec();
        if around.is_empty() {
            return 0.0;
        }
        around.sort_by(f64::total_cmp);
        let median = around[around.len() / 2];
        median / (2.0 * std::f64::consts::LN_2).sqrt()
    }

    /// The RMS of the record between `low_hz` and `high_hz`, from the Hann spectrum by
    /// Parseval: `Σ a_k² / (2 · ENBW)` over the band's bins (a line inside the band reads its
    /// `A/√2`; a line's leakage beyond the edges is lost).
    pub fn band_rms(&self, low_hz: f64, high_hz: f64) -> f64 {
        let s = &self.spectrum;
        let enbw = Window::Hann.enbw_bins(s.record_length);
        let power: f64 = (0..s.len())
            .filter(|&i| {
                let f = s.frequency(i);
                f >= low_hz && f <= high_hz
            })
            .map(|i| s.amplitude[i] * s.amplitude[i] / 2.0)
            .sum();
        (power / enbw).sqrt()
    }

    /// The input frequency fn, Hz, of a drive of `kinematics` (its teeth and fixed part; the
    /// speed in it is ignored) from the record's carriers: [`estimate_input_hz`] on its Hann
    /// spectrum's peaks within 1 to 200 Hz (or ±2 % of `near_hz`), then refined to the
    /// maximum of the summed power of the carriers `C0`, `C−`, `C+` of orders 2..=`max_order`
    /// read at their own frequencies (a golden-section search over ±½ bin of the highest
    /// order). `None` if no carrier is found.
    pub fn estimate_input_hz(
        &self,
        kinematics: &Kinematics,
        near_hz: Option<f64>,
        max_order: u32,
    ) -> Option<f64> {
        let peaks = find_peaks(&self.spectrum, &PeakOptions::default());
        let range = near_hz.map_or((1.0, 200.0), |f| (0.98 * f, 1.02 * f));
        let coarse = estimate_input_hz(
            &self.spectrum,
            &peaks,
            kinematics.ratio,
            kinematics.output_same_direction,
            range,
            max_order,
        )?;
        // The signed output frequency per unit of fn.
        let fc = kinematics.signed_output_hz() / kinematics.input_hz;
        let multiples: Vec<f64> = (2..=max_order.max(2))
            .step_by(2)
            .flat_map(|n| {
                let n = n as f64;
                [n, n - (n - 1.0) * fc, n - (n + 1.0) * fc]
            })
            .collect();
        let top = multiples.iter().cloned().fold(1.0, f64::max);
        let power = |f: f64| -> f64 {
            multiples
                .iter()
                .map(|m| self.amplitude_at(m * f).powi(2))
                .sum()
        };
        let half = 0.5 * self.spectrum.bin_width() / top;
        Some(golden_max(
            power,
            coarse - half,
            coarse + half,
            1e-9 * coarse,
        ))
    }
}

/// The maximum of a unimodal `f` on `[a, b]` by golden-section search, to `tol`.
fn golden_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..200 {
        if (b - a).abs() <= tol {
            break;
        }
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::noise::Gaussian;

    #[test]
    fn a_line_reads_its_amplitude_between_bins_and_the_noise_its_sigma() {
        let fs = 4096.0;
        let n = 16384;
        let sigma = 0.01;
        let (a, f) = (0.5, 321.37);
        // White noise of σ per sample: per component of 2X/Σw, σ √(2 Σw²)/Σw = σ √(3/N).
        let expected_sigma = sigma * (3.0 / n as f64).sqrt();
        let mut ratios = Vec::new();
        let mut errors = Vec::new();
        for seed in 0..8 {
            let mut g = Gaussian::new(seed);
            let x: Vec<f64> = (0..n)
                .map(|i| {
                    let t = i as f64 / fs;
                    a * (std::f64::consts::TAU * f * t + 0.3).cos() + sigma * g.sample()
                })
                .collect();
            let r = RecordSpectrum::new(&x, fs).unwrap();
            ratios.push(r.noise_sigma_at(f) / expected_sigma);
            errors.push((r.amplitude_at(f) - a) / expected_sigma);
            if seed == 0 {
                // The band RMS of the tone and the noise: a²/2 + σ² (the band's share).
                let band = r.band_rms(300.0, 340.0);
                let expected = (a * a / 2.0 + sigma * sigma * 40.0 / (fs / 2.0)).sqrt();
                assert!((band / expected - 1.0).abs() < 0.01, "{band} vs {expected}");
            }
        }
        let mean_ratio = ratios.iter().sum::<f64>() / 8.0;
        assert!((mean_ratio - 1.0).abs() < 0.06, "{ratios:?}");
        // The amplitude's errors scatter by the noise's σ: their RMS within a factor of 1.6.
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / 8.0).sqrt();
        assert!((0.4..1.6).contains(&rms), "{errors:?}");
    }

    #[test]
    fn golden_section_finds_a_maximum() {
        let x = golden_max(|x| -(x - 0.3).powi(2), 0.0, 1.0, 1e-10);
        assert!((x - 0.3).abs() < 1e-8);
    }
}
