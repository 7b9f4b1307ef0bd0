//! Zoom spectrum: the DFT of a windowed record on a fine, equally spaced grid over a band,
//! by the chirp-z transform (Bluestein's algorithm).

use std::f64::consts::PI;

use realfft::num_complex::Complex64;

use super::error::{check_band, check_signal};
use super::fft::{complex_fft, RealForward};
use super::{Detrend, SignalError, Spectrum, Window};

/// The amplitude spectrum of the record `x` (sampled at `sample_rate` Hz) at `points` equally
/// spaced frequencies from `low` to `high` Hz inclusive (step `(high - low) / (points - 1)`,
/// which may be any fraction of the bin `sample_rate / N`).
///
/// The record is detrended and windowed exactly as in [`crate::signal::amplitude_spectrum`], and
/// its DTFT `X(f) = Σ_n y[n] e^{-2πi f n / sample_rate}` is evaluated at each grid frequency by the
/// chirp-z transform (Bluestein: one convolution of length `N + points - 1`, rounded up to a
/// power of two, done with FFTs), so the cost is `O((N + points) log(N + points))` rather than
/// the `O(N · points)` of a direct evaluation. The scaling is that of `amplitude_spectrum`:
/// `2 |X(f)| / Σ w`, or `|X(f)| / Σ w` at exactly 0 Hz and exactly `sample_rate / 2`, so a grid
/// frequency that is a DFT bin reads what `amplitude_spectrum` reads there, and a sinusoid of
/// amplitude `A` exactly at a grid frequency reads `A` wherever that is between the bins (up to the
/// leakage of its negative-frequency image).
///
/// A zoom samples the record's spectrum more finely; it does not resolve lines closer than the
/// record allows ([`crate::signal::required_samples`]).
///
/// Errors: [`SignalError::SampleRate`], [`SignalError::Empty`], [`SignalError::NonFinite`],
/// [`SignalError::Band`] unless `0 <= low < high <= sample_rate / 2`, [`SignalError::Parameter`]
/// if `points < 2`.
pub fn zoom_spectrum(
    x: &[f64],
    sample_rate: f64,
    low: f64,
    high: f64,
    points: usize,
    window: Window,
    detrend: Detrend,
) -> Result<Spectrum, SignalError> {
    check_signal(x, sample_rate)?;
    check_band(low, high, sample_rate)?;
    if points < 2 {
        return Err(SignalError::Parameter {
            name: "points",
            value: points.to_string(),
            expected: "a zoom needs at least 2 frequencies (the band's edges)".into(),
        });
    }
    let n = x.len();
    let step = (high - low) / (points - 1) as f64;
    let w = window.coefficients(n);
    let sum_w: f64 = w.iter().sum();
    let mut y = detrend.apply(x);
    y.iter_mut().zip(&w).for_each(|(v, wk)| *v *= wk);

    // X_m = Σ_n y_n e^{-2πi (low + m step) n / fs}; with nm = (n² + m² - (m - n)²) / 2:
    // X_m = c_m Σ_n (y_n e^{-2πi low n / fs} c_n) conj(c_{m-n}), c_k = e^{-iπ step k² / fs}.
    let half_rate = step / (2.0 * sample_rate); // cycles per k² of the chirp
    let chirp = |k: usize| unit(-cycles(half_rate, (k as u128) * (k as u128)));
    let length = (n + points - 1).next_power_of_two();
    let mut u = vec![Complex64::new(0.0, 0.0); length];
    for (j, (slot, yj)) in u.iter_mut().zip(&y).enumerate() {
        let shift = unit(-cycles(low / sample_rate, j as u128));
        *slot = *yj * shift * chirp(j);
    }
    let mut v = vec![Complex64::new(0.0, 0.0); length];
    for (m, slot) in v.iter_mut().enumerate().take(points) {
        *slot = chirp(m).conj();
    }
    for j in 1..n {
        v[length - j] = chirp(j).conj();
    }
    let mut fft = RealForward::new(length);
    complex_fft(&mut u, &mut fft, false);
    complex_fft(&mut v, &mut fft, false);
    u.iter_mut().zip(&v).for_each(|(a, b)| *a *= b);
    complex_fft(&mut u, &mut fft, true);

    let tolerance = 1e-9 * step;
    let amplitude = (0..points)
        .map(|m| {
            let f = low + m as f64 * step;
            let factor = if f.abs() <= tolerance || (f - sample_rate / 2.0).abs() <= tolerance {
                1.0
            } else {
                2.0
            };
            factor * (u[m] * chirp(m)).norm() / (length as f64 * sum_w)
        })
        .collect();
    Ok(Spectrum {
        start_frequency: low,
        frequency_step: step,
        amplitude,
        window,
        record_length: n,
        sample_rate,
    })
}

/// `e^{2πi t}` for `t` in cycles.
fn unit(t: f64) -> Complex64 {
    Complex64::from_polar(1.0, 2.0 * PI * t)
}

/// The fractional part (in `[-0.5, 0.5]`) of `rate · k` cycles, with `k` an exact integer, kept
/// accurate when the product is large (`k` up to 2^64 and more): the integer part is dropped
/// exactly, using the rounding error of each product (fused multiply-add).
fn cycles(rate: f64, k: u128) -> f64 {
    let high = (k >> 32) as f64;
    let low = (k & 0xffff_ffff) as f64;
    frac_product(rate * 4_294_967_296.0, high) + frac_product(rate, low)
}

/// `a · b` modulo 1, exactly up to the final rounding.
fn frac_product(a: f64, b: f64) -> f64 {
    let p = a * b;
    let e = a.mul_add(b, -p);
    (p - p.round()) + e
}
