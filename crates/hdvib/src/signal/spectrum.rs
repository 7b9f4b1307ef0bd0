//! The one-sided amplitude spectrum of a record, the [`Spectrum`] type shared by the other
//! analyses, decibels, and the record length needed to resolve two lines.

use super::error::check_signal;
use super::fft::{map_indexed, planned_alongside};
use super::{Detrend, SignalError, Window};

/// An amplitude spectrum on an equally spaced frequency grid.
///
/// Produced by [`amplitude_spectrum`] (the DFT bins, `start_frequency = 0`), by
/// [`crate::signal::zoom_spectrum`] (a finer grid over a band) and by
/// [`crate::signal::Psd::amplitude`] (Welch). `amplitude[i]` is at
/// `start_frequency + i * frequency_step` Hz and is a peak amplitude in the signal's unit: a
/// sinusoid `A cos(2π f t + φ)` with `f` on a grid point reads `A` there (a constant `c` reads
/// `|c|` at 0 Hz).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Frequency of `amplitude[0]`, Hz (0 for a DFT spectrum).
    pub start_frequency: f64,
    /// Spacing of the grid, Hz (`sample_rate / record_length` for a DFT spectrum).
    pub frequency_step: f64,
    /// Peak amplitude at each grid frequency, in the signal's unit.
    pub amplitude: Vec<f64>,
    /// The window the record was multiplied by.
    pub window: Window,
    /// Length of the analysed record (or Welch segment), samples.
    pub record_length: usize,
    /// Sample rate of the record, Hz.
    pub sample_rate: f64,
}

impl Spectrum {
    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.amplitude.len()
    }

    /// True if there are no grid points.
    pub fn is_empty(&self) -> bool {
        self.amplitude.is_empty()
    }

    /// Frequency of grid point `i`, Hz.
    pub fn frequency(&self, i: usize) -> f64 {
        self.start_frequency + i as f64 * self.frequency_step
    }

    /// The frequency of every grid point, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.len()).map(|i| self.frequency(i)).collect()
    }

    /// The DFT resolution of the record, `sample_rate / record_length`, Hz (one "bin").
    pub fn bin_width(&self) -> f64 {
        self.sample_rate / self.record_length as f64
    }

    /// The grid spacing in bins of the record, `frequency_step / bin_width` (1 for a DFT
    /// spectrum, below 1 for a zoom).
    pub fn step_in_bins(&self) -> f64 {
        self.frequency_step / self.bin_width()
    }

    /// Index of the grid point nearest `frequency` Hz, or `None` if it is outside the grid (by more
    /// than half a step).
    pub fn nearest_index(&self, frequency: f64) -> Option<usize> {
        let position = ((frequency - self.start_frequency) / self.frequency_step).round();
        (position >= 0.0 && (position as usize) < self.len()).then_some(position as usize)
    }
}

/// The one-sided amplitude spectrum of the whole record `x` (sampled at `sample_rate` Hz).
///
/// `x` is detrended, multiplied by `window` (periodic form, [`Window::coefficients`]) and
/// transformed with a real FFT (realfft) of its own length `N` (no padding; any `N`). Bin `k`
/// (`k = 0 ..= N/2`, at `k · sample_rate / N` Hz) holds `c_k |X[k]| / Σ w`, with `c_k = 2` except
/// `c_0 = 1` and, for even `N`, `c_{N/2} = 1` (DC and Nyquist are not doubled): a sinusoid of
/// amplitude `A` on a bin reads `A`, a constant `c` reads `|c|` at DC (if not detrended away).
/// This is `2 |X| / (N · coherent gain)`. Between bins a sinusoid reads less, by
/// [`Window::relative_response`] (scalloping); [`crate::signal::find_peaks`] corrects for it.
///
/// Errors: [`SignalError::SampleRate`], [`SignalError::Empty`], [`SignalError::NonFinite`].
pub fn amplitude_spectrum(
    x: &[f64],
    sample_rate: f64,
    window: Window,
    detrend: Detrend,
) -> Result<Spectrum, SignalError> {
    check_signal(x, sample_rate)?;
    let n = x.len();
    let (mut fft, (mut input, sum_w)) = planned_alongside(n, || {
        let mut input = x.to_vec();
        detrend.apply_in_place(&mut input);
        // The window's samples as they are applied (summed in the order `Σ w` would take them).
        let mut sum_w = -0.0;
        for (i, v) in input.iter_mut().enumerate() {
            let wk = window.coefficient(i, n);
            *v *= wk;
            sum_w += wk;
        }
        (input, sum_w)
    });
    let amplitude = map_indexed(fft.run_on(&mut input), |k, v| {
        one_sided_factor(k, n) * v.norm() / sum_w
    });
    Ok(Spectrum {
        start_frequency: 0.0,
        frequency_step: sample_rate / n as f64,
        amplitude,
        window,
        record_length: n,
        sample_rate,
    })
}

/// 2 for the bins of a length-`n` DFT that stand for a positive and a negative frequency, 1 for
/// DC and (even `n`) Nyquist.
pub(crate) fn one_sided_factor(k: usize, n: usize) -> f64 {
    if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
        1.0
    } else {
        2.0
    }
}

/// `20 log10(amplitude / reference)`, dB. An amplitude of 0 gives `-inf`; `reference` must be
/// positive (e.g. 1 for "dB re 1 unit", or the largest amplitude for dB below it).
pub fn to_db(amplitude: f64, reference: f64) -> f64 {
    20.0 * (amplitude / reference).log10()
}

/// The shortest record, in samples, in which `window` resolves two lines `spacing` Hz apart at
/// `sample_rate` Hz, by the Rayleigh criterion: the spacing is at least the main-lobe half-width
/// ([`Window::main_lobe_half_width`], bins of `sample_rate / N`), so each line sits on the other's
/// first null. That is `N >= half_width · sample_rate / spacing`, rounded up. (Lines exactly that
/// far apart may still merge for some phases; 1.5 times longer keeps a dip between them.) Zoom
/// spectra do not change it: they interpolate the same record.
///
/// Errors: [`SignalError::SampleRate`]; [`SignalError::Parameter`] if `spacing` is not finite and
/// positive.
pub fn required_samples(
    window: Window,
    sample_rate: f64,
    spacing: f64,
) -> Result<usize, SignalError> {
    // Beyond 2^53 a count is not an integer any more: cap it there (no record is that long).
    Ok(required_exact(window, sample_rate, spacing)?.min(9.007_199_254_740_992e15) as usize)
}

/// [`required_samples`] as a float, uncapped.
fn required_exact(window: Window, sample_rate: f64, spacing: f64) -> Result<f64, SignalError> {
    if !(sample_rate.is_finite() && sample_rate > 0.0) {
        return Err(SignalError::SampleRate(sample_rate));
    }
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(SignalError::Parameter {
            name: "spacing",
            value: spacing.to_string(),
            expected: "the line spacing must be a finite number of Hz > 0".into(),
        });
    }
    // Guard the ceiling against rounding just above an integer.
    let exact = window.main_lobe_half_width() * sample_rate / spacing;
    Ok((exact * (1.0 - 1e-12)).ceil().max(1.0))
}

/// Check that a record of `samples` samples at `sample_rate` Hz resolves lines `spacing` Hz apart
/// with `window` ([`required_samples`]); [`SignalError::TooShort`] says how long it must be.
pub fn check_resolution(
    samples: usize,
    sample_rate: f64,
    window: Window,
    spacing: f64,
) -> Result<(), SignalError> {
    let required = required_exact(window, sample_rate, spacing)?;
    if (samples as f64) < required {
        return Err(SignalError::TooShort {
            samples,
            duration: samples as f64 / sample_rate,
            spacing,
            required,
            required_duration: required / sample_rate,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolution_rule() {
        // Hann at 51.2 kHz, lines 1 Hz apart: 2 bins of 1 Hz → 102400 samples (2 s).
        assert_eq!(
            required_samples(Window::Hann, 51200.0, 1.0).unwrap(),
            102_400
        );
        assert!(check_resolution(102_400, 51200.0, Window::Hann, 1.0).is_ok());
        let err = check_resolution(102_399, 51200.0, Window::Hann, 1.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "record of 102399 samples (1.99998046875 s) cannot resolve lines 1 Hz apart: it \
             must be at least 102400 samples (2 s) long"
        );
        assert_eq!(
            required_samples(Window::FlatTop, 1000.0, 3.0).unwrap(),
            1667
        );
    }

    #[test]
    fn db() {
        assert!((to_db(10.0, 1.0) - 20.0).abs() < 1e-12);
        assert!((to_db(0.5, 1.0) + 6.020599913279624).abs() < 1e-12);
        assert_eq!(to_db(0.0, 1.0), f64::NEG_INFINITY);
    }
}
