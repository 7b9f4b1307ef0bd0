//! `envelope --auto` against records whose answer is known (issue 24 items 3-4): impulses ringing
//! at 3 kHz beside a steady tone, a tone alone, and a record whose high bands hold nothing but
//! round-off. The oracle is the record's construction: the impulses' rate (37 Hz) and their
//! resonance (3 kHz), or that nothing in it is impulsive.

mod common;

use std::f64::consts::TAU;

use common::Lcg;
use hdvib::analysis::{
    analyze_envelope, EnvelopeAnalysis, EnvelopeBand, EnvelopeOptions, AUTO_SIGNIFICANCE,
};
use hdvib::signal::kurtogram;

const FS: f64 = 51_200.0;
const N: usize = 102_400; // 2 s
const RATE: f64 = 37.0;

/// The record: unit Gaussian noise, a steady `5 sin(2π tone t)`, and impulses at 37 Hz,
/// each `3 gain exp(−600 t) sin(2π 3000 t)` (every impulse rings on past the next's start).
fn record(gain: f64, tone: f64, seed: u64) -> Vec<f64> {
    let mut rng = Lcg(seed);
    (0..N)
        .map(|j| {
            let t = j as f64 / FS;
            let mut v = rng.gaussian() + 5.0 * (TAU * tone * t).sin();
            let mut start = (t * RATE).floor() / RATE;
            while start >= 0.0 && t - start < 0.05 {
                let u = t - start;
                v += 3.0 * gain * (-600.0 * u).exp() * (TAU * 3000.0 * u).sin();
                start -= 1.0 / RATE;
            }
            v
        })
        .collect()
}

fn auto(x: &[f64]) -> EnvelopeAnalysis {
    analyze_envelope(
        x,
        FS,
        &EnvelopeOptions::new(EnvelopeBand::Auto {
            max_level: None,
            max_hz: None,
        }),
        None,
    )
    .unwrap()
}

#[test]
fn envelope_auto_finds_impulses_beside_a_steady_tone_at_every_level_and_tone() {
    // Before the kurtogram's bands had smooth edges, a 5 sin(2π 1000 t) tone on a band edge gave
    // the band just below it (950-1000 Hz) kurtosis 7.9, the largest: its envelope was the
    // tone's leakage, and its strongest "peak" 20.5 kHz at 1e-16.
    for gain in [1.0, 2.0, 8.0] {
        for tone in [500.0, 1000.0, 5000.0] {
            let a = auto(&record(gain, tone, 24));
            let r = &a.report;
            let top = r.peaks[0];
            eprintln!(
                "impulses {gain}x, tone {tone} Hz: band {:.0}..{:.0} Hz, K = {:.2}, strongest \
                 {:.3} Hz ({:.3e})",
                r.band[0],
                r.band[1],
                r.band_kurtosis.unwrap(),
                top.hz,
                top.amplitude
            );
            assert!(r.band_warning.is_none(), "{:?}", r.band_warning);
            // The band is not the tone's: the tone lies outside its filter.
            let reach = 0.5 * r.taper_hz;
            assert!(
                tone < r.band[0] - reach || tone > r.band[1] + reach,
                "{gain}x, {tone} Hz: {:?}",
                r.band
            );
            // The strongest envelope line is the impulses' rate or one of its harmonics.
            let order = (top.hz / RATE).round();
            assert!(
                order >= 1.0 && (top.hz - order * RATE).abs() < 2.0 * r.frequency_step,
                "{gain}x, {tone} Hz: {top:?}"
            );
            // At 1x and 2x the band holds the resonance. At 8x the impulses stand far above the
            // noise away from it too, and the kurtosis is largest where each impulse is shorter
            // than its ringing: in the resonance's skirt (3200-4800 Hz, K = 17.3) or, with the
            // tone away, in 0-2133 Hz (K = 28.0), which holds each impulse's own low-frequency
            // content (its area, 3 · 8 · ω0 / (a² + ω0²)); the ringing itself reaches at most
            // K = a T − 2 = 600 / 37 − 2 = 14.2. Still the impulses, whose rate the envelope shows.
            if gain < 8.0 {
                assert!(
                    r.band[0] <= 3000.0 && 3000.0 <= r.band[1],
                    "{gain}x, {tone} Hz: {:?}",
                    r.band
                );
            }
        }
    }
}

#[test]
fn an_auto_band_s_envelope_peaks_lie_below_the_band_s_width() {
    // The envelope of a band of width W (plus its transition) holds nothing above W: a peak
    // there (20.5 kHz, 1e-16, before) is round-off.
    for tone in [1000.0, 5000.0] {
        let r = auto(&record(1.0, tone, 5)).report;
        let width = r.band[1] - r.band[0] + r.taper_hz;
        assert!(!r.peaks.is_empty());
        for p in &r.peaks {
            assert!(p.hz <= width, "{p:?} above the band {:?}", r.band);
        }
    }
}

#[test]
fn a_steady_tone_in_noise_has_no_impulsive_band_and_auto_says_so() {
    // Gaussian noise and a tone: nothing is impulsive. No band's kurtosis exceeds
    // AUTO_SIGNIFICANCE = 10 standard errors (2/√M, M the band's bins) of Gaussian noise's 0 (a
    // band holding the tone has −1 < K < 0), also the bands beside the tone (before: 950-1000 Hz
    // had 7.9, 40 standard errors); and `--auto` says that no band was found.
    for tone in [500.0, 1000.0, 5000.0] {
        let x = record(0.0, tone, 9);
        let k = kurtogram(&x, FS, None).unwrap();
        for level in &k.levels {
            let se = 2.0 / (level.samples as f64).sqrt();
            for (i, v) in level.kurtosis.iter().enumerate() {
                assert!(
                    *v < AUTO_SIGNIFICANCE * se,
                    "tone {tone} Hz: level {:.3} band {i} ({:.0} Hz wide): K = {v}",
                    level.level,
                    level.band_width_hz
                );
            }
        }
        let r = auto(&x).report;
        let warning = r.band_warning.expect("a warning");
        assert!(warning.starts_with("no impulsive band"), "{warning}");
    }
}

#[test]
fn bands_that_hold_only_round_off_have_no_kurtosis() {
    // Lines below 4 kHz and nothing else (a noise-free simulation's record): the bands above
    // 6.4 kHz hold only the end tapers' leakage of the lines and round-off, 3.5e-9 of the
    // record's RMS, and have kurtosis 0 rather than that of the leakage (before: up to 9748).
    let x: Vec<f64> = (0..N)
        .map(|j| {
            let t = j as f64 / FS;
            (1..=20)
                .map(|h| (TAU * 187.3 * h as f64 * t + 0.3 * h as f64).sin() / h as f64)
                .sum::<f64>()
                * (1.0 + 0.5 * (TAU * 3.1 * t).sin())
        })
        .collect();
    let k = kurtogram(&x, FS, Some(4)).unwrap();
    let mut floored = 0;
    for (row, level) in k.levels.iter().enumerate() {
        for i in 0..level.bands {
            let b = k.band(row, i).unwrap();
            if b.low_hz >= 6400.0 {
                assert_eq!(b.kurtosis, 0.0, "{b:?}");
                floored += 1;
            }
        }
    }
    assert!(floored >= 10, "{floored}");
    // The bands that hold the lines are judged (a modulated comb: K far from 0).
    assert!(k.levels[7].kurtosis[0] != 0.0, "{:?}", k.levels[7]);
}
