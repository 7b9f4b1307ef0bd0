//! The envelope, the analytic signal (against `scipy.signal.hilbert`, fixture from
//! `tests/fixtures/make_hilbert_fixture.py`), the kurtogram and the condition indicators, each
//! against what it must give by construction or by statistics.

mod common;

use std::f64::consts::{SQRT_2, TAU};

use common::{fixture, floats, Lcg};
use hdvib::analysis::{
    analyze_envelope, condition_indicators, envelope_features, AnalysisError, EnvelopeBand,
    EnvelopeOptions,
};
use hdvib::features::{feature_lines, Family, FeatureOptions};
use hdvib::kinematics::{FixedPart, Kinematics};
use hdvib::signal::{
    analytic_signal, band_envelope, envelope_spectrum, find_peaks, indicators, kurtogram, BandPass,
    PeakOptions, SignalError, Window,
};

/// `(1 + m cos 2π fm t) cos(2π fc t + 0.3)`: neither frequency on a bin of the record.
fn am(fs: f64, n: usize, fc: f64, fm: f64, m: f64) -> Vec<f64> {
    (0..n)
        .map(|j| {
            let t = j as f64 / fs;
            (1.0 + m * (TAU * fm * t).cos()) * (TAU * fc * t + 0.3).cos()
        })
        .collect()
}

#[test]
fn the_envelope_of_an_am_tone_is_its_modulation() {
    let (fs, n, fc, fm, m) = (10_000.0, 20_000, 1234.56, 37.3, 0.4);
    let x = am(fs, n, fc, fm, m);
    let band = BandPass::new(1000.0, 1500.0);
    let envelope = band_envelope(&x, fs, &band).unwrap();
    // Interior samples: the record is not periodic, and the filter wraps its ends within a few
    // 1 / taper (20 ms) of each other; 10 % of the record (0.2 s) is left at each end.
    let mut worst = 0.0f64;
    for (j, e) in envelope.iter().enumerate().take(n - n / 10).skip(n / 10) {
        let expected = 1.0 + m * (TAU * fm * j as f64 / fs).cos();
        worst = worst.max((e - expected).abs());
    }
    eprintln!("AM envelope: largest error over the interior {worst:.2e}");
    assert!(worst < 1e-5, "envelope error {worst}");

    let s = envelope_spectrum(&x, fs, &band, Window::Hann).unwrap();
    let peaks = find_peaks(&s, &PeakOptions::default());
    let line = peaks
        .iter()
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .unwrap();
    eprintln!(
        "envelope spectrum: line at {} Hz (fm {fm}), amplitude {} (m {m})",
        line.frequency, line.amplitude
    );
    assert!((line.frequency - fm).abs() < 1e-3, "{line:?}");
    assert!((line.amplitude - m).abs() < 1e-6 * m, "{line:?}");
}

#[test]
fn the_analytic_signal_equals_scipy_hilbert() {
    let fixture = fixture("hilbert_scipy.json");
    let mut worst = 0.0f64;
    for case in fixture["cases"].as_array().unwrap() {
        let x = floats(&case["signal"]);
        let expected = case["analytic"].as_array().unwrap();
        let z = analytic_signal(&x).unwrap();
        assert_eq!(z.len(), expected.len());
        for (v, e) in z.iter().zip(expected) {
            let e = floats(e);
            worst = worst.max((v.re - e[0]).abs().max((v.im - e[1]).abs()));
        }
    }
    eprintln!("analytic signal vs scipy: largest difference {worst:.2e}");
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn indicators_of_noise_and_a_sine() {
    let n = 200_000;
    let mut rng = Lcg(20261220);
    let noise: Vec<f64> = (0..n).map(|_| 0.7 * rng.gaussian()).collect();
    let i = indicators(&noise).unwrap();
    let (k_se, s_se) = ((24.0 / n as f64).sqrt(), (6.0 / n as f64).sqrt());
    eprintln!(
        "Gaussian noise of {n} samples: kurtosis {} ({:.2} standard errors from 3), skewness {} \
         ({:.2} standard errors), rms {}, crest factor {}",
        i.kurtosis,
        (i.kurtosis - 3.0) / k_se,
        i.skewness,
        i.skewness / s_se,
        i.rms,
        i.crest_factor
    );
    assert!((i.kurtosis - 3.0).abs() < 3.0 * k_se, "{i:?}");
    assert!(i.skewness.abs() < 3.0 * s_se, "{i:?}");
    // The RMS of the noise is its standard deviation, within its standard error σ / √(2N).
    assert!(
        (i.rms - 0.7).abs() < 3.0 * 0.7 / (2.0 * n as f64).sqrt(),
        "{i:?}"
    );

    // 2.5 cos over 40 whole periods, sampled at its crests: peak 2.5, RMS 2.5 / √2.
    let sine: Vec<f64> = (0..4000)
        .map(|j| 2.5 * (TAU * 40.0 * j as f64 / 4000.0).cos())
        .collect();
    let i = indicators(&sine).unwrap();
    assert!((i.rms - 2.5 / SQRT_2).abs() < 1e-12, "{i:?}");
    assert_eq!(i.peak, 2.5);
    assert!((i.crest_factor - SQRT_2).abs() < 1e-12, "{i:?}");
    assert!((i.kurtosis - 1.5).abs() < 1e-12, "{i:?}");
    assert!(i.skewness.abs() < 1e-12, "{i:?}");
}

/// Impulses every `period` samples exciting a resonance at `f_r` Hz (damping ratio 0.05, so
/// a time constant of 0.53 ms, peak 8), in
/// Gaussian noise of standard deviation `sigma`.
fn impulses_in_noise(fs: f64, n: usize, period: usize, f_r: f64, sigma: f64) -> Vec<f64> {
    let mut rng = Lcg(7);
    let zeta = 0.05;
    let decay = zeta * TAU * f_r;
    let ringing: Vec<f64> = (0..period)
        .map(|j| {
            let t = j as f64 / fs;
            8.0 * (-decay * t).exp() * (TAU * f_r * t).sin()
        })
        .collect();
    (0..n)
        .map(|j| ringing[j % period] + sigma * rng.gaussian())
        .collect()
}

#[test]
fn the_kurtogram_finds_the_band_of_the_impulses_and_white_noise_has_none() {
    let (fs, n, f_r) = (20_000.0, 1 << 16, 6_000.0);
    // 100 impulses per second in unit noise, under a 1500 Hz tone of amplitude 5 that holds most
    // of the power (and is not impulsive: its band's kurtosis is -1).
    let x: Vec<f64> = impulses_in_noise(fs, n, 200, f_r, 1.0)
        .iter()
        .enumerate()
        .map(|(j, v)| v + 5.0 * (TAU * 1500.0 * j as f64 / fs).sin())
        .collect();
    let k = kurtogram(&x, fs, None).unwrap();
    let b = k.best;
    eprintln!(
        "kurtogram: best band level {:.3} [{}, {}] Hz, kurtosis {:.2}",
        b.level, b.low_hz, b.high_hz, b.kurtosis
    );
    assert!(b.low_hz <= f_r && f_r <= b.high_hz, "{b:?}");
    assert_eq!(k.levels.len(), 18);
    let rows: Vec<usize> = k.levels.iter().map(|l| l.bands).collect();
    assert_eq!(&rows[..6], &[1, 2, 3, 4, 6, 8]);

    // The envelope in that band shows the repetition frequency, 100 Hz, as its strongest line.
    let a = analyze_envelope(
        &x,
        fs,
        &EnvelopeOptions::new(EnvelopeBand::Auto {
            max_level: None,
            max_hz: None,
        }),
        None,
    )
    .unwrap();
    assert_eq!(a.report.band, [b.low_hz, b.high_hz]);
    let top = a.report.peaks[0];
    eprintln!("envelope --auto: strongest line {} Hz", top.hz);
    assert!(
        (top.hz - 100.0).abs() < 2.0 * a.spectrum.frequency_step,
        "{top:?}"
    );
    assert_eq!(a.report.band_kurtosis, Some(b.kurtosis));

    // Below 4 kHz the impulses are out of reach: the band chosen there, and the kurtosis
    // reported, are the best of the bands below, not the kurtogram's overall best.
    let below = analyze_envelope(
        &x,
        fs,
        &EnvelopeOptions::new(EnvelopeBand::Auto {
            max_level: None,
            max_hz: Some(4000.0),
        }),
        None,
    )
    .unwrap();
    let chosen = k.best_below(4000.0).unwrap();
    assert!(
        chosen.high_hz <= 4000.0 && chosen.kurtosis < b.kurtosis / 2.0,
        "{chosen:?}"
    );
    assert_eq!(below.report.band, [chosen.low_hz, chosen.high_hz]);
    assert_eq!(below.report.band_kurtosis, Some(chosen.kurtosis));

    // White Gaussian noise: the bands of a row are independent estimates of 0, each with a
    // standard error of 2 / √M (M envelope samples; the bias is −2 / (M + 1)), so the row's mean
    // lies within 4 standard errors of 0 (over √bands); and no band comes near the impulses'.
    let mut rng = Lcg(11);
    let noise: Vec<f64> = (0..n).map(|_| rng.gaussian()).collect();
    let k = kurtogram(&noise, fs, None).unwrap();
    let mut worst = 0.0f64;
    for level in &k.levels {
        let se = 2.0 / (level.samples as f64).sqrt() / (level.bands as f64).sqrt();
        let mean = level.kurtosis.iter().sum::<f64>() / level.bands as f64;
        worst = worst.max(mean.abs() / se);
    }
    eprintln!(
        "white noise: largest |row mean| {worst:.2} standard errors; best band {:?}",
        k.best
    );
    assert!(worst < 4.0, "{worst}");
    assert!(k.best.kurtosis < b.kurtosis / 2.0, "{:?} vs {b:?}", k.best);
}

#[test]
fn envelope_peaks_are_matched_to_the_drive_and_sidebands_measured() {
    // A 10 kHz mesh-band carrier modulated at 2 fn and fc (flexspline fixed, 200/202, 3000 rpm).
    let k = Kinematics::new(200, 202, FixedPart::Flexspline, 50.0);
    // 10 s: the fc sidebands 5 bins from their carrier (twice what the Hann window resolves).
    let (fs, n) = (51_200.0, 51_200 * 10);
    let x: Vec<f64> = (0..n)
        .map(|j| {
            let t = j as f64 / fs;
            let a = 1.0 + 0.3 * (TAU * 100.0 * t).cos() + 0.1 * (TAU * k.output_hz * t).cos();
            a * (TAU * 10_000.0 * t).cos()
        })
        .collect();
    let features = envelope_features(&k, 10).unwrap();
    let a = analyze_envelope(
        &x,
        fs,
        &EnvelopeOptions::new(EnvelopeBand::Given {
            low_hz: 9_000.0,
            high_hz: 11_000.0,
        }),
        Some(&features),
    )
    .unwrap();
    let r = &a.report;
    assert_eq!(r.peaks[0].hz.round(), 100.0);
    assert!(
        (r.peaks[0].amplitude - 0.3).abs() < 1e-3,
        "{:?}",
        r.peaks[0]
    );
    let c0 = r
        .matched
        .iter()
        .find(|m| m.family == Family::CarrierInput && m.n == 2 && m.k == 0)
        .expect("2 fn matched");
    assert!((c0.measured_hz - 100.0).abs() < 1e-3, "{c0:?}");
    let fc = r
        .matched
        .iter()
        .find(|m| m.family == Family::OutputHarmonic && m.n == 1)
        .expect("fc matched");
    assert!((fc.amplitude - 0.1).abs() < 1e-3, "{fc:?}");
    let json = serde_json::to_value(r).unwrap();
    for key in ["band", "peaks", "matched"] {
        assert!(json.get(key).is_some(), "{key}");
    }
    assert_eq!(json["band"], serde_json::json!([9000.0, 11000.0]));
    assert!(json["peaks"][0]["hz"].is_number() && json["peaks"][0]["amplitude"].is_number());

    // The sideband ratios of a carrier 4 fn with sidebands ±fc of amplitudes 0.2 and 0.1.
    let y: Vec<f64> = (0..n)
        .map(|j| {
            let t = j as f64 / fs;
            (TAU * 200.0 * t).cos()
                + 0.2 * (TAU * (200.0 - k.output_hz) * t + 1.0).cos()
                + 0.1 * (TAU * (200.0 + k.output_hz) * t + 2.0).cos()
        })
        .collect();
    let lines = feature_lines(&k, FeatureOptions::default());
    let report = condition_indicators(&y, Some((fs, &lines)), Window::Hann, None).unwrap();
    let c = report
        .sideband_ratios
        .iter()
        .find(|r| r.family == Family::CarrierInput && r.n == 4)
        .expect("C0(4)");
    eprintln!("sideband ratio of C0(4): {c:?}");
    assert_eq!(c.sidebands_found, 2);
    assert!((c.amplitude_ratio - 0.3).abs() < 1e-3, "{c:?}");
    assert!((c.energy_ratio - 0.05).abs() < 1e-3, "{c:?}");
    let json = serde_json::to_value(&report).unwrap();
    for key in ["rms", "peak", "crest_factor", "kurtosis", "skewness"] {
        assert!(json[key].is_number(), "{key}");
    }
}

#[test]
fn bad_input_is_an_error_naming_the_value() {
    let x = am(1000.0, 1000, 200.0, 10.0, 0.5);
    let given = |low_hz, high_hz| {
        analyze_envelope(
            &x,
            1000.0,
            &EnvelopeOptions::new(EnvelopeBand::Given { low_hz, high_hz }),
            None,
        )
        .unwrap_err()
        .to_string()
    };
    assert_eq!(
        given(300.0, 200.0),
        "band [300, 200] Hz is not valid: it must satisfy 0 <= low < high <= 500 Hz (half the \
         sample rate)"
    );
    assert!(given(100.0, 600.0).starts_with("band [100, 600] Hz"));
    assert!(given(-1.0, 100.0).starts_with("band [-1, 100] Hz"));
    assert!(given(f64::NAN, 100.0).starts_with("band [NaN, 100] Hz"));
    let mut bad = x.clone();
    bad[17] = f64::INFINITY;
    assert_eq!(
        band_envelope(&bad, 1000.0, &BandPass::new(100.0, 300.0)),
        Err(SignalError::NonFinite {
            index: 17,
            value: f64::INFINITY
        })
    );
    assert_eq!(
        band_envelope(&[], 1000.0, &BandPass::new(100.0, 300.0)),
        Err(SignalError::Empty)
    );
    let e = analyze_envelope(
        &x,
        1000.0,
        &EnvelopeOptions {
            taper: 2.0,
            ..EnvelopeOptions::new(EnvelopeBand::Auto {
                max_level: None,
                max_hz: None,
            })
        },
        None,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            AnalysisError::Option {
                option: "taper",
                ..
            }
        ),
        "{e}"
    );
    assert!(matches!(
        kurtogram(&x, 1000.0, Some(9)),
        Err(SignalError::Parameter { name: "levels", .. })
    ));
    assert!(indicators(&[f64::NAN]).is_err());
}
