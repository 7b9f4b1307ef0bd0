//! The fit's forward model against the time integration: the steady state's lines of a
//! channel, read from a settled simulated record of whole response periods (where the Hann
//! window leaks nothing between the response's harmonics), agree with the harmonic balance's.

use hdvib::fit::forward::{period_lines, Observed};
use hdvib::fit::measure::RecordSpectrum;
use hdvib::parameters::Preset;
mod common;

use hdvib::Channel;

fn record(channel: &str, overrides: &[&str]) -> (Vec<f64>, hdvib::parameters::Config) {
    let mut sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    sets.push("simulation.periods=2".into());
    let c = hdvib::config::load(Preset::Exp1, None, &sets).unwrap();
    (common::simulate_channel(&c, channel).0, c)
}

/// Largest deviation of the record's lines from the model's, relative to the largest line,
/// over the harmonics of the response frequency up to `max_hz`.
fn worst_deviation(channel: &str, overrides: &[&str], max_hz: f64) -> (f64, usize) {
    let (x, config) = record(channel, overrides);
    let fs = config.simulation.sample_rate;
    let observed = Observed::of(&Channel::parse(channel).unwrap()).unwrap();
    let lines = period_lines(&config, observed, (2.5 * max_hz * 2.03) as usize, fs).unwrap();
    assert_eq!(x.len() as f64, (2.0 * lines.period * fs).round());
    let spectrum = RecordSpectrum::new(&x, fs).unwrap();
    let top = (max_hz * lines.period) as usize;
    let largest = lines.amplitude[1..=top].iter().cloned().fold(0.0, f64::max);
    // The DTFT at a harmonic is the FFT's bin there (spot checks: it costs a pass per line).
    for j in [2, 200, 201, top] {
        let at = spectrum.amplitude_at(j as f64 / lines.period);
        assert!((at - spectrum.spectrum.amplitude[2 * j]).abs() <= 1e-9 * largest);
    }
    let mut worst: f64 = 0.0;
    let mut strong = 0;
    for j in 1..=top {
        let model = lines.amplitude[j];
        if model > 1e-3 * largest {
            strong += 1;
        }
        // Two periods: harmonic j is bin 2j of the record's Hann spectrum, where
        // RecordSpectrum::amplitude_at reads the same value.
        let measured = spectrum.spectrum.amplitude[2 * j];
        worst = worst.max((measured - model).abs() / largest);
    }
    (worst, strong)
}

#[test]
fn the_sensor_s_lines_are_the_harmonic_balance_s_through_the_sampled_chain() {
    // The housing chain (sampled housing mode, anti-alias filter) without noise and with an
    // ideal ADC: a 24-bit one of the default full scale quantizes lines of ~40 counts, whose
    // periodic error falls on the lines themselves (2e-4 of the largest without noise to dither
    // it).
    let (worst, strong) = worst_deviation(
        "sensor.acc",
        &["sensor.noise_density=0.0", "sensor.adc_bits=0"],
        2000.0,
    );
    assert!(strong >= 20, "{strong} lines above 1e-3 of the largest");
    assert!(
        worst < 1e-6,
        "worst deviation {worst:e} of the largest line"
    );
}

#[test]
fn a_translation_s_lines_are_the_harmonic_balance_s() {
    let (worst, strong) = worst_deviation("yf.acc", &[], 2000.0);
    assert!(strong >= 20, "{strong} lines above 1e-3 of the largest");
    assert!(
        worst < 1e-6,
        "worst deviation {worst:e} of the largest line"
    );
}
