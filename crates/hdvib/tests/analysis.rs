//! Analysis of a simulated exp1 record against the feature frequencies (issue 4's acceptance
//! case): the carriers C0, C−, C+ at n = 4, 8, 10 are found, nothing at the meshing frequency.

use hdvib::analysis::{energy_share, estimate_input_hz, match_peaks};
use hdvib::features::{feature_lines, Family, FeatureOptions};
use hdvib::signal::{amplitude_spectrum, find_peaks, Detrend, PeakOptions, Window};
use hdvib::Preset;

mod common;

#[test]
fn simulated_exp1_shows_the_carriers_and_no_mesh_line() {
    let c = Preset::Exp1.config();
    // The default 10 periods (20.2 s): fc sidebands are 10 bins apart, so each line is a peak.
    let (x, fs, _) = common::simulate_channel(&c, "yf.acc");
    let x = &x[..];
    // A synchronous record: every line sits on a bin, so no window is needed.
    let s = amplitude_spectrum(x, fs, Window::Rectangular, Detrend::Mean).unwrap();
    let peaks = find_peaks(&s, &PeakOptions::default());
    let features = feature_lines(&c.kinematics(), FeatureOptions::default());
    let tolerance = 2.0 * s.frequency_step;
    let (matched, _unmatched) = match_peaks(&peaks, &features, tolerance);
    for n in [4, 8, 10] {
        for family in [
            Family::CarrierInput,
            Family::CarrierMinus,
            Family::CarrierPlus,
        ] {
            let m = matched
                .iter()
                .find(|m| m.family == family && m.n == n && m.k == 0);
            let m = m.unwrap_or_else(|| panic!("{} n = {n} not found", family.name()));
            assert!((m.measured_hz - m.predicted_hz).abs() < 1e-6, "{m:?}");
        }
    }
    let mesh = features.mesh_hz;
    assert!(
        peaks
            .iter()
            .all(|p| (p.frequency - mesh).abs() > 0.01 * mesh),
        "a peak near the meshing frequency"
    );
    assert!(
        !matched.iter().any(|m| m.family == Family::OddOrder),
        "odd orders of fn in a centrosymmetric drive"
    );
    let e = energy_share(&s, &features, tolerance);
    assert!(e.carriers > 0.9, "{e:?}");
    assert!(e.mesh_band < 1e-12 && e.odd_orders < 1e-12, "{e:?}");
    // The speed, estimated from the spectrum alone, is the simulated one.
    eprintln!(
        "{} peaks, {} matched; energy {e:?}",
        peaks.len(),
        matched.len()
    );
    for m in matched
        .iter()
        .filter(|m| m.k == 0 && [4, 8, 10].contains(&m.n))
    {
        eprintln!(
            "{:>4} n={:<2} predicted {:>10.4} measured {:>10.4} amplitude {:.4e}",
            m.family.name(),
            m.n,
            m.predicted_hz,
            m.measured_hz,
            m.amplitude
        );
    }
    let est = estimate_input_hz(&s, &peaks, 101.0, true, (48.0, 52.0), 10).unwrap();
    assert!((est - 50.0).abs() < 1e-4, "estimated fn {est}");
}

#[test]
fn at_full_resolution_merged_carrier_peaks_are_clusters_not_unmatched() {
    // Two periods (4.04 s, Hann): the record resolves fc by the Rayleigh criterion, but lines
    // 0.495 Hz apart are only 2 bins apart, closer than the peak finder keeps apart (1.5
    // main-lobe half-widths). C−(2) at 99.505 Hz and C0(2) at 100 Hz merge into one peak between
    // them, 0.05 Hz from C−(2): more than its frequency tolerance, so it was left unmatched, the
    // record's strongest drive line. It is their cluster; every strong peak below 320 Hz is a
    // match or a cluster.
    use hdvib::analysis::{analyze, AnalyzeOptions, Speed};
    let mut c = Preset::Exp1.config();
    c.simulation.periods = 2;
    let (x, fs, _) = common::simulate_channel(&c, "yf.acc");
    let a = analyze(&x, fs, &AnalyzeOptions::new((200, 202), Speed::Rpm(3000.0))).unwrap();
    let report = &a.report;
    let strongest = report
        .matched
        .iter()
        .map(|m| m.amplitude)
        .chain(report.clusters.iter().map(|c| c.amplitude))
        .chain(report.unmatched.iter().map(|u| u.amplitude))
        .fold(0.0, f64::max);
    let strong_unmatched: Vec<_> = report
        .unmatched
        .iter()
        .filter(|u| u.hz < 320.0 && u.amplitude > 0.1 * strongest)
        .collect();
    assert!(strong_unmatched.is_empty(), "{strong_unmatched:?}");
    let merged = report
        .clusters
        .iter()
        .find(|c| (c.measured_hz - 99.75).abs() < 0.25)
        .unwrap_or_else(|| panic!("no cluster at 100 Hz: {:?}", report.clusters));
    let has = |family: Family, hz: f64| {
        merged
            .members
            .iter()
            .any(|m| m.family == family && (m.hz - hz).abs() < 1e-6)
    };
    assert!(
        has(Family::CarrierMinus, 99.5049504950495) && has(Family::CarrierInput, 100.0),
        "{merged:?}"
    );
}
