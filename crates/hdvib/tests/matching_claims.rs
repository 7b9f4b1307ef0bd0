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
