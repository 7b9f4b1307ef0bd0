//! `hdvib::signal::amplitude_spectrum` and `Window` against independent oracles: an O(N²) DFT,
//! Parseval's theorem, closed-form window gains, and off-bin sinusoids.

use std::f64::consts::PI;

use hdvib::signal::{amplitude_spectrum, Detrend, Window};

mod common;
use common::Lcg;

fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut g = Lcg(seed);
    (0..n).map(|_| g.next()).collect()
}

/// |X[k]| for k = 0 ..= n/2 by the defining sum, twiddles reduced exactly ((j k) mod n).
fn naive_dft_magnitudes(y: &[f64]) -> Vec<f64> {
    let n = y.len();
    (0..=n / 2)
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in y.iter().enumerate() {
                let phase = 2.0 * PI * ((j * k) % n) as f64 / n as f64;
                re += v * phase.cos();
                im -= v * phase.sin();
            }
            re.hypot(im)
        })
        .collect()
}

#[test]
fn fft_spectrum_equals_naive_dft() {
    for (n, seed) in [(1000usize, 1u64), (1024, 2), (1023, 3), (7, 4), (1, 5)] {
        let x: Vec<f64> = noise(n, seed).iter().map(|v| v + 0.25).collect();
        // Rectangular, nothing removed: bin k is c_k |X_k| / n.
        let s = amplitude_spectrum(&x, 1000.0, Window::Rectangular, Detrend::None).unwrap();
        let oracle = naive_dft_magnitudes(&x);
        assert_eq!(s.len(), n / 2 + 1);
        let scale = oracle.iter().cloned().fold(0.0, f64::max);
        for (k, (a, o)) in s.amplitude.iter().zip(&oracle).enumerate() {
            let c = if k == 0 || (n % 2 == 0 && k == n / 2) {
                1.0
            } else {
                2.0
            };
            let expected = c * o / n as f64;
            assert!(
                (a - expected).abs() <= 1e-12 * scale * c / n as f64,
                "n={n} bin {k}: {a} vs {expected}"
            );
        }
        // Hann with the mean removed, the oracle doing both itself.
        let mean = x.iter().sum::<f64>() / n as f64;
        let hann: Vec<f64> = (0..n)
            .map(|j| {
                if n == 1 {
                    1.0
                } else {
                    0.5 - 0.5 * (2.0 * PI * j as f64 / n as f64).cos()
                }
            })
            .collect();
        let y: Vec<f64> = x.iter().zip(&hann).map(|(v, w)| (v - mean) * w).collect();
        let oracle = naive_dft_magnitudes(&y);
        let sum_w: f64 = hann.iter().sum();
        let s = amplitude_spectrum(&x, 1000.0, Window::Hann, Detrend::Mean).unwrap();
        let scale = oracle.iter().cloned().fold(0.0, f64::max).max(1e-300);
        for (k, (a, o)) in s.amplitude.iter().zip(&oracle).enumerate() {
            let c = if k == 0 || (n % 2 == 0 && k == n / 2) {
                1.0
            } else {
                2.0
            };
            let expected = c * o / sum_w;
            assert!(
                (a - expected).abs() <= 1e-12 * c * scale / sum_w + 1e-15,
                "hann n={n} bin {k}: {a} vs {expected}"
            );
        }
    }
}

#[test]
fn parseval_rectangular() {
    // mean(x²) = a_0² + Σ_interior a_k² / 2 + a_Nyquist² for the one-sided amplitudes.
    for n in [4096usize, 4095, 10] {
        let x = noise(n, 42 + n as u64);
        let s = amplitude_spectrum(&x, 51200.0, Window::Rectangular, Detrend::None).unwrap();
        let power: f64 = s
            .amplitude
            .iter()
            .enumerate()
            .map(|(k, a)| {
                if k == 0 || (n % 2 == 0 && k == n / 2) {
                    a * a
                } else {
                    a * a / 2.0
                }
            })
            .sum();
        let mean_square = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
        assert!(
            (power - mean_square).abs() <= 1e-12 * mean_square,
            "n={n}: {power} vs {mean_square}"
        );
    }
}

#[test]
fn on_bin_sinusoid_dc_and_nyquist_read_their_amplitude() {
    let n = 1024;
    let fs = 1024.0;
    for window in Window::ALL {
        // 0.8 cos at bin 100, offset 0.3, 0.2 at Nyquist
        let x: Vec<f64> = (0..n)
            .map(|k| {
                0.3 + 0.8 * (2.0 * PI * 100.0 * k as f64 / fs + 1.0).cos()
                    + 0.2 * if k % 2 == 0 { 1.0 } else { -1.0 }
            })
            .collect();
        let s = amplitude_spectrum(&x, fs, window, Detrend::None).unwrap();
        assert_eq!(s.frequency_step, 1.0);
        assert!((s.amplitude[100] - 0.8).abs() < 1e-12, "{window}");
        // Window leakage from the other components is below 1e-12 only for far-off bins, so DC
        // and Nyquist are checked on the rectangular window (exactly orthogonal).
        if window == Window::Rectangular {
            assert!((s.amplitude[0] - 0.3).abs() < 1e-12);
            assert!((s.amplitude[512] - 0.2).abs() < 1e-12);
        }
        let s = amplitude_spectrum(&x, fs, window, Detrend::Mean).unwrap();
        if window == Window::Rectangular {
            assert!(s.amplitude[0] < 1e-12);
        }
    }
}

#[test]
fn window_coefficients_and_gains() {
    // Periodic form: w[n] = Σ (-1)^m a_m cos(2π m n / N); peak 1 at N/2 for every window but
    // flat top (whose peak is Σ a_m = 1.000000003).
    let n = 16;
    let hann = Window::Hann.coefficients(n);
    assert_eq!(hann[0], 0.0);
    assert!((hann[8] - 1.0).abs() < 1e-15);
    assert!((hann[4] - 0.5).abs() < 1e-15);
    assert!((Window::Hamming.coefficients(n)[0] - 0.08).abs() < 1e-15);
    assert!((Window::BlackmanHarris.coefficients(n)[0] - 6e-5).abs() < 1e-15);
    assert!((Window::FlatTop.coefficients(n)[8] - 1.000000003).abs() < 1e-15);
    assert_eq!(Window::Rectangular.coefficients(3), vec![1.0; 3]);
    assert_eq!(Window::Hann.coefficients(1), vec![1.0]);
    assert!(Window::Hann.coefficients(0).is_empty());
    // For the periodic form, coherent gain = a_0 and ENBW = N Σw²/(Σw)² =
    // (a_0² + Σ_{m>0} a_m²/2) / a_0² exactly (the cosines are orthogonal over N samples).
    for w in Window::ALL {
        let a = w.cosine_terms();
        let cg = w.coherent_gain(4096);
        assert!((cg - a[0]).abs() < 1e-14, "{w}: {cg}");
        let enbw = (a[0] * a[0] + a[1..].iter().map(|v| v * v / 2.0).sum::<f64>()) / (a[0] * a[0]);
        assert!((w.enbw_bins(4096) - enbw).abs() < 1e-12, "{w}");
    }
    assert!((Window::Hann.enbw_bins(4096) - 1.5).abs() < 1e-12);
    assert!((Window::FlatTop.enbw_bins(4096) - 3.770246447443429).abs() < 1e-9);
}

/// Off-bin sinusoids, 8192 samples at 51.2 kHz: with the flat-top window the highest bin reads
/// the amplitude within the window's scalloping (measured here; under 0.1 % up to 0.45 bin off).
#[test]
fn flat_top_reads_off_bin_amplitude() {
    let n = 8192;
    let fs = 51200.0;
    let amp = 1.3;
    let mut worst_to_045 = 0.0f64;
    let mut worst = 0.0f64;
    for k0 in [100usize, 537, 1500, 3001] {
        for delta in [0.1, 0.2, 0.3, 0.4, 0.45, 0.5] {
            for phase in [0.0, 1.1, 2.5] {
                let f = (k0 as f64 + delta) * fs / n as f64;
                let x: Vec<f64> = (0..n)
                    .map(|k| amp * (2.0 * PI * f * k as f64 / fs + phase).cos())
                    .collect();
                let s = amplitude_spectrum(&x, fs, Window::FlatTop, Detrend::None).unwrap();
                let top = s.amplitude[k0 - 8..k0 + 9]
                    .iter()
                    .cloned()
                    .fold(0.0, f64::max);
                let err = (top / amp - 1.0).abs();
                worst = worst.max(err);
                if delta <= 0.45 {
                    worst_to_045 = worst_to_045.max(err);
                }
            }
        }
    }
    println!("flat-top raw amplitude: worst {worst:.3e} (to 0.45 bin: {worst_to_045:.3e})");
    assert!(worst_to_045 < 1e-3, "{worst_to_045}");
    // 0.5 bin off: scipy's flat top scallops by 0.1125 %.
    assert!(worst < 1.15e-3 && worst > 1.10e-3, "{worst}");
}
