//! `hdvib::signal::zoom_spectrum` (chirp-z) against a direct DFT at the same frequencies, and its
//! scaling against `amplitude_spectrum`.

use std::f64::consts::PI;

use hdvib::signal::{amplitude_spectrum, zoom_spectrum, Detrend, Window};

mod common;
use common::Lcg;

/// 2|Σ y_n e^{-2πi f n/fs}| / Σw at each frequency, by the defining sum (O(N M)); the phase
/// `f n / fs` is reduced to its fractional part before the 2π.
fn direct(x: &[f64], fs: f64, window: Window, freqs: &[f64]) -> Vec<f64> {
    let w = window.coefficients(x.len());
    let sum_w: f64 = w.iter().sum();
    freqs
        .iter()
        .map(|f| {
            let (mut re, mut im) = (0.0, 0.0);
            for (n, (v, wn)) in x.iter().zip(&w).enumerate() {
                let cycles = f / fs * n as f64;
                let phase = 2.0 * PI * (cycles - cycles.round());
                re += v * wn * phase.cos();
                im -= v * wn * phase.sin();
            }
            let factor = if *f == 0.0 || *f == fs / 2.0 {
                1.0
            } else {
                2.0
            };
            factor * re.hypot(im) / sum_w
        })
        .collect()
}

#[test]
fn equals_direct_dft_at_the_same_frequencies() {
    let fs = 51200.0;
    let mut g = Lcg(7);
    let mut worst = 0.0f64;
    for (n, low, high, points, window) in [
        (4096usize, 1000.0, 1100.0, 301usize, Window::Hann),
        (3000, 0.0, 25600.0, 129, Window::FlatTop),
        (8192, 12345.6, 12351.3, 1000, Window::Rectangular),
        (1, 0.0, 100.0, 5, Window::Hann),
        (17, 3.0, 25000.0, 2, Window::BlackmanHarris),
    ] {
        let x: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * 1037.3 * k as f64 / fs).sin() + 0.1 * g.next())
            .collect();
        let z = zoom_spectrum(&x, fs, low, high, points, window, Detrend::None).unwrap();
        assert_eq!(z.len(), points);
        assert_eq!(z.frequency(0), low);
        assert!((z.frequency(points - 1) - high).abs() < 1e-9 * high);
        let oracle = direct(&x, fs, window, &z.frequencies());
        let scale = oracle.iter().cloned().fold(0.0, f64::max);
        for (i, (a, o)) in z.amplitude.iter().zip(&oracle).enumerate() {
            let err = (a - o).abs() / scale;
            worst = worst.max(err);
            assert!(err < 1e-10, "n={n} [{low}, {high}] point {i}: {a} vs {o}");
        }
    }
    // The worst case is the band far from the tone (in-band amplitudes ~1e-3 of the tone's).
    println!("zoom vs direct DFT: worst error {worst:.2e} of the largest in-band amplitude");
}

#[test]
fn bin_frequencies_read_what_amplitude_spectrum_reads() {
    let fs = 1000.0;
    let mut g = Lcg(11);
    let x: Vec<f64> = (0..1000).map(|_| g.next() + 0.5).collect();
    for detrend in [Detrend::None, Detrend::Mean, Detrend::Linear] {
        let s = amplitude_spectrum(&x, fs, Window::Hamming, detrend).unwrap();
        // 1 Hz bins; the whole axis 0 ..= 500 Hz at 0.25 Hz: every 4th point is a bin.
        let z = zoom_spectrum(&x, fs, 0.0, 500.0, 2001, Window::Hamming, detrend).unwrap();
        let scale = s.amplitude.iter().cloned().fold(0.0, f64::max);
        for (k, a) in s.amplitude.iter().enumerate() {
            assert!(
                (z.amplitude[4 * k] - a).abs() < 1e-11 * scale,
                "{detrend:?} bin {k}: {} vs {a}",
                z.amplitude[4 * k]
            );
        }
    }
}

#[test]
fn sinusoid_on_a_zoom_point_reads_its_amplitude() {
    // 0.25 bin off the DFT grid, far from DC: the zoom point on it reads A (Hann would scallop
    // 6.5 % on the bins).
    let fs = 51200.0;
    let n = 8192;
    let f = (1000.0 + 0.25) * fs / n as f64;
    let x: Vec<f64> = (0..n)
        .map(|k| 2.0 * (2.0 * PI * f * k as f64 / fs + 0.4).cos())
        .collect();
    let step = fs / n as f64 / 8.0;
    let z = zoom_spectrum(
        &x,
        fs,
        f - 40.0 * step,
        f + 40.0 * step,
        81,
        Window::Hann,
        Detrend::Mean,
    )
    .unwrap();
    assert!((z.frequency(40) - f).abs() < 1e-9);
    assert!((z.amplitude[40] - 2.0).abs() < 1e-6, "{}", z.amplitude[40]);
    let s = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
    assert!((s.amplitude[1000] / 2.0 - Window::Hann.relative_response(n, 0.25)).abs() < 1e-6);
}
