//! The frequency uncertainty of a refined peak (docs/model.md §9.16,
//! `hdvib::signal::frequency_sigma_factor`) against Monte Carlo: one sinusoid in white Gaussian
//! noise, many noise draws, the spread of the refined frequency compared with the predicted
//! standard deviation (from each draw's own floor and amplitude, as matching uses it).

use std::f64::consts::PI;

use hdvib::signal::{
    amplitude_spectrum, find_peaks, frequency_sigma_factor, refinement_penalty, Detrend,
    PeakOptions, Window,
};

mod common;
use common::Lcg;

/// (empirical standard deviation, mean predicted σ) of the refined frequency, Hz, over `draws`.
fn spread(window: Window, offset_bins: f64, snr_amplitude: f64, draws: usize) -> (f64, f64) {
    let (fs, n) = (4096.0, 4096usize);
    let f0 = 300.0 + offset_bins; // bins of 1 Hz
    let sigma = 1.0;
    let amplitude = snr_amplitude * sigma;
    let mut rng = Lcg(0x5eed + (offset_bins * 1000.0) as u64);
    let (mut errors, mut predicted) = (Vec::new(), Vec::new());
    for draw in 0..draws {
        let phase = draw as f64 * 0.7;
        let x: Vec<f64> = (0..n)
            .map(|k| {
                amplitude * (2.0 * PI * f0 * k as f64 / fs + phase).cos() + sigma * rng.gaussian()
            })
            .collect();
        let s = amplitude_spectrum(&x, fs, window, Detrend::Mean).unwrap();
        let factor = frequency_sigma_factor(&s);
        let peaks = find_peaks(&s, &PeakOptions::default());
        let p = peaks
            .iter()
            .min_by(|a, b| {
                (a.frequency - f0)
                    .abs()
                    .total_cmp(&(b.frequency - f0).abs())
            })
            .expect("the tone is a peak");
        errors.push(p.frequency - f0);
        predicted.push(factor * p.floor / p.amplitude);
    }
    let m = draws as f64;
    let mean = errors.iter().sum::<f64>() / m;
    let sd = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (m - 1.0)).sqrt();
    (sd, predicted.iter().sum::<f64>() / m)
}

#[test]
fn refined_frequency_spread_is_the_predicted_sigma() {
    // A tone 0.5 (amplitude over σ): 26 dB above the floor of 4096 samples' Hann spectrum.
    for window in Window::ALL {
        for offset in [0.0, 0.1, 0.25, 0.4, 0.5] {
            let (sd, predicted) = spread(window, offset, 1.0, 400);
            let ratio = sd / predicted;
            eprintln!(
                "{window} offset {offset}: sd {sd:.3e} Hz, predicted {predicted:.3e} Hz, ratio {ratio:.3}"
            );
            // Never understated (400 draws: the sample sd is within about 7 % at 2 sigma) ...
            assert!(
                ratio < 1.1,
                "{window} at {offset} bin: sd {sd} over predicted {predicted}"
            );
            // ... and not loose by more than the penalty and the floor's lift by leakage.
            if window != Window::FlatTop {
                let crb = predicted / refinement_penalty(window);
                assert!(
                    sd > 0.65 * crb,
                    "{window} at {offset} bin: sd {sd} far below the bound {crb}"
                );
            }
        }
    }
}
