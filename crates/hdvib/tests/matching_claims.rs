//! A match is a claim that can fail (issue 28 §2, docs/model.md §9.16), and a short record is
//! analysed at the resolution it has (§1): white noise matches nothing; the user's record
//! (50/100/200 Hz lines, noise, a 3 kHz ringing repeated at 37 Hz) has its three lines matched
//! and no harmonic of 37 Hz named a drive line; a 2 s copy of it is analysed, not refused.

use std::f64::consts::TAU;

use hdvib::analysis::{analyze, AnalysisError, AnalyzeOptions, Speed};
use hdvib::features::Family;

mod common;
use common::Lcg;

const FS: f64 = 51200.0;

/// The user's record of `seconds` s at 51.2 kHz: 1.0, 0.5, 0.2 at 50, 100, 200 Hz, white
/// Gaussian noise of 0.05, and a 3 kHz ringing (0.5, decaying in 2 ms) starting every 1/37 s.
fn user_record(seconds: f64, seed: u64) -> Vec<f64> {
    let mut rng = Lcg(seed);
    let n = (seconds * FS).round() as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / FS;
            let tau = t % (1.0 / 37.0);
            (TAU * 50.0 * t).sin()
                + 0.5 * (TAU * 100.0 * t + 0.3).sin()
                + 0.2 * (TAU * 200.0 * t + 1.0).sin()
                + 0.05 * rng.gaussian()
                + 0.5 * (-tau / 0.002).exp() * (TAU * 3000.0 * tau).sin()
        })
        .collect()
}

fn options() -> AnalyzeOptions {
    AnalyzeOptions::new((200, 202), Speed::Rpm(3000.0))
}

/// Whether `hz` is a harmonic of 37 Hz within 0.05 Hz.
fn comb_harmonic(hz: f64) -> bool {
    (hz - 37.0 * (hz / 37.0).round()).abs() < 0.05
}

#[test]
fn white_noise_matches_nothing() {
    for seed in 1..=20u64 {
        let mut rng = Lcg(seed);
        let x: Vec<f64> = (0..5 * 51200).map(|_| rng.gaussian()).collect();
        let a = analyze(&x, FS, &options()).unwrap();
        assert!(
            a.report.matched.is_empty() && a.report.clusters.is_empty(),
            "seed {seed}: {:?} {:?}",
            a.report.matched,
            a.report.clusters
        );
    }
}

#[test]
fn the_37_hz_comb_is_not_named_a_drive_line() {
    let x = user_record(5.0, 7);
    for orders in [None, Some(128)] {
        let a = analyze(
            &x,
            FS,
            &AnalyzeOptions {
                orders,
                ..options()
            },
        )
        .unwrap();
        let r = &a.report;
        for (hz, family, n) in [
            (50.0, Family::OddOrder, 1),
            (100.0, Family::CarrierInput, 2),
            (200.0, Family::CarrierInput, 4),
        ] {
            let m = r
                .matched
                .iter()
                .find(|m| (m.predicted_hz - hz).abs() < 1e-9)
                .unwrap_or_else(|| panic!("{hz} Hz not matched: {:?}", r.matched));
            assert!(m.family == family && m.n == n && m.k == 0, "{m:?}");
            let e = m.evidence.unwrap();
            assert!(e.error_sigmas.abs() <= 4.0, "{m:?}");
        }
        for m in &r.matched {
            if comb_harmonic(m.measured_hz) {
                // Only where a drive line is itself a 37 Hz harmonic (37·fn = 1850 Hz, ...),
                // and then the report says so.
                let multiple = m.predicted_hz / 50.0;
                assert!(
                    m.k == 0 && (multiple / 37.0 - (multiple / 37.0).round()).abs() < 1e-9,
                    "orders {orders:?}: a 37 Hz harmonic named {m:?}"
                );
                assert!(
                    r.coincidences
                        .iter()
                        .any(|c| (c.hz - m.measured_hz).abs() < 1e-9),
                    "orders {orders:?}: the coincidence of {m:?} not said: {:?}",
                    r.coincidences
                );
            }
        }
        assert!(r.clusters.is_empty(), "{:?}", r.clusters);
        eprintln!(
            "orders {orders:?}: {} matched, {} rejected, {} coincidences",
            r.matched.len(),
            r.rejected.len(),
            r.coincidences.len()
        );
    }
}

#[test]
fn a_short_record_is_analysed_with_its_clusters() {
    // 2 s resolves 1 Hz (Hann): the fc = 0.495 Hz sidebands merge, the orders of fn do not.
    let x = user_record(2.0, 3);
    let a = analyze(&x, FS, &options()).unwrap();
    let r = &a.report;
    let res = r.resolution.unwrap();
    assert_eq!(res.resolution_hz, 1.0);
    assert!((res.full_resolution_s - 4.04).abs() < 1e-9, "{res:?}");
    assert!(
        r.warnings.iter().any(|w| w.contains("4.04 s")),
        "{:?}",
        r.warnings
    );
    // 100 Hz: C0 2 with the sidebands of C0, C− and C+ of order 2 within 0.5 Hz, one cluster
    // whose amplitude is the peak's (the line's 0.5 here, there being nothing else).
    let c = r
        .clusters
        .iter()
        .find(|c| (c.measured_hz - 100.0).abs() < 0.01)
        .unwrap_or_else(|| panic!("no cluster at 100 Hz: {:?}", r.clusters));
    assert!(c.members.len() >= 2, "{c:?}");
    assert!(c
        .members
        .iter()
        .any(|l| l.family == Family::CarrierInput && l.n == 2 && l.k == 0));
    assert!(
        c.members.iter().all(|l| (l.hz - 100.0).abs() <= 0.6),
        "{c:?}"
    );
    assert!((c.amplitude - 0.5).abs() < 0.01, "{c:?}");
    // 50 Hz is an odd order with no line within 0.5 Hz: matched as itself.
    assert!(r
        .matched
        .iter()
        .any(|m| m.family == Family::OddOrder && m.n == 1));
    // No 37 Hz harmonic named a cluster of drive lines (703 Hz fell on C0 14 k5..6).
    assert!(
        !r.clusters.iter().any(|c| comb_harmonic(c.measured_hz)),
        "{:?}",
        r.clusters
    );
    // No single line's name on a peak that holds several.
    for m in &r.matched {
        assert!(
            !r.clusters
                .iter()
                .any(|c| (c.measured_hz - m.measured_hz).abs() < 1e-9),
            "{m:?}"
        );
    }
}

#[test]
fn a_record_that_resolves_nothing_is_refused_with_what_would() {
    // 20 ms resolves 100 Hz: not even fn = 50 Hz.
    let x = user_record(0.02, 3);
    let e = analyze(&x, FS, &options()).unwrap_err();
    assert!(matches!(e, AnalysisError::Unresolvable { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("at least 0.04 s resolves the orders of fn, 4.04 s every line"),
        "{text}"
    );
}

#[test]
fn the_old_fixed_tolerance_named_the_comb() {
    // What the issue saw (two bins, every order to the highest peak): comb harmonics named as
    // drive lines. The same record under the default test names none (above).
    let x = user_record(5.0, 7);
    let a = analyze(
        &x,
        FS,
        &AnalyzeOptions {
            orders: Some(128),
            tolerance_hz: Some(2.0 * FS / x.len() as f64),
            ..options()
        },
    )
    .unwrap();
    let named = a
        .report
        .matched
        .iter()
        .filter(|m| comb_harmonic(m.measured_hz) && m.k != 0)
        .count();
    eprintln!(
        "two bins: {} matched, {named} of them 37 Hz harmonics named as sidebands",
        a.report.matched.len()
    );
    assert!(named >= 10, "{named}");
}

#[test]
fn the_envelope_does_not_name_the_comb_either() {
    use hdvib::analysis::{analyze_envelope, envelope_features, EnvelopeBand, EnvelopeOptions};
    use hdvib::kinematics::{FixedPart, Kinematics};
    let x = user_record(5.0, 7);
    let k = Kinematics::new(200, 202, FixedPart::Flexspline, 50.0);
    let features = envelope_features(&k, 10).unwrap();
    let band = EnvelopeBand::Given {
        low_hz: 2000.0,
        high_hz: 4000.0,
    };
    let run = |tolerance_hz| {
        analyze_envelope(
            &x,
            FS,
            &EnvelopeOptions {
                tolerance_hz,
                ..EnvelopeOptions::new(band)
            },
            Some(&features),
        )
        .unwrap()
        .report
    };
    let r = run(None);
    // The envelope's lines are the 37 Hz comb: the strongest peak is 37 Hz.
    assert!((r.peaks[0].hz - 37.0).abs() < 0.01, "{:?}", r.peaks[0]);
    for m in &r.matched {
        assert!(
            !comb_harmonic(m.measured_hz),
            "a 37 Hz harmonic named {m:?}"
        );
    }
    // Two bins named some (`C+ 6 -1` for 8 x 37 Hz).
    let old = run(Some(2.0 / 5.0));
    let named = old
        .matched
        .iter()
        .filter(|m| comb_harmonic(m.measured_hz))
        .count();
    eprintln!(
        "envelope: {} matched by the test, {} by two bins ({named} comb harmonics)",
        r.matched.len(),
        old.matched.len()
    );
    assert!(named >= 1, "{:?}", old.matched);
}

#[test]
fn indicators_on_a_short_record_say_what_they_cannot_resolve() {
    use hdvib::analysis::condition_indicators;
    use hdvib::features::{feature_lines, FeatureOptions};
    use hdvib::kinematics::{FixedPart, Kinematics};
    use hdvib::signal::Window;
    let x = user_record(2.0, 3);
    let k = Kinematics::new(200, 202, FixedPart::Flexspline, 50.0);
    let features = feature_lines(&k, FeatureOptions::default());
    // Refused before: "cannot resolve lines 0.495 Hz apart: it must be at least ... 4.04 s".
    let r = condition_indicators(&x, Some((FS, &features)), Window::Hann, None).unwrap();
    let note = r.unresolved.expect("a note");
    assert!(note.contains("4.04 s"), "{note}");
    assert!(r.indicators.rms > 0.0);
}

#[test]
fn a_peak_of_two_unresolved_lines_is_flagged_one_line_is_not() {
    use hdvib::signal::Window;
    use hdvib::signal::{
        amplitude_spectrum, find_peaks, wider_than_one_line, Detrend, PeakOptions,
    };
    // The README's one-period case: 99.505 Hz (2.63e-4) and 100 Hz (2.24e-4) on 2.02 s read as
    // one peak near 99.7 Hz.
    let fs = 5120.0;
    let n = (2.02 * fs) as usize;
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            2.63e-4 * (TAU * 99.505 * t).sin() + 2.24e-4 * (TAU * 100.0 * t + 0.4).cos()
        })
        .collect();
    let s = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
    let peaks = find_peaks(&s, &PeakOptions::default());
    let p = peaks
        .iter()
        .find(|p| (p.frequency - 99.75).abs() < 0.5)
        .expect("one peak");
    let w = hdvib::signal::peak_width_bins(&s, p);
    assert!(wider_than_one_line(&s, p), "{p:?} width {w:?}");
    // Single lines anywhere between bins, every window: not flagged.
    for window in Window::ALL {
        for offset in [0.0, 0.2, 0.37, 0.5] {
            let f = 100.0 * fs / 8192.0 + offset * fs / 8192.0;
            let x: Vec<f64> = (0..8192)
                .map(|i| (TAU * f * i as f64 / fs + offset).sin())
                .collect();
            let s = amplitude_spectrum(&x, fs, window, Detrend::Mean).unwrap();
            for p in find_peaks(&s, &PeakOptions::default()) {
                let w = hdvib::signal::peak_width_bins(&s, &p).unwrap();
                let one = hdvib::signal::line_width_bins(&s, &p).unwrap();
                eprintln!("{window} {offset}: width {w:.3} of {one:.3}");
                assert!(!wider_than_one_line(&s, &p), "{window} {offset}: {p:?}");
            }
        }
    }
}

#[test]
fn an_estimated_speed_without_a_nominal_one_works_on_the_record_and_says_the_ambiguity() {
    // Refused before ("it must be at least ... 8.07 s": the search settled on fn = 25 Hz, whose
    // fc needs 8.07 s). Now analysed at 2 s; 25 Hz and 50 Hz explain 50, 100 and 200 Hz alike.
    let x = user_record(2.0, 3);
    let a = analyze(
        &x,
        FS,
        &AnalyzeOptions::new((200, 202), Speed::Estimate { near_rpm: None }),
    )
    .unwrap();
    let r = &a.report;
    assert!(r.speed_estimated);
    assert!(
        r.warnings.iter().any(|w| w.contains("ambiguous")),
        "fn {}: {:?}",
        r.input_hz,
        r.warnings
    );
    // With the nominal speed: 50 Hz, no ambiguity.
    let a = analyze(
        &x,
        FS,
        &AnalyzeOptions::new(
            (200, 202),
            Speed::Estimate {
                near_rpm: Some(3000.0),
            },
        ),
    )
    .unwrap();
    assert!(
        (a.report.input_hz - 50.0).abs() < 0.01,
        "{}",
        a.report.input_hz
    );
    assert!(!a.report.warnings.iter().any(|w| w.contains("ambiguous")));
}
