//! Condition indicators with the drive's lines (what `hdvib indicators` prints): the statistics of
//! [`crate::signal::indicators`] and the sideband ratio of every carrier of a [`FeatureSet`].

use serde::{Deserialize, Serialize};

use super::{
    match_peaks, match_with_evidence, matching_tolerance, spectrum_of, AnalysisError, Match,
};
use crate::features::{Family, FeatureSet};
use crate::signal::{find_peaks, indicators, required_samples, Indicators, PeakOptions, Window};

/// How strong the sidebands of one carrier line are against it, measured on a spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SidebandRatio {
    /// The carrier's family (`C0`, `C-`, `C+`, or any family whose lines have sidebands).
    pub family: Family,
    /// The carrier's order.
    pub n: u32,
    /// The carrier's nominal frequency, Hz.
    pub carrier_hz: f64,
    /// The carrier's measured (refined peak) amplitude, in the signal's unit.
    pub carrier_amplitude: f64,
    /// How many of its listed sidebands (`k ≠ 0`) were found as peaks.
    pub sidebands_found: usize,
    /// Sum of the found sidebands' amplitudes over the carrier's amplitude,
    /// `Σ_{k≠0} A_k / A_0` (the "sideband energy ratio" of gear monitoring, in amplitudes).
    pub amplitude_ratio: f64,
    /// Sum of the found sidebands' energies over the carrier's, `Σ_{k≠0} A_k² / A_0²`.
    pub energy_ratio: f64,
}

/// The sideband ratio of every carrier of `features` that `matched` holds (the output of
/// [`match_peaks`] against `features`). A carrier is a line with `k = 0` whose family and order
/// also list lines with `k ≠ 0` (its sidebands `carrier + k |f|`); one without a matched peak is
/// left out. Each peak counts once, for the line the matching names (of coinciding lines the one
/// of smallest `|k|`), so a carrier is never counted as another's sideband, and a sideband
/// without a peak counts 0. Sorted by carrier frequency.
pub fn sideband_ratios(matched: &[Match], features: &FeatureSet) -> Vec<SidebandRatio> {
    let mut carriers: Vec<(Family, u32, f64)> = Vec::new();
    for l in features.lines.iter().filter(|l| l.k != 0) {
        if let Some(carrier) = features.find(l.family, l.n, 0) {
            if !carriers.iter().any(|c| c.0 == l.family && c.1 == l.n) {
                carriers.push((l.family, l.n, carrier.hz));
            }
        }
    }
    let mut ratios: Vec<SidebandRatio> = carriers
        .into_iter()
        .filter_map(|(family, n, carrier_hz)| {
            let carrier = matched
                .iter()
                .find(|m| m.family == family && m.n == n && m.k == 0)?;
            let sidebands: Vec<f64> = matched
                .iter()
                .filter(|m| m.family == family && m.n == n && m.k != 0)
                .map(|m| m.amplitude)
                .collect();
            let a0 = carrier.amplitude;
            Some(SidebandRatio {
                family,
                n,
                carrier_hz,
                carrier_amplitude: a0,
                sidebands_found: sidebands.len(),
                amplitude_ratio: sidebands.iter().fold(0.0, |s, a| s + a) / a0,
                energy_ratio: sidebands.iter().fold(0.0, |s, a| s + a * a) / (a0 * a0),
            })
        })
        .collect();
    ratios.sort_by(|a, b| a.carrier_hz.total_cmp(&b.carrier_hz));
    ratios
}

/// The result of `hdvib indicators --json`: the [`Indicators`] (keys `rms`, `peak`,
/// `crest_factor`, `kurtosis`, `skewness`, ...) and the sideband ratios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndicatorReport {
    /// The statistics of the record.
    #[serde(flatten)]
    pub indicators: Indicators,
    /// The sideband ratio of each detected carrier (empty without feature lines).
    pub sideband_ratios: Vec<SidebandRatio>,
    /// Matching tolerance of the sideband ratios, Hz (`None` without feature lines).
    pub tolerance_hz: Option<f64>,
    /// The unit of `rms`, `peak`, `mean` and the amplitudes, where the caller knows it.
    pub amplitude_unit: Option<String>,
    /// Why some carriers may have no ratio: a record too short to resolve the sidebands, with
    /// the length it needs (absent when it resolves them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unresolved: Option<String>,
}

/// The indicators of the record `x` and, given its sample rate and `features`, the sideband
/// ratios of the carriers measured on its amplitude spectrum (`window`, mean removed, default
/// peaks; matched within `tolerance_hz`, default two bins).
///
/// Peaks are matched as tests of their frequency uncertainty ([`match_with_evidence`]) unless
/// `tolerance_hz` is given; a record too short to resolve the sidebands is analysed at the
/// resolution it has (carriers merged with their sidebands have no ratio) and says so in
/// [`IndicatorReport::unresolved`].
///
/// Errors: [`AnalysisError::Signal`] for a bad record or sample rate (a constant record included);
/// [`AnalysisError::Option`] for a tolerance that is not a positive number of Hz.
pub fn condition_indicators(
    x: &[f64],
    lines: Option<(f64, &FeatureSet)>,
    window: Window,
    tolerance_hz: Option<f64>,
) -> Result<IndicatorReport, AnalysisError> {
    let stats = indicators(x)?;
    let mut unresolved = None;
    let (sideband_ratios, tolerance_hz) = match lines {
        None => (Vec::new(), None),
        Some((sample_rate, features)) => {
            let s = spectrum_of(x, sample_rate, window, None)?;
            let tolerance = matching_tolerance(tolerance_hz, &s)?;
            let peaks = find_peaks(&s, &PeakOptions::default());
            let matched = match tolerance_hz {
                Some(_) => match_peaks(&peaks, features, tolerance).0,
                // Each peak as a test; a carrier whose sidebands the record cannot resolve
                // is a cluster, and has no ratio.
                None => match_with_evidence(&peaks, &s, features, 0.0).matched,
            };
            let full = required_samples(window, sample_rate, features.output_hz)?;
            if x.len() < full {
                unresolved = Some(format!(
                    "record of {} s cannot resolve the sidebands {} Hz apart (it needs {} s): \
                     carriers merged with them are clusters and have no ratio",
                    crate::error::brief(x.len() as f64 / sample_rate),
                    crate::error::brief(features.output_hz),
                    crate::error::brief(full as f64 / sample_rate),
                ));
            }
            (sideband_ratios(&matched, features), Some(tolerance))
        }
    };
    Ok(IndicatorReport {
        indicators: stats,
        sideband_ratios,
        tolerance_hz,
        amplitude_unit: None,
        unresolved,
    })
}
