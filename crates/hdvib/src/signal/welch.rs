//! Welch's averaged periodogram: the power spectral density of a record, and its amplitude form.

use super::error::{check_segments, check_signal};
use super::fft::RealForward;
use super::spectrum::one_sided_factor;
use super::{Detrend, SignalError, Spectrum, Window};

/// How [`welch`] cuts and prepares its segments.
///
/// [`WelchOptions::new`] and `Default` follow `scipy.signal.welch`'s defaults: Hann window,
/// half-segment overlap, `detrend='constant'` (mean removed per segment); the default segment is
/// 256 samples as in scipy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchOptions {
    /// Samples per segment (scipy `nperseg`); ≥ 1 and at most the record length. Its inverse
    /// sets the resolution: bins of `sample_rate / segment_length` Hz. Default 256.
    pub segment_length: usize,
    /// Samples shared by consecutive segments (scipy `noverlap`); below `segment_length`.
    /// Default `segment_length / 2`.
    pub overlap: usize,
    /// Window applied to each segment. Default [`Window::Hann`].
    pub window: Window,
    /// Trend removed from each segment before windowing. Default [`Detrend::Mean`].
    pub detrend: Detrend,
}

impl WelchOptions {
    /// Segments of `segment_length` samples, half overlapping, Hann window, mean removed.
    pub fn new(segment_length: usize) -> Self {
        WelchOptions {
            segment_length,
            overlap: segment_length / 2,
            window: Window::Hann,
            detrend: Detrend::Mean,
        }
    }
}

impl Default for WelchOptions {
    fn default() -> Self {
        WelchOptions::new(256)
    }
}

/// A one-sided power spectral density on the DFT bins of a Welch segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin spacing, `sample_rate / segment_length`, Hz. Bin `k` is at `k · frequency_step`.
    pub frequency_step: f64,
    /// One-sided density, (signal unit)²/Hz, bins `0 ..= segment_length / 2`: every bin but DC
    /// and (even `segment_length`) Nyquist holds its negative-frequency twin too, so
    /// `Σ density · frequency_step` ([`Psd::mean_square`]) estimates the mean square of the
    /// (detrended) signal.
    pub density: Vec<f64>,
    /// Number of segments averaged.
    pub segments: usize,
    /// Segment length, samples.
    pub segment_length: usize,
    /// Window applied to each segment.
    pub window: Window,
    /// Sample rate, Hz.
    pub sample_rate: f64,
}

impl Psd {
    /// Number of bins.
    pub fn len(&self) -> usize {
        self.density.len()
    }

    /// True if there are no bins.
    pub fn is_empty(&self) -> bool {
        self.density.is_empty()
    }

    /// Frequency of bin `k`, Hz.
    pub fn frequency(&self, k: usize) -> f64 {
        k as f64 * self.frequency_step
    }

    /// The frequency of every bin, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.len()).map(|k| self.frequency(k)).collect()
    }

    /// `Σ density · frequency_step`, (signal unit)²: the power in the spectrum. For a rectangular
    /// window it is exactly the mean square of the detrended segments (Parseval); for other
    /// windows, an estimate of it.
    pub fn mean_square(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.frequency_step
    }

    /// The amplitude form: bin `k` holds `sqrt(c_k · density[k] · ENBW)` with the window's
    /// noise-equivalent bandwidth `ENBW` in Hz ([`Window::enbw_bins`] times `frequency_step`)
    /// and `c_k` = 2 except 1 at DC and Nyquist. This is scipy's `scaling='spectrum'` power
    /// spectrum `P` turned into a peak amplitude, `sqrt(c_k P[k])` (the RMS average of the
    /// segments' [`crate::signal::amplitude_spectrum`]): a stationary sinusoid of amplitude `A`
    /// on a bin reads `A`.
    pub fn amplitude(&self) -> Spectrum {
        let enbw_hz = self.window.enbw_bins(self.segment_length) * self.frequency_step;
        let amplitude = self
            .density
            .iter()
            .enumerate()
            .map(|(k, d)| (one_sided_factor(k, self.segment_length) * d * enbw_hz).sqrt())
            .collect();
        Spectrum {
            start_frequency: 0.0,
            frequency_step: self.frequency_step,
            amplitude,
            window: self.window,
            record_length: self.segment_length,
            sample_rate: self.sample_rate,
        }
    }
}

/// Welch's estimate of the one-sided PSD of `x` (sampled at `sample_rate` Hz), as
/// `scipy.signal.welch(x, fs, window, nperseg, noverlap, detrend, scaling='density',
/// average='mean')` computes it.
///
/// Segments of `segment_length` samples start every `segment_length - overlap` samples from the
/// first; samples after the last whole segment are not used. Each is detrended, windowed (`w`)
/// and transformed; `|X[k]|² / (sample_rate Σ w²)` is averaged over the segments and doubled
/// except at DC and (even length) Nyquist.
///
/// Errors: [`SignalError::SampleRate`], [`SignalError::Empty`], [`SignalError::NonFinite`],
/// [`SignalError::Parameter`] (zero segment length, overlap not below it),
/// [`SignalError::SegmentTooLong`].
pub fn welch(x: &[f64], sample_rate: f64, options: &WelchOptions) -> Result<Psd, SignalError> {
    check_signal(x, sample_rate)?;
    let n = options.segment_length;
    check_segments(n, options.overlap, x.len())?;
    let step = n - options.overlap;
    let segments = (x.len() - n) / step + 1;
    let w = options.window.coefficients(n);
    let mut fft = RealForward::new(n);
    let mut power = vec![0.0; n / 2 + 1];
    for s in 0..segments {
        let input = fft.input();
        input.copy_from_slice(&x[s * step..s * step + n]);
        options.detrend.apply_in_place(input);
        input.iter_mut().zip(&w).for_each(|(v, wk)| *v *= wk);
        for (p, v) in power.iter_mut().zip(fft.run()) {
            *p += v.norm_sqr();
        }
    }
    let scale = 1.0 / (sample_rate * w.iter().map(|v| v * v).sum::<f64>() * segments as f64);
    let density = power
        .iter()
        .enumerate()
        .map(|(k, p)| one_sided_factor(k, n) * p * scale)
        .collect();
    Ok(Psd {
        frequency_step: sample_rate / n as f64,
        density,
        segments,
        segment_length: n,
        window: options.window,
        sample_rate,
    })
}

/// [`welch`] in amplitude form ([`Psd::amplitude`]): the RMS-averaged one-sided amplitude
/// spectrum of the segments, in the signal's unit, where a sinusoid of amplitude `A` on a bin
/// reads `A`.
pub fn welch_amplitude(
    x: &[f64],
    sample_rate: f64,
    options: &WelchOptions,
) -> Result<Spectrum, SignalError> {
    Ok(welch(x, sample_rate, options)?.amplitude())
}
