//! Envelope analysis against a drive's feature lines (what `hdvib envelope` prints): the Hilbert
//! envelope of a band (given, or the kurtogram's), the peaks of its spectrum and their match to
//! any [`FeatureSet`].

use serde::{Deserialize, Serialize};

use super::{
    match_peaks, match_with_evidence, matching_tolerance, AnalysisError, Cluster, Match, Unmatched,
    DEFAULT_SIDEBANDS,
};
use crate::features::{feature_lines, FeatureOptions, FeatureSet};
use crate::kinematics::Kinematics;
use crate::signal::{
    envelope_spectrum, find_peaks, kurtogram, BandPass, Kurtogram, KurtogramBand, Peak,
    PeakOptions, Spectrum, Window, DEFAULT_TAPER,
};

/// Which band is demodulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EnvelopeBand {
    /// The band `[low_hz, high_hz]` Hz, `0 <= low_hz < high_hz <= sample_rate / 2`.
    Given {
        /// Lower edge, Hz.
        low_hz: f64,
        /// Upper edge, Hz.
        high_hz: f64,
    },
    /// The band of largest spectral kurtosis of the fast kurtogram
    /// ([`crate::signal::kurtogram`]) up to `max_level` (default from the record length), among
    /// the bands that end at or below `max_hz` (default: all).
    Auto {
        /// Highest level of the kurtogram (`None`: [`crate::signal::default_kurtogram_level`]).
        max_level: Option<u32>,
        /// Highest frequency a chosen band may reach, Hz (`None`: the Nyquist frequency).
        max_hz: Option<f64>,
    },
}

/// The options of [`analyze_envelope`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvelopeOptions {
    /// The band.
    pub band: EnvelopeBand,
    /// Width of each raised-cosine edge of the band-pass, as a fraction of the band (default
    /// [`DEFAULT_TAPER`], 0.1; see [`BandPass`]).
    pub taper: f64,
    /// Window of the envelope spectrum (default Hann).
    pub window: Window,
    /// Peak detection in the envelope spectrum (default [`PeakOptions::default`]).
    pub peaks: PeakOptions,
    /// Matching tolerance, Hz (default `None`: each peak's own, from its frequency uncertainty,
    /// [`match_with_evidence`]; a number matches within it, [`match_peaks`]).
    pub tolerance_hz: Option<f64>,
}

impl EnvelopeOptions {
    /// The defaults for `band`.
    pub fn new(band: EnvelopeBand) -> Self {
        EnvelopeOptions {
            band,
            taper: DEFAULT_TAPER,
            window: Window::Hann,
            peaks: PeakOptions::default(),
            tolerance_hz: None,
        }
    }
}

/// A peak of an envelope spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvelopePeak {
    /// Refined frequency, Hz.
    pub hz: f64,
    /// Refined amplitude of the envelope's line, in the signal's unit.
    pub amplitude: f64,
}

/// The result of an envelope analysis, as `hdvib envelope --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvelopeReport {
    /// The demodulated band `[low, high]`, Hz (its −6 dB edges).
    pub band: [f64; 2],
    /// Width of each raised-cosine edge of the band-pass, Hz.
    pub taper_hz: f64,
    /// Whether the band was chosen by the kurtogram.
    pub auto: bool,
    /// The spectral kurtosis of the band, when the kurtogram chose it (that of the band chosen,
    /// below `max_hz` if given, which may be less than the kurtogram's overall best).
    pub band_kurtosis: Option<f64>,
    /// With the band chosen by the kurtogram: why no band was found that the envelope can be
    /// read in (no band impulsive beyond the estimate's noise, or, with fault lines, no band whose
    /// envelope's strongest line is a fault's); `None` when one was, and for a given band. The
    /// band reported is then the kurtogram's best, for inspection, not a result.
    #[serde(default)]
    pub band_warning: Option<String>,
    /// The peaks of the envelope spectrum, strongest first.
    pub peaks: Vec<EnvelopePeak>,
    /// Peaks matched to feature lines (by predicted frequency; empty without feature lines).
    pub matched: Vec<Match>,
    /// Peaks matching no feature line, strongest first.
    pub unmatched: Vec<Unmatched>,
    /// Peaks that hold several feature lines the envelope spectrum cannot resolve (absent when
    /// none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub clusters: Vec<Cluster>,
    /// Peaks within the frequency tolerance of a sideband neither of whose neighbours was found:
    /// not claimed, in `unmatched` too (absent when none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rejected: Vec<Match>,
    /// Matching tolerance, Hz: the one given, else two bins (the widest a default match may
    /// be off is each match's `evidence.tolerance_hz`).
    pub tolerance_hz: f64,
    /// Grid step of the envelope spectrum, Hz.
    pub frequency_step: f64,
    /// The unit of the amplitudes, where the caller knows it (e.g. `m/s^2`).
    pub amplitude_unit: Option<String>,
    /// What the amplitudes are.
    pub amplitude_convention: String,
}

/// What the amplitudes of an [`EnvelopeReport`] are.
pub const ENVELOPE_AMPLITUDE_CONVENTION: &str = "peak amplitude of the one-sided spectrum of the \
     band's Hilbert envelope (mean removed, window gain corrected): an envelope 1 + m cos(2 pi fm \
     t) reads m at fm";

/// An envelope spectrum, its peaks, their match and (with [`EnvelopeBand::Auto`]) the kurtogram.
#[derive(Debug, Clone)]
pub struct EnvelopeAnalysis {
    /// The report.
    pub report: EnvelopeReport,
    /// The envelope spectrum ([`envelope_spectrum`]).
    pub spectrum: Spectrum,
    /// Its peaks, in increasing frequency.
    pub peaks: Vec<Peak>,
    /// The kurtogram that chose the band, with [`EnvelopeBand::Auto`].
    pub kurtogram: Option<Kurtogram>,
}

/// The feature lines an envelope spectrum is matched against for a drive with kinematics `k`:
/// the carriers `C0`, `C−`, `C+` of even orders to `max_order` with their `±k fc` sidebands
/// (k to [`DEFAULT_SIDEBANDS`]), the odd orders of fn, the output harmonics and two meshing
/// harmonics ([`feature_lines`]). The one place that lists them, so that `hdvib envelope` and the
/// Python package match the same lines (and the fault families join them here).
pub fn envelope_features(k: &Kinematics, max_order: u32) -> Result<FeatureSet, AnalysisError> {
    let options = FeatureOptions {
        max_order,
        sidebands: DEFAULT_SIDEBANDS,
        mesh_harmonics: 2,
    };
    options.validate()?;
    Ok(feature_lines(k, options))
}

/// The kurtogram's highest level when fault families are matched: the narrowest bands still pass
/// the largest fault frequency with its first sidebands (at least 3 times as wide), so that the
/// envelope can hold it (docs/model.md §9.14), for `sample_rate` (Hz). `None` without fault lines in `set`.
pub fn kurtogram_level_for_faults(set: &FeatureSet, sample_rate: f64) -> Option<u32> {
    let highest = set
        .lines
        .iter()
        .filter(|l| l.family.is_fault() && l.n == 1 && l.k == 0 && l.m == 0)
        .map(|l| l.hz)
        .fold(0.0, f64::max);
    (highest > 0.0).then(|| {
        let bands = (sample_rate / 2.0 / (3.0 * highest)).max(1.0);
        (bands.log2().floor() as u32).clamp(1, crate::signal::KURTOGRAM_MAX_LEVEL)
    })
}

/// Envelope analysis of the record `x` (sampled at `sample_rate` Hz): the band (given, or the
/// kurtogram's band of largest spectral kurtosis), the envelope spectrum there
/// ([`envelope_spectrum`], mean removed), its peaks (`options.peaks`), and their match to
/// `features` as [`super::analyze`] matches a spectrum ([`match_with_evidence`]: each peak as a
/// test of its frequency uncertainty, sidebands only beside a found neighbour; with a
/// tolerance, [`match_peaks`]: the nearest line within it, of coinciding lines the one of
/// smallest `|k|`). Without `features` nothing is
/// matched and every peak is unmatched.
///
/// Errors: [`AnalysisError::Signal`] for a bad record or band (the band's error names it and the
/// valid range) or a kurtogram level out of range; [`AnalysisError::Option`] for a tolerance or
/// taper that is not valid.
pub fn analyze_envelope(
    x: &[f64],
    sample_rate: f64,
    options: &EnvelopeOptions,
    features: Option<&FeatureSet>,
) -> Result<EnvelopeAnalysis, AnalysisError> {
    if !(options.taper.is_finite() && (0.0..=1.0).contains(&options.taper)) {
        return Err(AnalysisError::Option {
            option: "taper",
            value: crate::error::number(options.taper),
            expected: "must be a fraction of the band from 0 to 1",
        });
    }
    let band = match options.band {
        EnvelopeBand::Given { low_hz, high_hz } => {
            BandPass::with_taper(low_hz, high_hz, options.taper)
        }
        EnvelopeBand::Auto { max_level, max_hz } => {
            let gram = kurtogram(x, sample_rate, max_level)?;
            let best = match max_hz {
                None => gram.best,
                Some(f) => gram.best_below(f).ok_or_else(|| {
                    AnalysisError::Signal(crate::signal::SignalError::Parameter {
                        name: "max_hz",
                        value: crate::error::number(f),
                        expected: format!(
                            "a frequency that the kurtogram's narrowest bands fit under, at \
                             least {} Hz",
                            crate::error::number(
                                gram.levels
                                    .last()
                                    .map_or(sample_rate / 2.0, |l| l.band_width_hz)
                            )
                        ),
                    })
                })?,
            };
            return auto_envelope(x, sample_rate, options, features, gram, best, max_hz);
        }
    };
    let mut analysis = envelope_in_band(x, sample_rate, options, features, &band, false)?;
    analysis.report.auto = false;
    Ok(analysis)
}

/// How many of the kurtogram's bands of largest kurtosis `--auto` tries, with fault lines, for
/// one whose envelope's strongest line is a fault's: 8.
pub const AUTO_CANDIDATES: usize = 8;

/// How many standard errors (`2 / √M` for a band of `M` DFT bins) a band's kurtosis must exceed
/// to count as impulsive: 10 (the largest of white noise's thousands of bands reaches about 7,
/// the estimate's tail being long for the narrow bands; docs/model.md §9.14).
pub const AUTO_SIGNIFICANCE: f64 = 10.0;

/// The band `--auto` demodulates, given the kurtogram `gram` and its best band `best` (below
/// `max_hz`): the best band if it is impulsive (kurtosis above [`AUTO_SIGNIFICANCE`] standard
/// errors) and, with fault lines in `features`, its envelope's strongest line is a fault's;
/// otherwise, with fault lines, the first of the next [`AUTO_CANDIDATES`] − 1 bands in decreasing
/// kurtosis that is. When none is, the best band with [`EnvelopeReport::band_warning`] saying why.
fn auto_envelope(
    x: &[f64],
    sample_rate: f64,
    options: &EnvelopeOptions,
    features: Option<&FeatureSet>,
    gram: Kurtogram,
    best: KurtogramBand,
    max_hz: Option<f64>,
) -> Result<EnvelopeAnalysis, AnalysisError> {
    let with_faults = features.is_some_and(|f| f.lines.iter().any(|l| l.family.is_fault()));
    let bin_hz = sample_rate / x.len() as f64;
    let standard_error =
        |b: &KurtogramBand| 2.0 / ((b.high_hz - b.low_hz) / bin_hz).max(1.0).sqrt();
    let impulsive = |b: &KurtogramBand| b.kurtosis > AUTO_SIGNIFICANCE * standard_error(b);
    let mut candidates = vec![best];
    if with_faults {
        let top = max_hz.unwrap_or(sample_rate / 2.0) * (1.0 + 1e-12);
        let mut others: Vec<KurtogramBand> = (0..gram.levels.len())
            .flat_map(|row| (0..gram.levels[row].bands).map(move |i| (row, i)))
            .filter_map(|(row, i)| gram.band(row, i))
            .filter(|b| b.high_hz <= top && impulsive(b) && *b != best)
            .collect();
        others.sort_by(|a, b| b.kurtosis.total_cmp(&a.kurtosis));
        candidates.extend(others.into_iter().take(AUTO_CANDIDATES - 1));
    }
    let mut first: Option<EnvelopeAnalysis> = None;
    for band in &candidates {
        let pass = BandPass::with_taper(band.low_hz, band.high_hz, options.taper);
        let mut a = envelope_in_band(x, sample_rate, options, features, &pass, true)?;
        a.report.band_kurtosis = Some(band.kurtosis);
        if !impulsive(band) {
            // The best band is not impulsive, so no other is.
            a.report.band_warning = Some(format!(
                "no impulsive band: the largest spectral kurtosis{}, {:.3} in {:.1}..{:.1} Hz, \
                 is within {AUTO_SIGNIFICANCE} standard errors ({:.3}) of Gaussian noise's 0",
                max_hz.map_or_else(String::new, |f| format!(" below {f} Hz")),
                band.kurtosis,
                band.low_hz,
                band.high_hz,
                standard_error(band)
            ));
            first = Some(a);
            break;
        }
        if !with_faults || strongest_is_fault(&a.report) {
            a.kurtogram = Some(gram);
            return Ok(a);
        }
        if first.is_none() {
            first = Some(a);
        }
    }
    let mut a = first.expect("the best band is always a candidate");
    if a.report.band_warning.is_none() {
        a.report.band_warning = Some(format!(
            "no band found whose envelope's strongest line is a fault family's, among the \
             kurtogram's {} most impulsive bands; in the best, {:.1}..{:.1} Hz, it is {}",
            candidates.len(),
            best.low_hz,
            best.high_hz,
            strongest_line(&a.report)
        ));
    }
    a.kurtogram = Some(gram);
    Ok(a)
}

/// Whether the strongest envelope peak of `r` is matched to a fault family's line.
fn strongest_is_fault(r: &EnvelopeReport) -> bool {
    r.peaks.first().is_some_and(|top| {
        r.matched
            .iter()
            .any(|m| m.measured_hz == top.hz && m.family.is_fault())
    })
}

/// The strongest envelope line of `r`, in words: its frequency and the line it matches.
fn strongest_line(r: &EnvelopeReport) -> String {
    let Some(top) = r.peaks.first() else {
        return "no line".to_string();
    };
    match r.matched.iter().find(|m| m.measured_hz == top.hz) {
        Some(m) => format!(
            "{:.4} Hz ({} n = {} k = {})",
            top.hz,
            m.family.name(),
            m.n,
            m.k
        ),
        None => format!("{:.4} Hz (no feature line)", top.hz),
    }
}

/// The envelope analysis in `band`: its envelope spectrum, its peaks (with `below_width`, only
/// those at or below the band filter's width `high − low + taper`, the highest frequency the
/// envelope of that band can hold), their match to `features`, and the report.
fn envelope_in_band(
    x: &[f64],
    sample_rate: f64,
    options: &EnvelopeOptions,
    features: Option<&FeatureSet>,
    band: &BandPass,
    below_width: bool,
) -> Result<EnvelopeAnalysis, AnalysisError> {
    let spectrum = envelope_spectrum(x, sample_rate, band, options.window)?;
    let tolerance_hz = matching_tolerance(options.tolerance_hz, &spectrum)?;
    let mut peaks = find_peaks(&spectrum, &options.peaks);
    if below_width {
        let width = band.high_hz - band.low_hz + band.taper_hz;
        peaks.retain(|p| p.frequency <= width);
    }
    let (matched, clusters, rejected, unmatched) = match features {
        Some(f) if options.tolerance_hz.is_some() => {
            let (m, u) = match_peaks(&peaks, f, tolerance_hz);
            (m, Vec::new(), Vec::new(), u)
        }
        Some(f) => {
            let m = match_with_evidence(&peaks, &spectrum, f, 0.0);
            (m.matched, m.clusters, m.rejected, m.unmatched)
        }
        None => (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            strongest_first(&peaks)
                .map(|p| Unmatched {
                    hz: p.frequency,
                    amplitude: p.amplitude,
                })
                .collect(),
        ),
    };
    let report = EnvelopeReport {
        band: [band.low_hz, band.high_hz],
        taper_hz: band.taper_hz,
        auto: true,
        band_kurtosis: None,
        band_warning: None,
        peaks: strongest_first(&peaks)
            .map(|p| EnvelopePeak {
                hz: p.frequency,
                amplitude: p.amplitude,
            })
            .collect(),
        matched,
        unmatched,
        clusters,
        rejected,
        tolerance_hz,
        frequency_step: spectrum.frequency_step,
        amplitude_unit: None,
        amplitude_convention: ENVELOPE_AMPLITUDE_CONVENTION.to_string(),
    };
    Ok(EnvelopeAnalysis {
        report,
        spectrum,
        peaks,
        kurtogram: None,
    })
}

/// `peaks`, strongest first (of equal ones, the lower first).
fn strongest_first(peaks: &[Peak]) -> impl Iterator<Item = &Peak> {
    let mut sorted: Vec<&Peak> = peaks.iter().collect();
    sorted.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    sorted.into_iter()
}
